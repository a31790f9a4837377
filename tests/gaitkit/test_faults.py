"""Faults and concurrent runs (issue 16): forged or malformed checkpoints, unwritable or busy output
directories, reruns over earlier runs, and Ctrl-C at any moment."""

import json
from pathlib import Path

import pytest
from gaitkit.cga import checkpoint

from tests.cli import files, gaitkit

SMALL = ("--generations", "30", "--population", "16")




@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    out = tmp_path_factory.mktemp("finished") / "run"
    result = gaitkit("evolve", *SMALL, "--seed", 2, "--out", out)
    assert result.returncode == 0, result.stderr
    return files(out)


def _copy(finished, out):
    for name, data in finished.items():
        (out / name).parent.mkdir(parents=True, exist_ok=True)
        (out / name).write_bytes(data)
    return json.loads(finished["checkpoint.json"])


def _refused(out, words):
    before = files(out)
    result = gaitkit("evolve", "--resume", out)
    assert result.returncode == 2, result.stderr
    assert result.stderr.count("\n") == 1 and "Traceback" not in result.stderr
    assert words in result.stderr and str(out / "checkpoint.json") in result.stderr
    assert files(out) == before                   # nothing written


def _edited(document, change, redigest):
    change(document)
    if redigest:
        document["digest"] = checkpoint.digest(document)
    return json.dumps(document)


@pytest.mark.parametrize(("change", "words"), [
    (lambda d: d.update(robot=["servobot"]), "robot: must be an object"),
    (lambda d: d["robot"].pop("source"), "robot: must be an object"),
    (lambda d: d.update(generation="INF"), "not a finite number: Infinity"),
    (lambda d: d.update(state=[]), "not a gaitkit evolve checkpoint"),
    (lambda d: d["populations"][0].update(stats=7), "not a gaitkit evolve checkpoint"),
])
def test_malformed_checkpoint_is_one_line_exit_2(tmp_path, finished, change, words):
    document = _copy(finished, tmp_path)
    text = _edited(document, change, redigest=True).replace('"INF"', "Infinity")
    (tmp_path / "checkpoint.json").write_text(text)
    _refused(tmp_path, words)


@pytest.mark.parametrize(("change", "words"), [
    (lambda d: d["state"]["champion_fitness"].__setitem__(0, d["state"]["champion_fitness"][0] + 500000),
     "champion_fitness[0]: recorded"),
    (lambda d: d["state"]["fitness"][0].__setitem__(5, 900000), "state.fitness[0][5]: recorded 900000"),
    (lambda d: d.update(generation=-50), "generation: must lie in 0..30, got -50"),
    (lambda d: d.update(generation=20), "stats: must have one row for each generation 0..20"),
    (lambda d: d["populations"][0]["snapshots"][0].update(fitness=490700), "snapshots[30]: fitness"),
])
@pytest.mark.parametrize("redigest", [False, True])
def test_edited_checkpoint_is_refused(tmp_path, finished, change, words, redigest):
    document = _copy(finished, tmp_path)
    (tmp_path / "checkpoint.json").write_text(_edited(document, change, redigest))
    _refused(tmp_path, words if redigest else "digest: does not match the content")


def test_version_2_checkpoint_without_digest_resumes_only_when_trusted(tmp_path, finished):
    document = _copy(finished, tmp_path)
    del document["digest"]
    document["version"] = 2          # what a forger would write to skip the digest
    document["config"]["mutation_rate"] = 0.5
    (tmp_path / "checkpoint.json").write_text(json.dumps(document) + "\n")
    _refused(tmp_path, "version: 2 has no digest, so its content cannot be checked")
    document["config"]["mutation_rate"] = 0.05
    (tmp_path / "checkpoint.json").write_text(json.dumps(document) + "\n")
    result = gaitkit("evolve", "--resume", tmp_path, "--trust-unsealed")
    assert result.returncode == 0, result.stderr
    assert files(tmp_path) == finished


@pytest.mark.parametrize("command", [("evolve",), ("experiment", "paper", "--populations", "2")])
def test_unwritable_out_is_refused_before_any_computing(tmp_path, command):
    blocker = tmp_path / "file"
    blocker.write_text("")
    result = gaitkit(*command, *SMALL, "--out", blocker / "out")
    assert result.returncode == 2 and result.stderr.count("\n") == 1, result.stderr
    assert f"{blocker / 'out'}: cannot write there: Not a directory" in result.stderr
    assert "generation" not in result.stderr                 # refused before the first generation


def test_overwrite_leaves_nothing_of_the_earlier_run(tmp_path):
    out, fresh = tmp_path / "out", tmp_path / "fresh"
    assert gaitkit("evolve", *SMALL, "--seed", 9, "--snapshots", "10,20,30", "--out", out).returncode == 0
    assert gaitkit("evolve", *SMALL, "--out", out, "--overwrite").returncode == 0
    assert gaitkit("evolve", *SMALL, "--out", fresh).returncode == 0
    assert files(out) == files(fresh)                        # no gen-000010.json or gen-000020.json of seed 9


def test_a_second_run_on_a_busy_out_is_refused_and_a_killed_runs_lock_is_taken_over(tmp_path):
    import subprocess
    import sys
    import time

    from tests.cli import ROOT

    out = tmp_path / "run"
    args = ("evolve", "--generations", 1000, "--population", 16, "--checkpoint-every", 1, "--out", out)
    first = subprocess.Popen([sys.executable, "-m", "gaitkit", *map(str, args)], cwd=ROOT,
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 60
    while not (out / "checkpoint.json").exists() and first.poll() is None and time.monotonic() < deadline:
        time.sleep(0.005)
    second = gaitkit(*args[:-2], "--out", out, "--seed", 1)
    resumed = gaitkit("evolve", "--resume", out)
    first.kill()
    assert first.wait(timeout=60) == -9, "the first run ended before it could be killed"
    for result in (second, resumed):
        assert result.returncode == 2 and result.stderr.count("\n") == 1, result.stderr
        assert f"{out}: another gaitkit run is writing there" in result.stderr
    # The kernel dropped the killed run's lock: its run resumes to the end.
    result = gaitkit("evolve", "--resume", out)
    assert result.returncode == 0, result.stderr
    assert json.loads((out / "best.json").read_text())["generation"] == 1000


def test_experiment_refuses_an_evolve_run_in_its_population_folder(tmp_path):
    out, alone = tmp_path / "exp", tmp_path / "alone"
    assert gaitkit("evolve", *SMALL, "--seed", 9, "--snapshots", "10,30", "--out", out / "population-1").returncode == 0
    before = files(out)
    experiment = ("experiment", "paper", *SMALL, "--populations", 2, "--out", out)
    result = gaitkit(*experiment)
    assert result.returncode == 2 and result.stderr.count("\n") == 1, result.stderr
    assert "holds a run in population-1" in result.stderr and "--overwrite" in result.stderr
    assert files(out) == before and sorted(p.name for p in out.iterdir()) == ["population-1"]
    assert gaitkit(*experiment, "--overwrite").returncode == 0
    assert gaitkit("evolve", *SMALL, "--out", alone).returncode == 0
    assert files(out / "population-1") == files(alone)       # nothing of the seed-9 run left in it
    again = gaitkit(*experiment)
    assert again.returncode == 2 and "holds an earlier experiment" in again.stderr


def test_ctrl_c_while_the_command_line_starts_is_one_line_exit_130():
    import signal
    import subprocess
    import sys
    import time

    from gaitkit import __main__ as entry
    from gaitkit.cli import EXIT_INTERRUPTED
    from tests.cli import GAITS, ROOT

    assert entry._INTERRUPTED == EXIT_INTERRUPTED
    # -X importtime reports each import as it ends: the first of click's says the interpreter has started and
    # runs gaitkit's entry point, which is importing the CLI (the interpreter's own start-up, and runpy's
    # loading of gaitkit/__main__.py, come before any gaitkit code and are not gaitkit's to guard).
    for delay in (0, 0, 0.001, 0.002, 0.004, 0.008, 0.015, 0.03):
        process = subprocess.Popen([sys.executable, "-X", "importtime", "-m", "gaitkit", "simulate",
                                    str(GAITS / "tripod.json")], cwd=ROOT, stdout=subprocess.PIPE,
                                   stderr=subprocess.PIPE, text=True)
        while (line := process.stderr.readline()) and "click" not in line:
            pass
        time.sleep(delay)
        process.send_signal(signal.SIGINT)
        _, rest = process.communicate(timeout=60)
        # (click ends the terminal's "^C" line with an empty one when it stops a command.)
        lines = [text for text in rest.splitlines() if text and not text.startswith("import time:")]
        assert (process.returncode, lines) == (130, ["gaitkit: interrupted"]), (delay, rest[-2000:])


def test_a_dropped_interrupt_still_ends_in_exit_130():
    import subprocess
    import sys

    from tests.cli import ROOT

    # As if CPython had dropped the KeyboardInterrupt of a SIGINT that the entry point's handler recorded:
    # the command itself ends well, and the interrupt still decides the status.
    code = "import gaitkit.__main__ as entry; entry._seen.append(2); entry.run(['--help'])"
    result = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert (result.returncode, result.stderr) == (130, "gaitkit: interrupted\n")
    plain = subprocess.run([sys.executable, "-c", "import gaitkit.__main__ as entry; entry.run(['--help'])"],
                           cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert plain.returncode == 0 and plain.stderr == ""


def test_help_lists_the_exit_statuses():
    from gaitkit import cli

    text = gaitkit("--help").stdout
    for code, words in ((0, "success"), (cli.EXIT_MISMATCH, "mismatch"), (cli.EXIT_BAD_INPUT, "bad input"),
                        (cli.EXIT_TOOL_FAILED, "tool failure"), (cli.EXIT_INTERRUPTED, "interrupted")):
        assert any(line.split()[:1] == [str(code)] and words in line for line in text.splitlines()), code


@pytest.mark.parametrize("fail_at", [0, 1, 3])
def test_a_full_disk_is_one_line_and_the_last_checkpoint_resumes(tmp_path, monkeypatch, finished, fail_at):
    import errno

    from gaitkit.cga import results
    from gaitkit.sim import files as files_module

    real, calls = files_module.write_atomic, []

    def filling(path, data):
        calls.append(path)
        if len(calls) > fail_at:
            raise OSError(errno.ENOSPC, "No space left on device")
        real(path, data)

    monkeypatch.setattr(files_module, "write_atomic", filling)
    monkeypatch.setattr(results, "write_atomic", filling)
    out = tmp_path / "run"
    result = gaitkit("evolve", *SMALL, "--seed", 2, "--checkpoint-every", 10, "--out", out)
    assert result.returncode == 2 and "Traceback" not in result.stderr
    line = result.stderr.strip().splitlines()[-1]
    assert line.startswith(f"gaitkit: error: {out}: cannot write: No space left on device; ")
    monkeypatch.undo()
    if fail_at == 0:
        assert "no checkpoint was written yet" in line
        assert gaitkit("evolve", *SMALL, "--seed", 2, "--out", out, "--overwrite").returncode == 0
    else:
        generation = 10 * min(fail_at, 3)
        assert f"the checkpoint of generation {generation} is kept" in line and "--resume" in line
        assert gaitkit("evolve", "--resume", out).returncode == 0
    assert files(out) == finished


def test_experiment_on_a_full_disk_is_one_line_exit_2(tmp_path, monkeypatch):
    import errno

    from gaitkit.cga import results

    def full(path, data):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(results, "write_atomic", full)
    out = tmp_path / "exp"
    result = gaitkit("experiment", "paper", *SMALL, "--populations", 2, "--out", out)
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert result.stderr.strip().splitlines()[-1] == (f"gaitkit: error: {out}: cannot write: No space left on "
                                                      "device; the experiment is incomplete: run it again with "
                                                      "--overwrite")


@pytest.mark.parametrize(("name", "edit", "words"), [
    ("best.json", lambda d: d.update(fitness=d["fitness"] + 500000), "best.json: digest: does not match"),
    ("best.json", lambda d: d.pop("digest"), "best.json: digest: missing"),
    ("best.json", lambda d: d.update(version=True), "best.json: version: unsupported version"),
    ("best.json", lambda d: (d.pop("digest"), d.update(version=1, fitness=999999)), "best.json: version: 1 has no"),
    ("snapshots/gen-000030.json", lambda d: d.update(distance_cm=999.0), "gen-000030.json: digest: does not match"),
    ("stats.csv", None, "stats.csv: does not match the digest"),
])
def test_edited_results_are_refused_by_their_readers(tmp_path, finished, name, edit, words):
    out = tmp_path / "run"
    _copy(finished, out)
    if edit is None:
        (out / name).write_text((out / name).read_text().replace(",0\n", ",1\n", 1))
    else:
        document = json.loads((out / name).read_text())
        edit(document)
        (out / name).write_text(json.dumps(document))
    commands = [("report", out, "--out", tmp_path / "report")]
    if name != "stats.csv" and "version: 1" not in words:
        commands.append(("simulate", out / name))       # a result is a GAIT for every command (its sequence
                                                        # only: an unsealed one is read, see docs/analysis.md)
    for command in commands:
        result = gaitkit(*command)
        assert result.returncode == 2, result.stderr
        assert result.stderr.count("\n") == 1 and words in result.stderr and "Traceback" not in result.stderr
    assert not (tmp_path / "report").exists()


def test_an_edited_experiment_is_refused(tmp_path):
    out = tmp_path / "exp"
    assert gaitkit("experiment", "paper", "--populations", 2, *SMALL, "--out", out).returncode == 0
    assert gaitkit("report", out, "--out", tmp_path / "first").returncode == 0
    document = json.loads((out / "experiment.json").read_text())
    document["populations"][0]["tripod"] = not document["populations"][0]["tripod"]
    (out / "experiment.json").write_text(json.dumps(document))
    result = gaitkit("report", out, "--out", tmp_path / "second")
    assert result.returncode == 2 and "experiment.json: digest: does not match" in result.stderr


def test_a_full_stdout_is_one_line_exit_2():
    import subprocess
    import sys

    with open("/dev/full", "w") as full:
        result = subprocess.run([sys.executable, "-m", "gaitkit", "simulate", "examples/gaits/tripod.json"],
                                stdout=full, stderr=subprocess.PIPE, text=True, timeout=120,
                                cwd=Path(__file__).resolve().parents[2])
    assert result.returncode == 2
    assert result.stderr.strip() == "gaitkit: error: cannot write the output: No space left on device"


def test_usage_errors_and_odd_names_are_one_line(tmp_path):
    result = gaitkit("experiment", "--out", tmp_path / "x")
    assert result.returncode == 2 and result.stderr.count("\n") == 1 and "Choose from: paper" in result.stderr
    odd = tmp_path / "a\nb"
    odd.mkdir()
    (odd / "bad.json").write_text('[-1, "0x1000"]')
    result = gaitkit("simulate", odd / "bad.json")
    assert result.returncode == 2 and result.stderr.count("\n") == 1 and "a\\nb" in result.stderr


def test_a_line_break_in_the_gait_name_cannot_end_the_verilog_comment(tmp_path):
    odd = tmp_path / "x\nmodule evil; endmodule //"
    odd.mkdir()
    (odd / "g.json").write_bytes((Path(__file__).resolve().parents[2] / "examples/gaits/tripod.json").read_bytes())
    assert gaitkit("verilog", odd / "g.json", "-o", tmp_path / "v.v").returncode == 0
    assert not any(line.startswith("module evil") for line in (tmp_path / "v.v").read_text().splitlines())


def test_overwrite_replaces_any_earlier_output_and_nothing_else(tmp_path):
    exp = tmp_path / "exp"
    assert gaitkit("experiment", "paper", "--populations", 2, *SMALL, "--out", exp).returncode == 0
    assert gaitkit("report", exp).returncode == 0
    (exp / "notes.txt").write_text("mine")
    # An evolve run over an experiment: refused without --overwrite, then the experiment is gone.
    refused = gaitkit("evolve", *SMALL, "--out", exp)
    assert refused.returncode == 2 and "holds an earlier run" in refused.stderr
    assert gaitkit("evolve", *SMALL, "--seed", 3, "--out", exp, "--overwrite").returncode == 0
    fresh = tmp_path / "fresh"
    assert gaitkit("evolve", *SMALL, "--seed", 3, "--out", fresh).returncode == 0
    assert files(exp) == {**files(fresh), "notes.txt": b"mine"}
    # And an experiment over that evolve run, with a report in it: none of the run's files stay.
    assert gaitkit("report", exp).returncode == 0
    assert gaitkit("experiment", "paper", "--populations", 1, *SMALL, "--out", exp, "--overwrite").returncode == 0
    assert not any((exp / name).exists() for name in ("best.json", "checkpoint.json", "stats.csv", "snapshots",
                                                      "report"))
    assert sorted(p.name for p in exp.iterdir()) == ["experiment.json", "notes.txt", "population-1"]
