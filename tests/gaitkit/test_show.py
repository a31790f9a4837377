"""``gaitkit show`` end to end: diagram, metrics, class, pictures, bad input."""

import subprocess
import sys

import numpy as np
import pytest
from gaitkit.sim import analysis
from gaitkit.sim.errors import InputError
from gaitkit.sim.robot import default_robot
from gaitkit.sim.sequence import load_sequence

from gaitkit.commands.show import steady_analysis
from tests.cli import GAITS, ROOT, gaitkit
from tests.gaitkit.run_fixtures import write_evolve_dir


def _tripod_cm():
    from gaitkit.sim.model import distance, subunits_to_cm
    from gaitkit.sim.robot import default_robot
    from gaitkit.sim.sequence import load_sequence

    return subunits_to_cm(distance(default_robot(), load_sequence(GAITS / "tripod.json")))


TRIPOD_CM = _tripod_cm()

def test_show_tripod_with_pictures(tmp_path):
    from PIL import Image

    png, svg = tmp_path / "out" / "tripod.png", tmp_path / "tripod.svg"
    result = gaitkit("show", GAITS / "tripod.json", "--png", png, "--svg", svg)
    assert result.returncode == 0, result.stderr
    out = result.stdout
    for leg, label in enumerate(("R1", "L1", "R2", "L2", "R3", "L3")):
        assert f"leg {leg} {label}" in out
    assert "legend: # stance" in out and "gait class: tripod (phases)" in out and "tripod in nature: yes (" in out
    assert "min legs in stance: 3" in out and f"distance: {TRIPOD_CM:.2f} cm" in out
    image = np.asarray(Image.open(png).convert("RGB"))
    assert image.shape == (320, 800, 3) and image.std() > 10
    assert svg.read_text().lstrip().startswith("<?xml") and "<svg" in svg.read_text()


def test_show_wave_and_robot_option():
    result = gaitkit("show", GAITS / "wave.json", "--robot", ROOT / "robots" / "servobot.toml")
    assert result.returncode == 0, result.stderr
    assert "gait class: wave/metachronal" in result.stdout and "min legs in stance: 5" in result.stdout


def test_show_bad_gait_one_line_exit_2(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"expanded": [1, 2]}')
    result = gaitkit("show", bad, "--png", tmp_path / "x.png")
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1 and str(bad) in result.stderr and "Traceback" not in result.stderr
    assert not (tmp_path / "x.png").exists()


def test_show_missing_gait_exit_2(tmp_path):
    result = gaitkit("show", tmp_path / "nope.json")
    assert result.returncode == 2 and "nope.json" in result.stderr and result.stderr.count("\n") == 1


def test_help_does_not_import_matplotlib():
    code = ("import sys; from gaitkit.cli import main\n"
            "try:\n    main(['--help'])\nexcept SystemExit:\n    pass\n"
            "print([m for m in ('matplotlib', 'numpy') if m in sys.modules], file=sys.stderr)")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=60)
    assert "show" in result.stdout and "report" in result.stdout
    assert result.stderr.strip().splitlines()[-1] == "[]"




def test_show_accepts_an_evolve_result(tmp_path):
    best = write_evolve_dir(tmp_path / "run", default_robot(), seed=4, generations=3, snapshots=(3,))
    result = gaitkit("show", tmp_path / "run" / "best.json")
    assert result.returncode == 0, result.stderr
    assert f"distance: {best['distance_cm']:.2f} cm" in result.stdout


def test_a_gait_that_never_settles_is_bad_input(monkeypatch):
    def never(robot, sequence):
        raise analysis.NotPeriodicError("did not repeat within 3 cycle repetitions")

    monkeypatch.setattr(analysis, "analyse", never)
    with pytest.raises(InputError, match="g.json: did not repeat"):
        steady_analysis(default_robot(), load_sequence(GAITS / "tripod.json"), "g.json")
