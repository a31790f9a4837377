"""``gaitkit physics``, ``physics-compare`` and ``experiment paper --physics`` end to end, through subprocesses."""

import json

from tests.cli import GAITS, ROOT, gaitkit


def test_physics_json():
    result = gaitkit("physics", GAITS / "tripod.json", "--activations", 30, "--json")
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    from gaitkit.sim.model import distance, subunits_to_cm
    from gaitkit.sim.robot import default_robot
    from gaitkit.sim.sequence import load_sequence

    tripod = load_sequence(GAITS / "tripod.json")
    assert data["model_distance_cm"] == subunits_to_cm(distance(default_robot(), tripod, 30))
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


def model_distances(*names):
    """Each bundled gait's model distance (cm, 300 activations) on the default robot."""
    from gaitkit.sim.model import distance, subunits_to_cm
    from gaitkit.sim.robot import default_robot
    from gaitkit.sim.sequence import load_sequence

    return {name: subunits_to_cm(distance(default_robot(), load_sequence(GAITS / f"{name}.json"))) for name in names}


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
                     model_distances("wave", "tripod", "random"))
    result = gaitkit("physics-compare", tmp_path)
    assert result.returncode == 0, result.stderr
    report = json.loads((tmp_path / "physics.json").read_text())
    snapshots = report["snapshots"]
    assert [(s["population"], s["generation"]) for s in snapshots] == [(1, 100), (1, 200), (2, 100), (2, 200)]
    assert snapshots[1]["physics_distance_cm"] == snapshots[3]["physics_distance_cm"] > 200
    assert [row["generation"] for row in report["figure4"]] == [100, 200]
    assert -1 <= report["correlation"] <= 1
    assert f"{report['correlation']:.3f}" in result.stdout.splitlines()[-3]
    assert "in-sample" in result.stdout.splitlines()[-2]
    for name in ("figure-4-physics.svg", "figure-5.svg"):
        assert (tmp_path / name).read_text().lstrip().startswith("<?xml")


def test_physics_compare_refuses_another_robots_distances(tmp_path):
    write_experiment(tmp_path, {(1, 100): "wave"}, {"wave": model_distances("wave")["wave"] - 1})
    result = gaitkit("physics-compare", tmp_path)
    assert result.returncode == 2
    assert "gen-000100.json: distance_cm" in result.stderr and result.stderr.strip().count("\n") == 0
    assert not (tmp_path / "physics.json").exists()


def test_experiment_paper_with_physics(tmp_path):
    out = tmp_path / "experiment"
    result = gaitkit("experiment", "paper", "--physics", "--populations", 2, "--population", 8,
                     "--generations", 20, "--snapshots", "10,20", "--out", out)
    assert result.returncode == 0, result.stderr
    document = json.loads((out / "experiment.json").read_text())
    physics = document["physics"]
    assert [(s["population"], s["generation"]) for s in physics["snapshots"]] == [(1, 10), (1, 20), (2, 10), (2, 20)]
    for snapshot in physics["snapshots"]:
        path = out / f"population-{snapshot['population']}" / "snapshots" / f"gen-{snapshot['generation']:06d}.json"
        assert json.loads(path.read_text())["distance_cm"] == snapshot["model_distance_cm"]
        assert isinstance(snapshot["physics_distance_cm"], float)
    assert "correlation" in physics and physics["robot"]["sha256"] == document["robot"]["sha256"]
    assert "correlation (Pearson r" in result.stdout
    assert (out / "figure-5.svg").exists() and (out / "figure-4-physics.svg").exists()


def test_physics_compare_undefined_correlation_is_null(tmp_path):
    write_experiment(tmp_path, {(1, 100): "standing", (2, 100): "standing"}, {"standing": 0.0})
    result = gaitkit("physics-compare", tmp_path)
    assert result.returncode == 0, result.stderr
    assert json.loads((tmp_path / "physics.json").read_text())["correlation"] is None
    assert "undefined" in result.stdout


def test_physics_compare_families_reports_held_out_per_family(tmp_path):
    out = tmp_path / "heldout.json"
    result = gaitkit("physics-compare", "--families", "standing,tripod-like", "--count", "2", "--seed", "4", "-o", out)
    assert result.returncode == 0, result.stderr
    assert "seed 4: held-out" in result.stdout and "tripod-like" in result.stdout and "pooled" in result.stdout
    report = json.loads(out.read_text())
    assert report["set"] == "held-out" and report["summary"]["nominal"]["pooled"]["n"] == 4
    for args, words in ((("--families", "nope"), "--families: must name some of"),
                        (("--families", "all", tmp_path), "either DIRECTORY or --families"),
                        ((), "DIRECTORY: missing")):
        bad = gaitkit("physics-compare", *args)
        assert bad.returncode == 2 and words in bad.stderr and bad.stderr.count("\n") == 1


def test_path_chart_and_animation(tmp_path):
    from PIL import Image

    chart, gif = tmp_path / "path.png", tmp_path / "walk.gif"
    result = gaitkit("physics", GAITS / "ripple.json", "--activations", 8, "--path", chart, "--animate", gif)
    assert result.returncode == 0, result.stderr
    assert f"wrote {chart}" in result.stdout and f"wrote {gif}" in result.stdout
    with Image.open(chart) as image:
        assert image.format == "PNG" and image.size[0] >= 500
    with Image.open(gif) as animation:
        assert animation.format == "GIF" and animation.n_frames == 9      # the start and one per activation
    assert sorted(p.name for p in tmp_path.iterdir()) == ["path.png", "walk.gif"]


def test_unwritable_animation_is_bad_input_before_anything_runs(tmp_path):
    (tmp_path / "a-file").write_text("")
    result = gaitkit("physics", GAITS / "tripod.json", "--animate", tmp_path / "a-file" / "x.gif",
                     "--activations", 3)
    assert result.returncode == 2 and result.stderr.count("\n") == 1 and "x.gif" in result.stderr


def test_animation_falls_back_to_the_top_view_where_mujoco_cannot_render(tmp_path, monkeypatch):
    from gaitkit.sim.physics import render

    def unavailable(*args, **kwargs):
        raise render.RenderUnavailable("MuJoCo cannot render offscreen (MUJOCO_GL='egl'): no EGL here")

    monkeypatch.setattr(render, "render_walk", unavailable)
    gif = tmp_path / "walk.gif"
    auto = gaitkit("physics", GAITS / "tripod.json", "--activations", 3, "--animate", gif)
    assert auto.returncode == 0 and "drawing the top view instead" in auto.stderr
    assert f"wrote {gif} (seen from above)" in auto.stdout and gif.read_bytes().startswith(b"GIF8")
    forced = gaitkit("physics", GAITS / "tripod.json", "--activations", 3, "--animate", gif, "--view", "3d")
    assert forced.returncode == 3 and "use --view top" in forced.stderr and forced.stderr.count("\n") == 1
