import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
GAITS = ROOT / "examples" / "gaits"


def gaitkit(*args):
    return subprocess.run([sys.executable, "-m", "gaitkit", *map(str, args)], capture_output=True, text=True,
                          cwd=ROOT, timeout=120)


def test_help_lists_commands():
    result = gaitkit("--help")
    assert result.returncode == 0
    assert "simulate" in result.stdout and "compare" in result.stdout


def test_help_does_not_import_heavy_packages():
    code = ("import sys; from gaitkit.cli import main\n"
            "try:\n    main(['--help'])\nexcept SystemExit:\n    pass\n"
            "heavy = [m for m in ('numpy', 'amaranth', 'mujoco', 'matplotlib') if m in sys.modules]\n"
            "print(heavy, file=sys.stderr)")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=60)
    assert result.stderr.strip().splitlines()[-1] == "[]"


def test_simulate_json():
    result = gaitkit("simulate", GAITS / "tripod.json", "--activations", 300, "--json")
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    assert data["distance_cm"] == 300.0
    assert len(data["steps"]) == 300
    assert data["steps"][0]["grounded"] == ["L1", "R2", "L3"]
    assert data["robot"]["sha256"]


def test_simulate_text():
    result = gaitkit("simulate", GAITS / "wave.json", "--activations", 21)
    assert result.returncode == 0
    assert "distance:" in result.stdout.splitlines()[-1]


def test_compare_ranks_gaits():
    result = gaitkit("compare", *sorted(GAITS.glob("*.json")))
    assert result.returncode == 0
    lines = [line for line in result.stdout.splitlines() if line.startswith(str(GAITS))]
    assert Path(lines[0].split()[0]).name == "tripod.json"


def test_bad_gait_file_one_line_exit_2(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text("[1, 2, 3]")
    result = gaitkit("simulate", bad)
    assert result.returncode == 2
    assert result.stderr.strip().count("\n") == 0
    assert str(bad) in result.stderr and "-1" in result.stderr
    assert "Traceback" not in result.stderr


def test_bad_robot_one_line_exit_2(tmp_path):
    robot = tmp_path / "r.toml"
    robot.write_text((ROOT / "robots" / "servobot.toml").read_text().replace("max_back = 300", "max_back = -3"))
    result = gaitkit("simulate", GAITS / "tripod.json", "--robot", robot)
    assert result.returncode == 2
    assert "max_back" in result.stderr and str(robot) in result.stderr
    assert "Traceback" not in result.stderr


def test_bad_option_exit_2():
    result = gaitkit("simulate", GAITS / "tripod.json", "--activations", 0)
    assert result.returncode == 2


def test_physics_json():
    result = gaitkit("physics", GAITS / "tripod.json", "--activations", 30, "--json")
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    assert data["model_distance_cm"] == 30.0
    assert data["distance_cm"] > 15 and data["upright"] is True
    assert {"lateral_cm", "heading_deg", "max_tilt_deg"} <= data.keys()
    assert data["versions"]["mujoco"] and data["robot"]["sha256"]


def test_physics_text():
    result = gaitkit("physics", GAITS / "wave.json", "--activations", 12)
    assert result.returncode == 0, result.stderr
    assert "distance:" in result.stdout and "upright:" in result.stdout


def test_bad_physics_table_one_line_exit_2(tmp_path):
    robot = tmp_path / "r.toml"
    robot.write_text((ROOT / "robots" / "servobot.toml").read_text() + "\n[physics]\nfriction = -1\n")
    result = gaitkit("physics", GAITS / "tripod.json", "--robot", robot)
    assert result.returncode == 2
    assert result.stderr.strip().count("\n") == 0
    assert str(robot) in result.stderr and "physics.friction" in result.stderr
    assert "Traceback" not in result.stderr


def write_experiment(directory, gaits, distances):
    """A minimal experiment directory: population-K/snapshots/gen-NNNNNN.json and experiment.json."""
    for (population, generation), name in gaits.items():
        path = directory / f"population-{population}" / "snapshots" / f"gen-{generation:06d}.json"
        path.parent.mkdir(parents=True, exist_ok=True)
        expanded = json.loads((GAITS / f"{name}.json").read_text())
        path.write_text(json.dumps({"expanded": expanded, "distance_cm": distances[name]}))
    (directory / "experiment.json").write_text("{}")


def test_physics_compare_writes_correlation(tmp_path):
    write_experiment(tmp_path, {(1, 100): "wave", (1, 200): "tripod", (2, 100): "random", (2, 200): "tripod"},
                     {"wave": 45.0, "tripod": 300.0, "random": -205.02})
    result = gaitkit("physics-compare", tmp_path)
    assert result.returncode == 0, result.stderr
    report = json.loads((tmp_path / "physics.json").read_text())
    snapshots = report["snapshots"]
    assert [(s["population"], s["generation"]) for s in snapshots] == [(1, 100), (1, 200), (2, 100), (2, 200)]
    assert snapshots[1]["physics_distance_cm"] == snapshots[3]["physics_distance_cm"] > 200
    assert [row["generation"] for row in report["figure4"]] == [100, 200]
    assert -1 <= report["correlation"] <= 1
    assert f"{report['correlation']:.3f}" in result.stdout.splitlines()[-2]
    for name in ("figure-4-physics.svg", "figure-5.svg"):
        assert (tmp_path / name).read_text().lstrip().startswith("<?xml")


def test_physics_compare_refuses_another_robots_distances(tmp_path):
    write_experiment(tmp_path, {(1, 100): "wave"}, {"wave": 44.0})
    result = gaitkit("physics-compare", tmp_path)
    assert result.returncode == 2
    assert "gen-000100.json: distance_cm" in result.stderr and result.stderr.strip().count("\n") == 0
    assert not (tmp_path / "physics.json").exists()
