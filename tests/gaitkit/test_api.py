"""The notebook API: examples/notebook.py runs the whole pipeline through it; its objects show themselves."""

import runpy
import subprocess
import sys

import pytest

from tests.cli import GAITS, ROOT


def test_the_example_notebook_runs_the_pipeline(capsys):
    runpy.run_path(str(ROOT / "examples" / "notebook.py"), run_name="__main__")
    out = capsys.readouterr().out
    assert "tripod in nature: True | gait class: tripod" in out
    assert "HDL: 11 PWM frames x 12 servos equal the model" in out
    model_cm = float(out.split("model: ")[1].split(" cm")[0])
    physics_cm = float(out.split("physics: ")[1].split(" cm")[0])
    assert model_cm > 200 and abs(physics_cm - model_cm) < 0.2 * model_cm


def test_a_gait_displays_itself_and_draws_a_figure():
    from matplotlib.figure import Figure

    import gaitkit

    gait = gaitkit.load_gait(GAITS / "tripod.json")
    assert gait._repr_png_().startswith(b"\x89PNG") and gait._repr_svg_().lstrip().startswith("<?xml")
    assert isinstance(gaitkit.show(gait), Figure) and isinstance(gait.figure(cycles=1), Figure)
    assert repr(gait).startswith("Gait('tripod', [") and -1 in gait.activations
    walk = gaitkit.simulate(GAITS / "tripod.json", activations=30)
    assert walk.distance_cm == gaitkit.simulate(gait, activations=30).distance_cm > 0
    with pytest.raises(TypeError, match="expected a Gait"):
        gaitkit.simulate(42)


def test_importing_gaitkit_loads_nothing_of_the_api():
    code = "import sys, gaitkit; print(sorted(m for m in ('numpy', 'gaitkit.api', 'matplotlib') if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"
    import gaitkit

    assert "evolve" in dir(gaitkit) and set(gaitkit._API) <= set(gaitkit.api.__all__)
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        gaitkit.nope  # noqa: B018


def test_evolve_learns_from_any_object_that_walks():
    from gaitkit.sim import calibration
    from gaitkit.sim.measurements import Walk

    import gaitkit

    half = gaitkit.default_robot().with_leg(2, rate_back=50, rate_forward=50)

    class Robot:
        """A stand-in for a user's own robot: walks on the model of a robot with a slow leg."""

        walked = 0

        def walk(self, labelled, activations):
            labelled = list(labelled)
            self.walked += len(labelled)
            stub = [Walk(s, activations, 0.0, label=label) for label, s in labelled]
            return [Walk(w.sequence, activations, *map(float, p), w.label)
                    for w, p in zip(stub, calibration.predict(half, stub), strict=True)]

    mine = Robot()
    result = gaitkit.evolve(seed=1, generations=20, population=16, true_robot=mine, every=10, tests=2)
    rounds = result.run.learner.rounds
    assert [r.generation for r in rounds] == [10, 20] and mine.walked == sum(len(r.walks) for r in rounds) > 0
    assert result.run.learner.truth["kind"] == "Robot"
    # Its class names it, not its repr: the record is the same in every process.
    assert result.run.learner.truth["source"].endswith("test_evolve_learns_from_any_object_that_walks.<locals>.Robot")
