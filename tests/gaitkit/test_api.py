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
