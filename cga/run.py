"""A run: several independent populations evolved side by side, with per-generation statistics and snapshots.

:class:`Run` drives :func:`cga.compiled.advance` (the pure :func:`cga.evolution.step`, many generations at a
time, compiled); it owns each population's Generator (seeded from the population's seed) and records, for every
generation from 0 (the random start) on, the champion's fitness (the best so far), the mean and least fitness
of the population now, the champion's distance in 300 activations and the restarts so far, and at each
snapshot generation the champion.
"""

import signal
import threading
from contextlib import contextmanager
from dataclasses import dataclass, field

import numpy as np

from . import compiled, evolution
from .streams import Streams

__all__ = ["CHUNK", "Population", "Run", "Snapshot", "Stats", "ThreadChoice", "warm_up"]

#: Generations run in one compiled call at most (about a tenth of a second: Ctrl-C and progress wait for it).
CHUNK = 25


class ThreadChoice:
    """How many threads each chunk of generations runs on: the fastest per generation, measured as the run goes.

    The compiled generations split each generation's evaluations over numba's threads, which wait for one
    another at every generation's end. On an idle machine two threads are faster; with another job busy on a
    core, the thread sharing that core holds the other back at every wait, and one thread is about twice as
    fast (paper experiment, 2 cores: 7.7-7.9 s on two threads against 3.6-4.7 s on one). So the run keeps the
    thread count whose last chunks took least per generation, tries the other on the second chunk and then every
    :attr:`PROBE_EVERY` chunks, in case the load changed. The thread count changes how fast a chunk runs, never what it
    computes (the kernel's results do not depend on it; tested), so runs stay byte-identical.
    """

    PROBE_EVERY = 10

    def __init__(self, most=None):
        import numba

        self.most = numba.get_num_threads() if most is None else most
        self.current = self.most
        self.seconds = {}       #: threads -> the last measured seconds per generation on that many
        self.chunks = 0

    def pick(self):
        """The thread count for the next chunk."""
        self.chunks += 1
        # The second chunk already tries the other count: a run under load should not wait long to find it.
        if self.most > 1 and (self.chunks == 2 or self.chunks % self.PROBE_EVERY == 0):
            return 1 if self.current > 1 else self.most
        return self.current

    def record(self, threads, seconds, generations):
        """A chunk of ``generations`` took ``seconds`` on ``threads``: keep the faster choice."""
        if generations <= 0:
            return
        self.seconds[threads] = seconds / generations
        self.current = min(self.seconds, key=lambda t: (self.seconds[t], -t))


@dataclass(frozen=True)
class Stats:
    """One generation of one population."""

    generation: int
    best_fitness: int       #: the champion's: the best so far, over restarts
    mean_fitness: float     #: of the population now
    min_fitness: int        #: of the population now
    best_distance: int      #: the champion's, subunits in 300 activations
    restarts: int           #: restarts of the population so far


@dataclass(frozen=True)
class Snapshot:
    """The champion (best individual so far) of a population at one generation."""

    generation: int
    chromosome: object      #: :class:`cga.chromosome.Chromosome`
    fitness: int            #: subunits in 100 activations
    distance: int           #: subunits in 300 activations


@dataclass(frozen=True)
class Population:
    """One population's records: its seed, its Generator's state as of the run's current generation, and
    its statistics and snapshots so far (never mutated)."""

    seed: int
    rng_state: dict             #: ``bit_generator.state`` of the population's Generator
    stats: tuple = ()           #: :class:`Stats` for generations 0, 1, ...
    snapshots: dict = field(default_factory=dict)   #: generation -> :class:`Snapshot`


@contextmanager
def _interrupts_held():
    """Hold a Ctrl-C (SIGINT) that arrives inside the block and deliver it after: compiled code can call back
    into Python mid-chunk (numba builds some objects that way), where the KeyboardInterrupt would surface as a
    SystemError instead of stopping the run between generations. Only the main thread receives signals, and
    only a handler set from Python can be put back."""
    if threading.current_thread() is not threading.main_thread() or signal.getsignal(signal.SIGINT) is None:
        yield
        return
    held = []
    previous = signal.signal(signal.SIGINT, lambda number, frame: held.append(number))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
        if held:
            signal.raise_signal(signal.SIGINT)


class Run:
    """Populations evolving under one config on one robot; :meth:`advance` runs generations of all.

    ``state`` is the stacked :class:`cga.state.State`, ``populations`` the per-population records. Both
    are replaced together in one assignment per chunk of generations, so an interrupted run is the run as of
    its last completed chunk (the Generators are reset from the recorded states before each chunk).
    """

    def __init__(self, robot, config, state, populations):
        self.robot = robot
        self.config = config
        self._committed = (state, tuple(populations))
        #: The model that the next chunk switches to (:meth:`retarget`), or None.
        self.pending_robot = None
        #: The run's :class:`cga.anytime.Learner`, if the true robot teaches its model (checkpoints keep it).
        self.learner = None
        # The model's memo (sim.kernel.new_memo), kept over the run's chunks: a cache of exact results on this
        # run's robot, so it changes how fast the run goes, never what it computes.
        self._memo = None
        self.threads = ThreadChoice()
        self._generators = []
        for population in self.populations:
            generator = np.random.Generator(np.random.PCG64())
            generator.bit_generator.state = population.rng_state
            self._generators.append(generator)

    @property
    def state(self):
        return self._committed[0]

    @property
    def populations(self):
        return self._committed[1]

    @classmethod
    def start(cls, robot, config, seeds):
        """Generation 0 of one population per seed (each with ``numpy.random.default_rng(seed)``)."""
        generators = [np.random.default_rng(seed) for seed in seeds]
        state = evolution.init(robot, config, Streams(generators))
        populations = [Population(int(seed), g.bit_generator.state) for seed, g in zip(seeds, generators, strict=True)]
        run = cls(robot, config, state, populations)
        run._committed = (state, run._recorded(state, run.populations))
        return run

    def population_run(self, k):
        """Population ``k`` alone, as a one-population run (for its own output directory)."""
        return Run(self.robot, self.config, self.state.population(k), [self.populations[k]])

    @property
    def generation(self):
        """Generations completed."""
        return self.state.generation

    @property
    def done(self):
        return self.generation >= self.config.generations

    def best(self, k=0):
        """The champion of population ``k`` as of the current generation, as a :class:`Snapshot`."""
        return Snapshot(self.generation, self.state.champions.chromosome(k), int(self.state.champion_fitness[k]),
                        self.populations[k].stats[-1].best_distance)

    def retarget(self, robot):
        """Evolve on ``robot`` from the next chunk on (anytime learning's refitted model). The committed state
        stays what it is, on the robot it was evaluated on; the next chunk first rescores it on ``robot``
        (:func:`cga.evolution.rescored`), so a run checkpointed between the two resumes to the same result."""
        self.pending_robot = robot

    def advance(self, generations=1):
        """``generations`` more generations of every population (at most to the configured count), in
        chunks that end at each snapshot generation."""
        target = min(self.generation + generations, self.config.generations)
        while self.generation < target:
            stop = min([target] + [g for g in self.config.snapshots if g > self.generation])
            self._chunk(stop - self.generation)

    def _chunk(self, generations):
        """``generations`` generations in one :func:`cga.compiled.advance`, committed together."""
        for generator, population in zip(self._generators, self.populations, strict=True):
            generator.bit_generator.state = population.rng_state
        robot, start = self.robot, self.state
        distances = [p.stats[-1].best_distance for p in self.populations]
        import time

        import numba

        with _interrupts_held():
            if self.pending_robot is not None:
                # Compiled too: inside the hold, like the generations (see _interrupts_held).
                robot = self.pending_robot
                start = evolution.rescored(robot, self.config, start)
                distances = evolution.distances(robot, start).tolist()
            if self._memo is None or robot is not self.robot:
                self._memo = compiled.run_memo()        # one lane per thread of the most; exact on one robot only
            threads, before = self.threads.pick(), numba.get_num_threads()
            numba.set_num_threads(threads)
            started = time.perf_counter()
            try:
                state, history = compiled.advance(robot, self.config, start, self._generators,
                                                   generations, distances, self._memo)
            finally:
                numba.set_num_threads(before)
            self.threads.record(threads, time.perf_counter() - started, generations)
            populations = [Population(p.seed, g.bit_generator.state, p.stats, p.snapshots)
                           for p, g in zip(self.populations, self._generators, strict=True)]
            self.robot, self.pending_robot = robot, None
            self._committed = (state, self._recorded(state, populations, history))

    def _recorded(self, state, populations, history=None):
        """``populations`` with the statistics of the generations up to ``state``'s (from ``history``, or
        ``state`` alone for generation 0) added, and its snapshot if ``state``'s generation is one."""
        if history is None:
            history = compiled.History(state.champion_fitness[None], state.fitness.mean(axis=1)[None],
                                        state.fitness.min(axis=1)[None], evolution.distances(self.robot, state)[None],
                                        state.restarts[None])
        first = state.generation - len(history.best) + 1
        columns = [getattr(history, name).T.tolist() for name in ("best", "mean", "least", "distance", "restarts")]
        recorded = []
        for k, population in enumerate(populations):
            stats = tuple(Stats(first + g, *row) for g, row in enumerate(zip(*(c[k] for c in columns), strict=True)))
            snapshots = population.snapshots
            if state.generation in self.config.snapshots:
                last = stats[-1]
                snapshot = Snapshot(state.generation, state.champions.chromosome(k), last.best_fitness,
                                    last.best_distance)
                snapshots = {**snapshots, state.generation: snapshot}
            recorded.append(Population(population.seed, population.rng_state, population.stats + stats, snapshots))
        return tuple(recorded)

    def run(self, progress=None, every=None, on_checkpoint=None):
        """Advance to the configured generation count.

        Generations run in chunks of at most :data:`CHUNK`, each ending at every snapshot generation and
        every ``every``-th generation; ``progress(run)`` is called after each chunk, ``on_checkpoint(run)``
        every ``every`` generations. The run's :attr:`learner`, if any, plays its round at every generation it
        is due at (the last included) before the run goes on; a checkpoint follows each round, so its walks
        are never lost.
        """
        learner = self.learner
        while True:
            if learner is not None and learner.due(self):
                learner.play(self)
                if on_checkpoint is not None:
                    on_checkpoint(self)
            if self.done:
                return self
            stop = self.generation + CHUNK
            for period in (every, learner.every if learner is not None else None):
                if period:
                    stop = min(stop, (self.generation // period + 1) * period)
            self.advance(stop - self.generation)
            if progress is not None:
                progress(self)
            if on_checkpoint is not None and every and self.generation % every == 0:
                on_checkpoint(self)


def warm_up():
    """Run every compiled kernel a run uses once, on a tiny run of the bundled robot, so that numba compiles
    them now (the first time after an install, a minute or two: its on-disk cache then holds them) or loads
    them from its cache (a fraction of a second), not during a run that is being timed."""
    from gaitkit.sim.robot import default_robot

    from .config import Config

    run = Run.start(default_robot(), Config(population=4, generations=3, snapshots=(3,), restart_after=1), [0])
    run.run()
