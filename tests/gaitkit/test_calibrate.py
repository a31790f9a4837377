"""``gaitkit calibrate`` end to end: from a measurements CSV and from a physics robot to a fitted robot TOML that
loads, names its sources, and predicts its walks better than the starting model."""

import json

from gaitkit.sim.physics.families import robot_variants
from gaitkit.sim.robot import default_robot, load_robot
from gaitkit.sim.robot_writer import robot_toml

from tests.cli import GAITS, gaitkit


def _walks_csv(tmp_path, robot, activations=60):
    """A measurements CSV of the bundled gaits walked on ``robot``'s model (so the truth is known exactly)."""
    from gaitkit.sim.model import walk
    from gaitkit.sim.sequence import load_sequence

    lines = ["gait,activations,distance_cm,lateral_cm,heading_deg"]
    for path in sorted(GAITS.glob("*.json")):
        w = walk(robot, load_sequence(path), activations)
        lines.append(f"{path},{activations},{w.distance_cm:.3f},{w.lateral_cm:.3f},{w.heading_deg:.3f}")
        lines.append(f"{path},{activations // 2},{walk(robot, load_sequence(path), activations // 2).distance_cm},,")
    csv = tmp_path / "walks.csv"
    csv.write_text("\n".join(lines) + "\n")
    return csv


def test_measurements_to_a_fitted_robot_with_its_sources(tmp_path):
    true = robot_variants(default_robot())["half-rate-R2"]
    csv = _walks_csv(tmp_path, true)
    out, report = tmp_path / "fitted.toml", tmp_path / "fit.json"
    result = gaitkit("calibrate", "--measurements", csv, "-o", out, "--evaluations", 150, "--held-out", 2,
                     "--report", report)
    assert result.returncode == 0, result.stderr
    fitted = load_robot(out)
    text = out.read_text()
    assert text.startswith("# Fitted by gaitkit")
    assert f"walks measured in {csv}" in text and "held-out walks (2)" in text
    assert fitted.name == "ServoBot (nominal) [calibrated]"
    data = json.loads(report.read_text())
    assert data["truth"]["kind"] == "measurements" and len(data["truth"]["held_out_rows"]) == 2
    assert len(data["fitted_walks"]) + len(data["held_out_walks"]) == 2 * len(list(GAITS.glob("*.json")))
    assert data["summaries"]["fitted"]["after"]["mean_abs_distance_cm"] < \
        data["summaries"]["fitted"]["before"]["mean_abs_distance_cm"]
    assert "held-out (2)" in result.stdout and "wrote" in result.stdout


def test_physics_robot_probes_held_out_and_fitted_file(tmp_path):
    true = tmp_path / "true.toml"
    true.write_text(robot_toml(robot_variants(default_robot())["half-rate-R2"]))
    out = tmp_path / "fitted.toml"
    result = gaitkit("calibrate", "--physics-robot", true, "-o", out, "--probes", 6, "--held-out", 1,
                     "--activations", 40, "--evaluations", 40)
    assert result.returncode == 0, result.stderr
    assert "walked 6 probes" in result.stdout and "walked 8 held-out gaits" in result.stdout
    assert f"the physics of {true}" in out.read_text()
    load_robot(out)


def test_bad_row_is_one_line_exit_2_and_writes_nothing(tmp_path):
    csv = tmp_path / "walks.csv"
    csv.write_text(f"gait,activations,distance_cm\n{GAITS / 'tripod.json'},100,twelve\n")
    out = tmp_path / "fitted.toml"
    result = gaitkit("calibrate", "--measurements", csv, "-o", out)
    assert result.returncode == 2
    assert result.stderr.strip() == f"gaitkit: error: {csv}: row 2, column distance_cm: must be a number, got 'twelve'"
    assert not out.exists() and sorted(p.name for p in tmp_path.iterdir()) == ["walks.csv"]


def test_walk_source_must_be_given_once_and_robots_must_load(tmp_path):
    out = tmp_path / "fitted.toml"
    both = gaitkit("calibrate", "--measurements", "a.csv", "--physics-robot", "b.toml", "-o", out)
    neither = gaitkit("calibrate", "-o", out)
    for result in (both, neither):
        assert result.returncode == 2 and "exactly one of --measurements and --physics-robot" in result.stderr
    missing = gaitkit("calibrate", "--physics-robot", tmp_path / "none.toml", "-o", out)
    assert missing.returncode == 2 and "none.toml" in missing.stderr and "Traceback" not in missing.stderr
    assert not out.exists()
