"""``gaitkit report`` end to end on evolve and experiment directories made by a tiny real evolution."""

import json
from html.parser import HTMLParser

import numpy as np
import pytest
from gaitkit.sim.robot import default_robot

from gaitkit.cli import main
from tests.cli import GAITS, ROOT, gaitkit
from tests.gaitkit.render.test_html import external_references
from tests.gaitkit.run_fixtures import sealed, write_evolve_dir, write_experiment_dir


@pytest.fixture(scope="module")
def experiment(tmp_path_factory):
    path = tmp_path_factory.mktemp("experiment")
    write_experiment_dir(path, default_robot(), physics=True)
    return path


class Images(HTMLParser):
    def __init__(self):
        super().__init__()
        self.images = []

    def handle_starttag(self, tag, attrs):
        if tag == "img":
            self.images.append(dict(attrs)["src"])


def test_experiment_report(experiment, tmp_path):
    from PIL import Image

    out = tmp_path / "rep"
    result = gaitkit("report", experiment, "--out", out)
    assert result.returncode == 0, result.stderr
    page = out / "report.html"
    assert result.stdout.strip() == str(page)
    text = page.read_text()
    assert external_references(text) == []
    parser = Images()
    parser.feed(text)
    assert len(parser.images) == 4 + 3 and all(src.startswith("data:image/png;base64,") for src in parser.images)
    for name in ("fitness.png", "figure4.png", "figure5.png", "path.png", "gait-population-1.png",
                 "gait-population-3.png"):
        image = np.asarray(Image.open(out / name).convert("RGB"))
        assert image.shape[0] >= 300 and image.shape[1] >= 500 and image.std() > 10
    recorded = json.loads((experiment / "experiment.json").read_text())
    for generation in recorded["snapshots"]:
        assert f"<td>{round(recorded['mean_distance_cm'][str(generation)], 2)}</td>" in text
    assert "physics cm" in text and "duty R1" in text and "Model vs physics" in text
    assert "The best gait in physics, from above" in text and "cm along the starting heading" in text
    assert text.count("<td class=\"text\">static stability margin</td>") == 3 and ">5 L3</td>" in text
    assert "<pre>" not in text      # gait sections are tables, not terminal dumps
    # Each gait's metrics table and chart title name both tripod verdicts.
    assert text.count("<td class=\"text\">tripod in nature</td>") == text.count(
        "<td class=\"text\">gait class</td>") == 3
    assert text.count("; tripod in nature: ") == 3
    assert "warning" not in result.stderr


def test_the_fixture_records_what_the_experiment_records(experiment):
    from gaitkit.cga.evolution import Config
    from gaitkit.cga.experiment import experiment_document, run_paper_experiment
    from gaitkit.sim.analysis import analyse, tripod_in_nature
    from gaitkit.sim.sequence import ActivationSequence

    robot = default_robot()
    small = run_paper_experiment(robot, Config(population=4, generations=2, snapshots=(2,)), populations=1)
    production = experiment_document(small, "test")
    fixture = json.loads((experiment / "experiment.json").read_text())
    assert [set(p) for p in fixture["populations"]] == [set(production["populations"][0])] * 3
    for index, entry in enumerate(fixture["populations"], start=1):
        best = json.loads((experiment / f"population-{index}" / "best.json").read_text())
        sequence = ActivationSequence.from_marked(best["expanded"])
        assert entry["tripod"] == tripod_in_nature(robot, sequence)
        assert entry["class"] == analyse(robot, sequence).classification


def test_evolve_report_default_location(tmp_path):
    run = tmp_path / "run"
    best = write_evolve_dir(run, default_robot(), seed=5, generations=12, snapshots=(4, 12))
    result = gaitkit("report", run)
    assert result.returncode == 0, result.stderr
    text = (run / "report" / "report.html").read_text()
    assert f"<td>{round(best['distance_cm'], 2)}</td>" in text and "No physics distances recorded" in text
    assert "Model vs physics" not in text and not (run / "report" / "figure5.png").exists()
    assert (run / "report" / "gait-run.png").is_file() and (run / "report" / "figure4.png").is_file()


def test_stats_header_is_the_cgas_and_older_directories_still_load(tmp_path):
    from gaitkit.cga.results import STATS_HEADER

    from gaitkit import runs

    assert ",".join(runs.STATS_HEADER) == STATS_HEADER
    run = tmp_path / "run"
    write_evolve_dir(run, default_robot(), seed=5, generations=6, snapshots=(6,))
    stats = run / "stats.csv"
    # An evolve directory from before restarts: no restarts column, and (older still) no digests: read only
    # on the user's word.
    stats.write_text("\n".join(line.rsplit(",", 1)[0] for line in stats.read_text().splitlines()) + "\n")
    for result in (run / "best.json", *(run / "snapshots").iterdir()):
        data = json.loads(result.read_text())
        for key in ("digest", "stats_sha256"):
            data.pop(key, None)
        result.write_text(json.dumps({**data, "version": 1}))
    assert runs.load_output(run, unsealed=True).stats["generation"] == list(range(1, 7))
    refused = gaitkit("report", run)
    assert refused.returncode == 2 and "best.json: version: 1 has no digest" in refused.stderr
    assert gaitkit("report", run, "--trust-unsealed").returncode == 0


def test_report_flags_recorded_numbers_the_model_disagrees_with(tmp_path):
    run = tmp_path / "run"
    write_evolve_dir(run, default_robot(), seed=6, generations=3, snapshots=(3,))
    data = json.loads((run / "best.json").read_text())
    data["distance_cm"] += 50          # sealed again: a result from another model version, not an edit
    (run / "best.json").write_text(json.dumps(sealed(data)))
    result = gaitkit("report", run)
    assert result.returncode == 0 and "warning: run: recorded distance" in result.stderr


@pytest.mark.parametrize("damage, message", [
    (lambda d: (d / "best.json").unlink(), "not an evolve or experiment output directory"),
    (lambda d: (d / "stats.csv").write_text("gen,best\n1,2\n"), "stats.csv: header"),
    (lambda d: (d / "best.json").write_text('{"format": "x"}'), "best.json: format"),
    (lambda d: (d / "best.json").write_text("{"), "best.json: not valid JSON"),
    (lambda d: _edit(d / "best.json", expanded=[1, 2]), "best.json: expanded"),
    (lambda d: _edit(d / "best.json", robot={"name": "x", "source": "x.toml", "sha256": "0" * 64}), "--robot"),
])
def test_bad_evolve_dir_one_line_exit_2(tmp_path, capsys, damage, message):
    # In-process through the CLI's entry point (the exception-to-exit-code mapping), to spare start-ups.
    run = tmp_path / "run"
    write_evolve_dir(run, default_robot(), seed=7, generations=3, snapshots=(3,))
    damage(run)
    with pytest.raises(SystemExit) as exit_info:
        main(["report", str(run)])
    stderr = capsys.readouterr().err
    assert exit_info.value.code == 2, stderr
    assert stderr.count("\n") == 1 and message in stderr and "Traceback" not in stderr
    assert not (run / "report").exists()


def _edit(path, **changes):
    """Change fields and seal the file again, to reach the check after the digest's."""
    data = json.loads(path.read_text())
    data.update(changes)
    path.write_text(json.dumps(sealed(data)))


def test_bad_experiment_dirs(tmp_path, experiment):
    missing = gaitkit("report", tmp_path / "nope")
    assert missing.returncode == 2 and "no such directory" in missing.stderr
    empty = gaitkit("report", tmp_path)
    assert empty.returncode == 2 and "not an evolve or experiment" in empty.stderr
    broken = tmp_path / "broken"
    broken.mkdir()
    data = json.loads((experiment / "experiment.json").read_text())
    (broken / "experiment.json").write_text(json.dumps(data))
    result = gaitkit("report", broken)
    assert result.returncode == 2 and "population-1" in result.stderr and result.stderr.count("\n") == 1


def test_unknown_robot_with_robot_option(tmp_path):
    run = tmp_path / "run"
    write_evolve_dir(run, default_robot(), seed=8, generations=3, snapshots=(3,))
    _edit(run / "best.json", robot={"name": "x", "source": "x.toml", "sha256": "0" * 64})
    result = gaitkit("report", run, "--robot", ROOT / "robots" / "servobot.toml")
    assert result.returncode == 0, result.stderr
    assert "not on the recorded robot" in result.stderr


def test_evolve_dir_without_snapshots(tmp_path, capsys):
    run = tmp_path / "run"
    write_evolve_dir(run, default_robot(), seed=9, generations=2, snapshots=())
    with pytest.raises(SystemExit) as exit_info:
        main(["report", str(run), "--out", str(tmp_path / "out")])
    assert exit_info.value.code == 0
    assert capsys.readouterr().out.strip() == str(tmp_path / "out" / "report.html")
    assert "No snapshots recorded." in (tmp_path / "out" / "report.html").read_text()
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["fitness.png", "gait-run.png", "report.html"]


@pytest.mark.parametrize(("damage", "field"), [
    (lambda side: side["figure4"].pop(), "physics.figure4: has no row for snapshot generation"),
    (lambda side: side["snapshots"][2].update(physics_distance_cm="far"), "physics.snapshots[2].physics_distance_cm"),
    (lambda side: side.pop("snapshots"), "physics.snapshots: must be a list of objects"),
])
def test_bad_physics_side_is_one_line_naming_the_field(tmp_path, experiment, damage, field):
    import shutil

    copy = tmp_path / "copy"
    shutil.copytree(experiment, copy)
    data = json.loads((copy / "experiment.json").read_text())
    damage(data["physics"])
    (copy / "experiment.json").write_text(json.dumps(sealed(data)))
    result = gaitkit("report", copy)
    assert result.returncode == 2 and field in result.stderr and result.stderr.count("\n") == 1, result.stderr


def test_no_physics_leaves_out_the_walk(tmp_path):
    run = tmp_path / "run"
    write_evolve_dir(run, default_robot(), seed=5, generations=4, snapshots=(4,))
    result = gaitkit("report", run, "--no-physics")
    assert result.returncode == 0, result.stderr
    assert "from above" not in (run / "report" / "report.html").read_text()
    assert not (run / "report" / "path.png").exists()


def test_pipeline_summary_reads_the_verify_and_build_records_beside_the_run(tmp_path):
    """The make-run layout: DIR/evolve (the run), DIR/verify.json (gaitkit verify -o) and
    DIR/bitstream-icestick/report.json (gaitkit build's report, made here by its own function from a resource
    report, since a real build takes a minute)."""
    import types

    from gaitkit.gait_compiler import compile_sequence
    from gaitkit.hdl.boards import board_by_name
    from gaitkit.hdl.report import ResourceReport
    from gaitkit.sim.sequence import ActivationSequence

    from gaitkit.commands.build import build_report as bitstream_report

    run = tmp_path / "evolve"
    best = write_evolve_dir(run, default_robot(), seed=5, generations=6, snapshots=(6,))
    sequence = ActivationSequence.from_marked(best["expanded"])
    board = board_by_name("icestick")
    resources = ResourceReport("icestick", "iCE40HX1K", 861, 1280, 400, 700, 60, 2, 16, 15, 96, 106.2, 12.0, "clk")
    bitstream = tmp_path / "gaitkit.bin"
    bitstream.write_bytes(b"\0")
    result = types.SimpleNamespace(report=resources, bitstream=bitstream, sha256="0" * 64, verilog_sha256="1" * 64)
    record = bitstream_report(run / "best.json", default_robot(), sequence, compile_sequence(sequence), board,
                              result, "test")
    (tmp_path / "bitstream-icestick").mkdir()
    (tmp_path / "bitstream-icestick" / "report.json").write_text(json.dumps(record))
    (tmp_path / "walk.gif").write_bytes(b"GIF89a")
    verified = gaitkit("verify", GAITS / "tripod.json", "--activations", 1, "-o", tmp_path / "verify.json")
    assert verified.returncode == 0, verified.stderr
    result = gaitkit("report", tmp_path, "--no-physics")      # make run's folder: the run is its evolve/
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == str(run / "report" / "report.html")
    text = (run / "report" / "report.html").read_text()
    assert "The pipeline at a glance" in text
    assert ("iCEstick (iCE40HX1K-TQ144): 861 of 1280 logic cells, 2 block RAMs, Fmax 106.2 MHz for the 12 MHz "
            "clock</td>") in text
    # The verified gait is the tripod, not this run's best: the summary says so.
    assert "6 frames x 12 servos equal the model at 12 MHz in CXXRTL" in text and "NOT this run&#x27;s best" in text
    assert "not walked (--no-physics)" in text and "words of 256" in text
    assert '<a href="../../walk.gif">the walk, animated (GIF)</a>' in text


def test_malformed_records_beside_the_run_are_shown_not_trusted(tmp_path):
    run = tmp_path / "evolve"
    write_evolve_dir(run, default_robot(), seed=5, generations=4, snapshots=(4,))
    (tmp_path / "verify.json").write_text('{"frames": 1e400, "clock_hz": 12e6, "match": true}')
    (tmp_path / "bitstream-x").mkdir()
    (tmp_path / "bitstream-x" / "report.json").write_text("[" * 100_000 + "]" * 100_000)
    result = gaitkit("report", run, "--no-physics")
    assert result.returncode == 0, result.stderr
    text = (run / "report" / "report.html").read_text()
    assert "verify.json: unreadable (OverflowError" in text
    assert "report.json: unreadable (RecursionError" in text
    (tmp_path / "verify.json").write_text('{"frames": 5, "clock_hz": 12e6, "match": false}')
    assert gaitkit("report", run, "--no-physics").returncode == 0
    assert "does not record a passed verification" in (run / "report" / "report.html").read_text()
