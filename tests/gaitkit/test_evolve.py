"""``gaitkit evolve``, ``expand`` and ``experiment`` end to end, through real subprocesses."""

import csv
import json
import os
import signal
import subprocess
import sys
import time

import pytest
from gaitkit.sim import files as files_module
from gaitkit.sim.files import content_digest
from gaitkit.sim.model import distance, fitness
from gaitkit.sim.robot import default_robot
from gaitkit.sim.sequence import ActivationSequence

from tests.cli import ROOT, files, gaitkit

SMALL = ("--generations", "30", "--population", "16")






def test_evolve_writes_results_that_the_model_confirms(tmp_path):
    out = tmp_path / "run"
    result = gaitkit("evolve", *SMALL, "--seed", 4, "--snapshots", "10,30", "--out", out)
    assert result.returncode == 0, result.stderr
    assert "generation 30/30" in result.stderr
    best = json.loads((out / "best.json").read_text())
    assert best["format"] == "gaitkit-evolve-result" and best["version"] == 2
    assert best["digest"] == content_digest(best) and best["stats_sha256"].startswith("sha256:")
    assert best["generation"] == 30 and best["seed"] == 4 and best["config"]["population"] == 16
    assert best["robot"]["sha256"] == default_robot().digest and best["gaitkit_version"]
    sequence = ActivationSequence.from_marked(best["expanded"])
    assert best["fitness"] == fitness(default_robot(), sequence)
    assert best["distance_cm"] == distance(default_robot(), sequence) / 6000
    assert sorted(files(out)) == ["best.json", "checkpoint.json", "snapshots/gen-000010.json",
                                  "snapshots/gen-000030.json", "stats.csv"]
    snapshot = json.loads((out / "snapshots" / "gen-000030.json").read_text())
    unsealed = ("digest", "stats_sha256")           # only best.json records stats.csv's digest
    assert {k: v for k, v in snapshot.items() if k not in unsealed} == {k: v for k, v in best.items()
                                                                        if k not in unsealed}
    assert snapshot["digest"] == content_digest(snapshot)
    with open(out / "stats.csv") as handle:
        rows = list(csv.DictReader(handle))
    assert list(rows[0]) == ["generation", "best_fitness", "mean_fitness", "min_fitness", "best_distance_cm",
                             "restarts"]
    assert [int(r["generation"]) for r in rows] == list(range(31))
    assert int(rows[-1]["best_fitness"]) == best["fitness"]
    best_fitness = [int(r["best_fitness"]) for r in rows]
    assert best_fitness == sorted(best_fitness)          # elitism: the best never gets worse
    # The result is a GAIT for the other commands, and so is its chromosome on its own.
    chromosome = tmp_path / "chromosome.json"
    chromosome.write_text(json.dumps(best["chromosome"]))
    for gait in (out / "best.json", chromosome):
        simulated = gaitkit("simulate", gait, "--json")
        assert json.loads(simulated.stdout)["distance_cm"] == best["distance_cm"]
    for gait in (chromosome, out / "best.json"):
        assert json.loads(gaitkit("expand", gait).stdout) == best["expanded"]


def test_same_seed_same_bytes(tmp_path):
    first, second, other = (gaitkit("evolve", *SMALL, "--seed", seed, "--out", tmp_path / name)
                            for name, seed in (("a", 7), ("b", 7), ("c", 8)))
    assert first.returncode == second.returncode == other.returncode == 0
    assert files(tmp_path / "a") == files(tmp_path / "b")
    assert files(tmp_path / "a")["stats.csv"] != files(tmp_path / "c")["stats.csv"]


#: A stall limit short enough that seed 3's 400 generations restart the population (3 times, on the current model).
RESTARTING = ("--restart-after", "50")


def _interrupted(out, sig, generations):
    process = subprocess.Popen([sys.executable, "-m", "gaitkit", "evolve", "--generations", str(generations),
                                "--checkpoint-every", "10", "--seed", "3", *RESTARTING, "--out", str(out)],
                               cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    checkpoint = out / "checkpoint.json"
    deadline = time.monotonic() + 120
    while not checkpoint.exists() and process.poll() is None and time.monotonic() < deadline:
        time.sleep(0.005)
    os.kill(process.pid, sig)
    _, stderr = process.communicate(timeout=60)
    return process.returncode, stderr


def test_resume_after_sigkill_and_ctrl_c_matches_an_uninterrupted_run(tmp_path):
    generations = 400
    reference = gaitkit("evolve", "--generations", generations, "--seed", 3, *RESTARTING, "--out", tmp_path / "whole")
    assert reference.returncode == 0, reference.stderr
    # The resumed runs must also pass through a restart of the population (the champion outlives it).
    assert int((tmp_path / "whole" / "stats.csv").read_text().splitlines()[-1].split(",")[-1]) >= 1
    for name, sig, expected in (("killed", signal.SIGKILL, -signal.SIGKILL), ("interrupted", signal.SIGINT, 130)):
        out = tmp_path / name
        code, stderr = _interrupted(out, sig, generations)
        assert code == expected, f"{name}: the run ended ({code}) before it could be stopped: {stderr}"
        assert not (out / "best.json").exists()
        stopped_at = json.loads((out / "checkpoint.json").read_text())["generation"]
        assert 0 < stopped_at < generations
        if sig == signal.SIGINT:
            assert "--resume" in stderr and "Traceback" not in stderr
        resumed = gaitkit("evolve", "--resume", out)
        assert resumed.returncode == 0, resumed.stderr
        assert files(out) == files(tmp_path / "whole"), name


def _kill_inside_a_write(out, args):
    """Start ``evolve ARGS`` and SIGKILL it the moment a temporary file of a write of its own appears in
    ``out`` once ``checkpoint.json`` exists; the names of the strays it left."""
    before = set(os.listdir(out)) if out.exists() else set()
    process = subprocess.Popen([sys.executable, "-m", "gaitkit", "evolve", *map(str, args)], cwd=ROOT,
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    while process.poll() is None and time.monotonic() < deadline:
        try:
            names = set(os.listdir(out)) - before
        except FileNotFoundError:
            continue
        if "checkpoint.json" in names | before and any(name.endswith(".tmp") for name in names):
            os.kill(process.pid, signal.SIGKILL)
            break
    process.wait(timeout=60)
    return sorted(n for n in set(os.listdir(out)) - before if n.endswith(".tmp")) if out.exists() else []


def test_kills_inside_checkpoint_writes_leave_nothing_behind(tmp_path):
    # Long enough that no attempt runs to the end before its kill, even on a loaded machine.
    args = ("--generations", 1000, "--population", 16, "--seed", 5)
    assert gaitkit("evolve", *args, "--out", tmp_path / "whole").returncode == 0
    out = tmp_path / "killed"
    # A fresh start over the stray of a writer killed before any checkpoint existed.
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    out.mkdir()
    (out / f".checkpoint.json.gaitkit-{files_module._host()}-{dead.stdout.strip()}-x.tmp").touch()
    # A checkpoint every generation: most of a run's time is spent writing one, so the kills land inside.
    strays = _kill_inside_a_write(out, (*args, "--checkpoint-every", 1, "--out", out))
    for _ in range(12):
        if len(strays) >= 4:
            break
        strays += _kill_inside_a_write(out, ("--resume", out))
    assert len(strays) >= 4, strays                            # the kills did land inside writes
    assert 0 < json.loads((out / "checkpoint.json").read_text())["generation"] < 1000
    assert gaitkit("evolve", "--resume", out).returncode == 0
    assert files(out) == files(tmp_path / "whole")


@pytest.mark.parametrize(("args", "words"), [
    (("--population", "1"), "--population: must be at least 2, got 1"),
    (("--generations", "0"), "--generations: must be at least 1, got 0"),
    (("--generations", "50", "--snapshots", "10,60"), "--snapshots: snapshot generation outside the run's 1..50"),
    (("--snapshots", "200,100"), "--snapshots: snapshot generations must increase"),
    (("--checkpoint-every", "0"), "--checkpoint-every: must be at least 1"),
    (("--restart-after", "-1"), "--restart-after: must be 0 (never) or a generation count, got -1"),
    (("--restart-after", "10000001"), "--restart-after: must be 0 (never) or a generation count, got 10000001"),
    (("--population", "100001"), "--population: must be at most 100000, got 100001"),
    (("--generations", "10000001"), "--generations: must be at most 10000000, got 10000001"),
    (("--seed", "-1"), "--seed: must lie in 0..9223372036854775807, got -1"),
    (("--seed", str(2**63)), f"--seed: must lie in 0..9223372036854775807, got {2**63}"),
])
def test_bad_options_one_line_exit_2_nothing_written(tmp_path, args, words):
    out = tmp_path / "out"
    result = gaitkit("evolve", *args, "--out", out)
    assert result.returncode == 2
    assert result.stderr.strip().count("\n") == 0 and words in result.stderr
    assert "Traceback" not in result.stderr
    assert not out.exists()


def test_restart_after_is_recorded_and_fixed_on_resume(tmp_path):
    out = tmp_path / "run"
    assert gaitkit("evolve", *SMALL, "--restart-after", "0", "--out", out).returncode == 0
    assert json.loads((out / "best.json").read_text())["config"]["restart_after"] == 0
    assert gaitkit("evolve", "--resume", out, "--restart-after", "5").returncode == 2


def test_bad_robot_and_resume_without_checkpoint(tmp_path):
    robot = tmp_path / "r.toml"
    robot.write_text((ROOT / "robots" / "servobot.toml").read_text().replace("max_back = 300", "max_back = -3"))
    for args in (("--robot", robot, "--out", tmp_path / "out"), ("--resume", tmp_path / "nothing")):
        result = gaitkit("evolve", *args)
        assert result.returncode == 2 and result.stderr.strip().count("\n") == 0
        assert "Traceback" not in result.stderr
    assert not (tmp_path / "out").exists() and not (tmp_path / "nothing").exists()


def test_existing_run_is_not_overwritten_silently(tmp_path):
    assert gaitkit("evolve", *SMALL, "--out", tmp_path).returncode == 0
    before = files(tmp_path)
    again = gaitkit("evolve", *SMALL, "--seed", 9, "--out", tmp_path)
    assert again.returncode == 2 and "--resume" in again.stderr
    assert files(tmp_path) == before
    assert gaitkit("evolve", *SMALL, "--seed", 9, "--out", tmp_path, "--overwrite").returncode == 0


@pytest.mark.parametrize(("content", "words"), [
    ('{"tail": [], "cycle": [["0x969", 0]], "coordinators": 0, "inhibitors": 0}', "cycle: expands to no activation"),
    ('{"tail": [], "cycle": [["0x1969", 1]], "coordinators": 0, "inhibitors": 0}', "cycle[0][0]"),
    ('{"tail": [], "cycle": [["0x969", 1]], "coordinators": 0, "inhibitors": 99999}', "inhibitors"),
    ("[1, 2", "not valid JSON"),
])
def test_malformed_chromosome_files(tmp_path, content, words):
    path = tmp_path / "chromosome.json"
    path.write_text(content)
    for command in ("expand", "simulate"):
        result = gaitkit(command, path)
        assert result.returncode == 2, command
        assert result.stderr.strip().count("\n") == 0 and words in result.stderr and str(path) in result.stderr
        assert "Traceback" not in result.stderr


def test_incomplete_chromosome(tmp_path):
    path = tmp_path / "chromosome.json"
    path.write_text('{"tail": [], "cycle": [["0x969", 1]], "coordinators": 0}')
    assert "inhibitors: missing field" in gaitkit("expand", path).stderr
    assert "not a gait" in gaitkit("simulate", path).stderr


def test_expand_paper_example(tmp_path):
    path = tmp_path / "c.json"
    path.write_text('{"tail": [["0xAAA", 1]], "cycle": [["0x555", 2]], "coordinators": 0, "inhibitors": "0x0020"}')
    result = gaitkit("expand", path, "--hex")
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout) == ["0xAAA", -1, "0x545", "0x545"]


def test_experiment_small_writes_evolve_dirs_and_figure_4(tmp_path):
    out = tmp_path / "exp"
    options = ("--generations", "20", "--population", "12")
    result = gaitkit("experiment", "paper", *options, "--populations", "2", "--seed", "5", "--out", out)
    assert result.returncode == 0, result.stderr
    document = json.loads((out / "experiment.json").read_text())
    assert document["format"] == "gaitkit-experiment" and document["snapshots"] == [20]
    assert [p["seed"] for p in document["populations"]] == [5, 6]
    finals = [json.loads((out / f"population-{k}" / "best.json").read_text())["distance_cm"] for k in (1, 2)]
    assert [p["final_distance_cm"] for p in document["populations"]] == finals
    assert document["mean_distance_cm"] == {"20": sum(finals) / 2}
    assert "Figure 4" in result.stdout and "population 2 (seed 6)" in result.stdout
    # Each population is exactly what `gaitkit evolve` makes alone with its seed.
    alone = gaitkit("evolve", *options, "--seed", "6", "--out", tmp_path / "alone")
    assert alone.returncode == 0, alone.stderr
    assert files(tmp_path / "alone") == files(out / "population-2")


def test_resume_checks_robot_and_options(tmp_path):
    out = tmp_path / "run"
    assert gaitkit("evolve", *SMALL, "--out", out).returncode == 0
    other = tmp_path / "other.toml"
    other.write_text((ROOT / "robots" / "servobot.toml").read_text().replace("contact_tolerance = 20",
                                                                             "contact_tolerance = 21"))
    before = files(out)
    for args, words in ((("--robot", other), "robot.sha256"), (("--seed", "3"), "--seed: cannot change")):
        result = gaitkit("evolve", "--resume", out, *args)
        assert result.returncode == 2 and words in result.stderr and result.stderr.count("\n") == 1
    assert files(out) == before
    assert gaitkit("evolve", "--resume", out).returncode == 0     # a finished run resumes to the same files
    assert files(out) == before


def test_model_and_straight_are_recorded_and_kept_on_resume(tmp_path):
    out = tmp_path / "run"
    assert gaitkit("evolve", *SMALL, "--model", "paper", "--straight", "--out", out).returncode == 0
    best = json.loads((out / "best.json").read_text())
    assert best["robot"]["model"] == "paper" and best["config"]["straight"] is True
    sequence = ActivationSequence.from_marked(best["expanded"])
    paper = default_robot().with_profile("paper")
    assert best["fitness"] == fitness(paper, sequence, straight=True)
    before = files(out)
    for args in (("--model", "gaitkit"), ("--straight",)):
        result = gaitkit("evolve", "--resume", out, *args)
        assert result.returncode == 2 and "cannot change on --resume" in result.stderr
    # Resumed without options, the run continues on the profile and fitness it recorded: the checkpoint's
    # fitness is evaluated again on them, and would not match on the others.
    assert gaitkit("evolve", "--resume", out).returncode == 0
    assert files(out) == before


def test_experiment_exact_is_the_paper_algorithm_and_model(tmp_path):
    out = tmp_path / "exp"
    result = gaitkit("experiment", "paper", "--exact", "--generations", "5", "--population", "8", "--populations",
                     "1", "--out", out)
    assert result.returncode == 0, result.stderr
    document = json.loads((out / "experiment.json").read_text())
    assert document["exact"] is True and document["robot"]["model"] == "paper"
    config = document["config"]
    assert (config["restart_after"], config["elite"], config["scaling"], config["gene_evaluation_guard"]) == (
        0, 0, "window", False)
    assert "paper model" in result.stdout and "tripods in nature:" in result.stdout
    for args in (("--restart-after", "5"), ("--model", "gaitkit"), ("--straight",)):
        bad = gaitkit("experiment", "paper", "--exact", *args, "--out", tmp_path / "bad")
        assert bad.returncode == 2 and "cannot be combined with --exact" in bad.stderr
    assert not (tmp_path / "bad").exists()


def test_model_choices_are_the_profiles():
    from gaitkit.sim.robot import MODEL_PROFILES

    from gaitkit.options import MODEL_CHOICES

    assert MODEL_CHOICES == MODEL_PROFILES


def test_experiment_bad_options_write_nothing(tmp_path):
    for args, words in ((("--populations", "0"), "--populations: must lie in 1..1000, got 0"),
                        (("--populations", "1001"), "--populations: must lie in 1..1000, got 1001"),
                        (("--seed", "-3"), "--seed: must lie in 0..9223372036854775807, got -3"),
                        (("--seed", str(2**63 - 2)), f"--seed: must leave SEED + 4 within 0..{2**63 - 1}"),
                        (("--population", "1"), "--population: must be at least 2"),
                        (("--generations", "10", "--snapshots", "20"), "--snapshots")):
        result = gaitkit("experiment", "paper", *args, "--out", tmp_path / "exp")
        assert result.returncode == 2 and words in result.stderr and result.stderr.count("\n") == 1
    assert not (tmp_path / "exp").exists()
