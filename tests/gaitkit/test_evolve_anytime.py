"""``gaitkit evolve --anytime-robot``: the physics of a worn robot, or a person, teaching the model during a run."""

import json
import signal
import subprocess
import sys
import time

import pytest
from gaitkit.sim.robot import default_robot, load_robot

from gaitkit import walkers
from gaitkit.runs import load_evolve
from tests.cli import ROOT, files, gaitkit

WORN = ROOT / "robots" / "servobot-worn.toml"
SMALL = ("--generations", 40, "--population", 16, "--every", 20, "--tests", 3, "--seed", 1)


@pytest.fixture(scope="module")
def learned(tmp_path_factory):
    out = tmp_path_factory.mktemp("anytime") / "run"
    result = gaitkit("evolve", *SMALL, "--anytime-robot", WORN, "--out", out)
    assert result.returncode == 0, result.stderr
    return out, result


def test_a_run_walks_the_true_robot_and_records_the_fitted_model(learned):
    out, result = learned
    assert sorted(files(out)) == ["best-walked.json", "best.json", "checkpoint.json", "fitted-robot.toml",
                                  "snapshots/gen-000040.json", "stats.csv"]
    assert result.stderr.count("gaits walked on the true robot") == 2
    best = json.loads((out / "best.json").read_text())
    record = best["anytime"]
    assert best["robot"]["sha256"] == default_robot().digest            # the file the run started from
    assert record["truth"]["sha256"] == load_robot(WORN).digest and record["truth"]["kind"] == "physics"
    assert [r["generation"] for r in record["rounds"]] == [20, 40]
    assert record["walks"] == sum(len(r["walks"]) for r in record["rounds"]) <= 6
    for r in record["rounds"]:
        for walk in r["walks"]:
            assert walk["activations"] == 100 and len(walk["measured"]) == len(walk["predicted"]) == 3
    fitted = load_robot(out / "fitted-robot.toml")
    changed = {c["name"] for c in record["fitted_changes"]}
    assert changed and fitted.legs != default_robot().legs
    assert "Truth: physics" in (out / "fitted-robot.toml").read_text()
    # stats.csv: the round columns at the round generations, empty elsewhere; the reader takes it.
    stats = load_evolve(out).stats
    assert stats["true_walks"][20] == len(record["rounds"][0]["walks"]) and stats["true_walks"][19] is None
    assert stats["model_error_cm"][40] == pytest.approx(record["rounds"][1]["model_error_cm"], abs=1e-4)
    assert "anytime:" in result.stdout and "fitted-robot.toml" in result.stdout
    # best-walked.json: the farthest of every walk, a gait file the other commands read.
    farthest = max((w for r in record["rounds"] for w in r["walks"]), key=lambda w: w["measured"][0])
    walked = json.loads((out / "best-walked.json").read_text())
    assert (walked["label"], walked["measured"]["distance_cm"]) == (farthest["label"], farthest["measured"][0])
    assert walked["expanded"] == farthest["sequence"] and f"{out / 'best-walked.json'}" in result.stdout
    assert gaitkit("simulate", out / "best-walked.json").returncode == 0


def test_the_same_seed_gives_the_same_files(learned, tmp_path):
    out, _ = learned
    again = gaitkit("evolve", *SMALL, "--anytime-robot", WORN, "--out", tmp_path / "again")
    assert again.returncode == 0, again.stderr
    assert files(tmp_path / "again") == files(out)


def test_a_killed_run_resumes_to_the_same_files(learned, tmp_path):
    out, _ = learned
    killed = tmp_path / "killed"
    args = [sys.executable, "-m", "gaitkit", "evolve", *map(str, SMALL), "--anytime-robot", str(WORN),
            "--checkpoint-every", "1", "--out", str(killed)]
    process = subprocess.Popen(args, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    checkpoint = killed / "checkpoint.json"
    deadline = time.monotonic() + 120
    while process.poll() is None and time.monotonic() < deadline:
        if checkpoint.exists() and '"rounds": [{' in checkpoint.read_text():
            break
        time.sleep(0.01)
    process.send_signal(signal.SIGKILL)
    assert process.wait(timeout=60) == -9, "the run ended before it could be killed"
    resumed = gaitkit("evolve", "--resume", killed)
    assert resumed.returncode == 0, resumed.stderr
    assert files(killed) == files(out)


def _answers(values):
    """A reader of standard input's lines that answers from ``values`` in turn ("" once they run out: the end of
    the input); an exception instance is raised instead."""
    asked = []

    def read():
        asked.append(len(asked))
        if not values:
            return ""
        value = values.pop(0)
        if isinstance(value, BaseException):
            raise value
        return value + "\n"

    return read, asked


ASK = ("--generations", 30, "--population", 16, "--every", 15, "--tests", 2, "--seed", 2)
#: Per walk: distance, lateral drift, heading (empty: not measured); a typing error is asked again.
WALKS = [["21.5", "", ""], ["x", "12", "-1.5", "4"], ["30", "", ""], ["9.25", "0", "0"]]


def test_ask_prints_each_gait_writes_it_and_records_what_was_typed(tmp_path, monkeypatch):
    read, asked = _answers([v for walk in WALKS for v in walk])
    monkeypatch.setattr(walkers, "_read_line", read)
    result = gaitkit("evolve", *ASK, "--anytime-robot", "ask", "--out", tmp_path / "run")
    assert result.returncode == 0, result.stderr
    assert len(asked) == 13 and "expected a number within +-10000, got 'x'" in result.stderr
    assert "walk generation 15 champion for 100 activations" in result.stderr
    gait = json.loads((tmp_path / "run" / "walk-next.json").read_text())
    assert gait["activations"] == 100 and -1 in gait["expanded"]
    record = json.loads((tmp_path / "run" / "best.json").read_text())["anytime"]
    measured = [w["measured"] for r in record["rounds"] for w in r["walks"]]
    assert measured == [[21.5, None, None], [12.0, -1.5, 4.0], [30.0, None, None], [9.25, 0.0, 0.0]]
    assert record["truth"] == {"kind": "ask", "source": "ask"}


def test_a_ctrl_c_at_a_question_keeps_the_answers_and_resume_asks_the_rest(tmp_path, monkeypatch):
    whole, _ = _answers([v for walk in WALKS for v in walk])
    monkeypatch.setattr(walkers, "_read_line", whole)
    assert gaitkit("evolve", *ASK, "--anytime-robot", "ask", "--out", tmp_path / "whole").returncode == 0
    # Interrupted while the second walk's heading is asked: the first walk is kept, the second asked again.
    first, _ = _answers([*WALKS[0], "x", "12", KeyboardInterrupt()])
    monkeypatch.setattr(walkers, "_read_line", first)
    out = tmp_path / "run"
    stopped = gaitkit("evolve", *ASK, "--anytime-robot", "ask", "--out", out)
    assert stopped.returncode == 130 and "gaitkit: interrupted" in stopped.stderr
    assert f"continue with gaitkit evolve --resume {out}" in stopped.stderr
    rest, asked = _answers([v for walk in WALKS[1:] for v in walk])
    monkeypatch.setattr(walkers, "_read_line", rest)
    resumed = gaitkit("evolve", "--resume", out)
    assert resumed.returncode == 0, resumed.stderr
    assert len(asked) == 10                                  # walks 2, 3 and 4 only
    assert files(out) == files(tmp_path / "whole")


def test_a_real_ctrl_c_at_the_first_question_keeps_a_checkpoint_to_resume(tmp_path):
    out = tmp_path / "run"
    process = subprocess.Popen([sys.executable, "-m", "gaitkit", "evolve", *map(str, ASK), "--anytime-robot", "ask",
                                "--out", str(out)], cwd=ROOT, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)
    seen = ""
    while "distance along the starting heading" not in seen:
        character = process.stderr.read(1)
        assert character, seen
        seen += character
    process.send_signal(signal.SIGINT)
    _, rest = process.communicate(timeout=60)
    assert process.returncode == 130, seen + rest
    assert "gaitkit: interrupted" in rest and f"continue with gaitkit evolve --resume {out}" in rest
    assert json.loads((out / "checkpoint.json").read_text())["generation"] == 15


def test_input_that_ends_before_a_walk_is_answered_is_bad_input(tmp_path):
    out = tmp_path / "run"
    result = subprocess.run([sys.executable, "-m", "gaitkit", "evolve", *map(str, ASK), "--anytime-robot", "ask",
                             "--out", str(out)], cwd=ROOT, input="21.5\n\n", capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 2, result.stderr
    lines = [line for line in result.stderr.splitlines() if line.startswith("gaitkit:")]
    assert lines == ["gaitkit: error: <stdin>: generation 15 champion: the input ended before its heading_deg "
                     f"was given; continue with gaitkit evolve --resume {out}"], result.stderr
    assert json.loads((out / "checkpoint.json").read_text())["generation"] == 15


@pytest.mark.parametrize(("robot", "message"), [
    ("missing.toml", "missing.toml: cannot read"),
    ("examples/sweep.toml", "examples/sweep.toml: robots: unknown key"),
])
def test_a_true_robot_that_fails_to_load_is_one_line_and_writes_nothing(tmp_path, robot, message):
    out = tmp_path / "run"
    result = gaitkit("evolve", *SMALL, "--anytime-robot", robot, "--out", out)
    assert result.returncode == 2 and result.stderr.count("\n") == 1, result.stderr
    assert message in result.stderr and not out.exists()


def test_anytime_settings_need_the_true_robot_and_stay_on_resume(learned, tmp_path):
    result = gaitkit("evolve", "--every", 10, "--out", tmp_path / "run")
    assert result.returncode == 2 and "--every: is a setting of anytime learning" in result.stderr
    out, _ = learned
    for extra in (("--tests", 2), ("--anytime-robot", "robots/servobot.toml")):
        result = gaitkit("evolve", "--resume", out, *extra)
        assert result.returncode == 2 and result.stderr.count("\n") == 1, result.stderr


def test_a_damaged_checkpoint_is_said_to_be_one_before_its_robots_are_checked(learned, tmp_path):
    import shutil

    out, _ = learned
    damaged = tmp_path / "damaged"
    shutil.copytree(out, damaged)
    text = (damaged / "checkpoint.json").read_text()
    digest = load_robot(WORN).digest
    assert text.count(digest) == 1
    (damaged / "checkpoint.json").write_text(text.replace(digest, ("0" if digest[0] != "0" else "1") + digest[1:]))
    result = gaitkit("evolve", "--resume", damaged)
    assert result.returncode == 2 and result.stderr.count("\n") == 1, result.stderr
    assert "digest: does not match the content" in result.stderr and "true robot" not in result.stderr


def test_the_defaults_shown_are_the_learners():
    from gaitkit.cga import anytime

    from gaitkit.commands import evolve

    assert (evolve.DEFAULT_EVERY, evolve.DEFAULT_TESTS) == (anytime.DEFAULT_EVERY, anytime.DEFAULT_TESTS)
    assert (evolve.MAX_EVERY, evolve.MAX_TESTS) == (anytime.MAX_EVERY, anytime.MAX_TESTS)


def test_the_report_shows_the_models_error_over_the_run_and_every_tested_gait(learned, tmp_path):
    out, _ = learned
    result = gaitkit("report", out, "-o", tmp_path / "report", "--no-physics")
    assert result.returncode == 0, result.stderr
    assert "analysed on the model the run ended on" in result.stderr
    page = (tmp_path / "report" / "report.html").read_text()
    record = json.loads((out / "best.json").read_text())["anytime"]
    assert "Anytime learning (run)" in page and (tmp_path / "report" / "anytime-run.png").is_file()
    walked = json.loads((out / "best-walked.json").read_text())
    assert f"Farthest on the true robot: {walked['label']}, {walked['measured']['distance_cm']:.1f} cm" in page
    section = page[page.index("Every tested gait"):]
    section = section[:section.index("</table>")]
    assert section.count("<tr>") - 1 == record["walks"]
    first = record["rounds"][0]["walks"][0]
    assert f"{round(first['measured'][0], 2)}" in section
    # The best gait is analysed on the model its distance was scored on: no disagreement is reported.
    assert "the model gives" not in result.stderr


def test_snapshots_name_the_model_that_scored_them(learned):
    from gaitkit.cga.chromosome import parse_chromosome
    from gaitkit.cga.expansion import expand
    from gaitkit.sim.model import fitness
    from gaitkit.sim.robot import parse_robot

    out, _ = learned
    for name in ("snapshots/gen-000040.json", "best.json"):
        document = json.loads((out / name).read_text())
        model = parse_robot(document["anytime"]["model_robot"])
        sequence = expand(parse_chromosome(document["chromosome"]))
        assert fitness(model, sequence) == document["fitness"], name


def test_a_malformed_anytime_record_is_one_line(learned, tmp_path):
    import shutil

    from gaitkit.sim.files import content_digest

    out, _ = learned
    copy = tmp_path / "run"
    shutil.copytree(out, copy)
    best = json.loads((copy / "best.json").read_text())
    best["anytime"]["rounds"][0]["walks"][0]["sequence"] = ["x"]
    del best["digest"]
    best["digest"] = content_digest(best)
    (copy / "best.json").write_text(json.dumps(best))
    result = gaitkit("report", copy, "-o", tmp_path / "report", "--no-physics")
    assert result.returncode == 2 and result.stderr.count("\n") == 1, result.stderr
    assert "anytime.rounds[0].walks[0].sequence" in result.stderr


def test_the_stats_columns_are_one_list():
    from gaitkit.cga import results

    from gaitkit import runs

    assert tuple(results.ANYTIME_COLUMNS.split(",")) == runs.ANYTIME_COLUMNS
