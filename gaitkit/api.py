"""The notebook API: the pipeline in a few calls, each returning an object that shows itself in Jupyter.

``import gaitkit`` makes these available as ``gaitkit.evolve`` and so on, loading them only when first used
(so that the command line starts without numpy). docs/api.md documents every call; examples/notebook.py runs
the whole pipeline with them::

    import gaitkit
    robot = gaitkit.default_robot()
    evolved = gaitkit.evolve(robot, seed=1, generations=150)
    evolved.gait                 # in Jupyter: its stance diagram
    gaitkit.simulate(evolved.gait).distance_cm
    gaitkit.physics(evolved.gait).heading_deg

A :class:`Gait` is an activation sequence and the robot it is meant for; every call takes a ``Gait``, an
``ActivationSequence`` (with ``robot=``) or a gait file's path.
"""

from dataclasses import dataclass, field
from pathlib import Path

__all__ = ["Evolution", "Gait", "compile_image", "default_robot", "evolve", "hdl_check", "load_gait", "load_robot",
           "physics", "show", "simulate", "track", "verify"]


def default_robot():
    """The bundled nominal ServoBot."""
    from gaitkit.sim.robot import default_robot as bundled

    return bundled()


def load_robot(path):
    """A robot TOML file, validated (:class:`gaitkit.sim.InputError` names the file and field)."""
    from gaitkit.sim.robot import load_robot as load

    return load(path)


@dataclass(frozen=True)
class Gait:
    """An activation sequence and the robot it is played on; in Jupyter it draws its stance diagram."""

    sequence: object        #: :class:`gaitkit.sim.ActivationSequence`
    robot: object = field(default_factory=default_robot)
    name: str = "gait"

    @property
    def activations(self):
        """The sequence as the paper writes it: the tail, -1, the cycle."""
        return self.sequence.marked()

    def analysis(self):
        """Its steady-state analysis (:func:`gaitkit.sim.analysis.analyse`): stance, duty, phases, verdicts."""
        from gaitkit.sim.analysis import analyse

        return analyse(self.robot, self.sequence)

    def figure(self, cycles=2):
        """The stance diagram as a matplotlib ``Figure``."""
        from .render.plots import gait_figure
        from .render.verdicts import chart_title

        return gait_figure(self.analysis(), chart_title(self.name, self.analysis()), cycles)

    def _repr_png_(self):
        from .render.plots import _encode

        return _encode(self.figure(), "png")

    def _repr_svg_(self):
        from .render.plots import _encode

        return _encode(self.figure(), "svg").decode("utf-8")

    def __repr__(self):
        words = ", ".join(f"0x{a:03X}" if a >= 0 else str(a) for a in self.activations)
        return f"Gait({self.name!r}, [{words}], robot={self.robot.name!r})"


def _gait(gait, robot=None):
    """A :class:`Gait` from a Gait, an ActivationSequence or a gait file's path."""
    from gaitkit.sim.sequence import ActivationSequence

    if isinstance(gait, Gait):
        return gait if robot is None else Gait(gait.sequence, robot, gait.name)
    if isinstance(gait, ActivationSequence):
        return Gait(gait, default_robot() if robot is None else robot)
    if isinstance(gait, str | Path):
        return load_gait(gait, robot)
    raise TypeError(f"expected a Gait, an ActivationSequence or a gait file's path, got {type(gait).__name__}")


def load_gait(path, robot=None):
    """A gait file of any kind the command line reads (sequence, chromosome, evolve result) as a :class:`Gait`."""
    from .gaits import load_gait as load

    return Gait(load(path), default_robot() if robot is None else robot, Path(path).stem)


@dataclass(frozen=True)
class Evolution:
    """A finished :func:`evolve`: its best gait and the run (statistics per generation, snapshots)."""

    gait: Gait
    fitness_cm: float       #: the best gait's fitness: cm in 100 activations on the model
    distance_cm: float      #: ... and its distance in 300
    run: object             #: the :class:`gaitkit.cga.run.Run`, for its ``populations[0].stats`` and snapshots

    def figure(self):
        """Best and mean fitness over the generations, as a matplotlib ``Figure``."""
        from gaitkit.sim.model import subunits_to_cm

        from .render.plots import _figure

        stats = self.run.populations[0].stats
        figure = _figure(7, 3.5)
        axes = figure.add_subplot()
        axes.plot([s.generation for s in stats], [subunits_to_cm(s.best_fitness) for s in stats], label="best")
        axes.plot([s.generation for s in stats], [subunits_to_cm(s.mean_fitness) for s in stats], label="mean")
        axes.set_xlabel("generation")
        axes.set_ylabel("fitness: cm in 100 activations")
        axes.legend()
        axes.grid(alpha=0.3)
        return figure

    def _repr_png_(self):
        from .render.plots import _encode

        return _encode(self.figure(), "png")


def evolve(robot=None, *, seed=0, true_robot=None, every=None, tests=None, **config):
    """Evolve one population on ``robot`` (default: the bundled one) with the CGA; ``config`` takes any
    :class:`gaitkit.cga.config.Config` field (``generations=150``, ``population=64``, ``straight=True``, ...).
    The same seed and config give the same gait.

    ``true_robot`` turns on anytime learning (docs/calibration.md): a robot whose physics plays the true robot,
    or any object with ``walk(labelled, activations)`` returning one :class:`gaitkit.sim.measurements.Walk` per
    ``(label, sequence)``, such as your own robot's driver; ``every`` and ``tests`` as ``evolve
    --anytime-robot``'s. The refitted model is ``result.run.learner.robot``."""
    from gaitkit.cga.anytime import DEFAULT_EVERY, DEFAULT_TESTS, Learner
    from gaitkit.cga.config import Config
    from gaitkit.cga.expansion import expand
    from gaitkit.cga.run import Run
    from gaitkit.sim.model import subunits_to_cm
    from gaitkit.sim.robot import Robot

    robot = default_robot() if robot is None else robot
    run = Run.start(robot, Config(**config), [seed])
    if true_robot is not None:
        if isinstance(true_robot, Robot):
            from gaitkit.sim.physics.walker import PhysicsWalker

            walker, truth = PhysicsWalker(true_robot), {"kind": "physics", "source": true_robot.source,
                                                         "name": true_robot.name, "sha256": true_robot.digest}
        else:
            # Its class, not its repr: a repr may hold a memory address, and the record must not change per process.
            kind = type(true_robot)
            walker, truth = true_robot, {"kind": kind.__name__, "source": f"{kind.__module__}.{kind.__qualname__}"}
        run.learner = Learner(robot, walker, seed, DEFAULT_EVERY if every is None else every,
                              DEFAULT_TESTS if tests is None else tests, truth=truth)
    run = run.run()
    best = run.best(0)
    gait = Gait(expand(best.chromosome), robot, f"seed {seed}, generation {best.generation}")
    return Evolution(gait, subunits_to_cm(best.fitness), subunits_to_cm(best.distance), run)


def simulate(gait, robot=None, activations=300):
    """The model's walk (``distance_cm``, ``lateral_cm``, ``heading_deg``) over ``activations``."""
    from gaitkit.sim.model import walk

    gait = _gait(gait, robot)
    return walk(gait.robot, gait.sequence, activations)


def show(gait, robot=None, cycles=2):
    """The gait's stance diagram as a matplotlib ``Figure``."""
    return _gait(gait, robot).figure(cycles)


def compile_image(gait, robot=None, *, depth=256, rle=False):
    """The gait compiled to the sequencer's ROM image (:class:`gaitkit.gait_compiler.RomImage`); write it with
    ``image.save(path)`` (the format from the suffix)."""
    from gaitkit.gait_compiler import compile_sequence

    return compile_sequence(_gait(gait, robot).sequence, depth=depth, rle=rle, source=_gait(gait, robot).name)


def hdl_check(gait, robot=None, activations=2, clock_hz=120e3):
    """The Amaranth controller simulated at a scaled clock, every PWM frame checked against the model (as
    ``gaitkit hdl-sim``); raises :class:`gaitkit.sim.errors.MismatchError` naming the first difference."""
    from gaitkit.hdl import GaitController
    from gaitkit.hdl.verify import verify as check

    gait = _gait(gait, robot)
    return check(GaitController(gait.robot, compile_image(gait), clock_hz), activations)


def verify(gait, robot=None, activations=50):
    """The controller's Verilog at the real 12 MHz clock in CXXRTL, every frame against the model (as
    ``gaitkit verify``; needs a C++ compiler, and compiles for 10-15 s the first time a design is seen)."""
    import tempfile

    from gaitkit.hdl.fullrate import verify_full_rate

    gait = _gait(gait, robot)
    with tempfile.TemporaryDirectory(prefix="gaitkit-cxxrtl-") as work:
        result, _ = verify_full_rate(gait.robot, gait.sequence, activations, work, source=gait.name)
    return result


def physics(gait, robot=None, activations=300):
    """The gait in the MuJoCo stand-in: ``distance_cm``, ``lateral_cm``, ``heading_deg``, ``upright``, ..."""
    from gaitkit.sim.physics.simulate import simulate as play

    gait = _gait(gait, robot)
    return play(gait.robot, [gait.sequence], activations, nthread=1)[0]


def track(gait, robot=None, activations=300):
    """The walk in physics seen from above (:class:`gaitkit.sim.physics.track.Track`); draw it with
    ``gaitkit.render.track.track_figure(track, title)``."""
    from gaitkit.sim.physics.simulate import PhysicsRobot
    from gaitkit.sim.physics.track import track as walk

    gait = _gait(gait, robot)
    return walk(PhysicsRobot(gait.robot, nthread=1), gait.sequence.activations(activations))
