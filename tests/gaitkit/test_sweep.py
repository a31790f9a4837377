"""``gaitkit sweep`` and ``experiment --scheduler`` on a real Dask LocalCluster of two worker processes (one per
module): byte for byte the lone ``gaitkit evolve`` runs, through a killed worker and a killed sweep."""

import json
import os
import shlex
import signal
import subprocess
import sys
import threading
import time
from importlib import resources

import pytest

from tests.cli import ROOT, files, gaitkit

SERVOBOT = resources.files("gaitkit.robots").joinpath("servobot.toml").read_text()


@pytest.fixture(scope="module")
def scheduler():
    """The address of a LocalCluster of 2 worker processes with the CGA kernels loaded."""
    import logging

    from distributed import Client, LocalCluster
    from gaitkit.cga.run import warm_up

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                      silence_logs=logging.ERROR) as cluster, Client(cluster) as client:
        client.run(warm_up)
        yield cluster.scheduler_address


def write_spec(folder, text, robots=()):
    """``folder/spec.toml`` with ``text``; ``robots``: (file name, TOML text) written beside it."""
    folder.mkdir(parents=True, exist_ok=True)
    for name, robot in robots:
        (folder / name).write_text(robot)
    (folder / "spec.toml").write_text(text)
    return folder / "spec.toml"


def variant():
    """The ServoBot with slower back strokes: another robot, another run."""
    assert "activations_back = 3" in SERVOBOT
    return SERVOBOT.replace("activations_back = 3", "activations_back = 4").replace("(nominal)", "(slow back)")


def sweep_json(out):
    return json.loads((out / "sweep.json").read_text())


def lone_evolve(record, out):
    """Run the ``gaitkit evolve`` line sweep.json records for a run, into ``out``; its files."""
    words = shlex.split(record["command"])
    assert words[:2] == ["gaitkit", "evolve"] and "#" not in words
    result = gaitkit(*words[1:], "--out", out)
    assert result.returncode == 0, result.stderr
    return files(out)


def lock_holder(directory):
    """The pid holding the flock on ``directory`` (a run's task, cga.rundir), or None (/proc/locks)."""
    inode = f":{os.stat(directory).st_ino} "
    with open("/proc/locks") as handle:
        for line in handle:
            fields = line.split()
            if fields[1] == "FLOCK" and inode in line:
                return int(fields[4])
    return None


def test_a_12_run_sweep_equals_12_lone_evolve_runs(scheduler, tmp_path):
    spec = write_spec(tmp_path / "spec", """
robots = ["bundled", "slow.toml"]
profiles = ["paper"]
seeds = [0, { start = 5, count = 2 }]
checkpoint_every = 4
[cga]
population = 8
generations = 10
[settings.default]
[settings.plain]
restart_after = 0
straight = true
snapshots = [5, 10]
""", [("slow.toml", variant())])
    out = tmp_path / "out"
    result = gaitkit("sweep", spec, "--out", out, "--scheduler", scheduler)
    assert result.returncode == 0, result.stderr
    assert "sweep: 12/12 runs done" in result.stderr
    document = sweep_json(out)
    runs = document["runs"]
    assert len(runs) == 12 and {r["status"] for r in runs} == {"ran"}
    assert sorted(p.name for p in (out / "runs").iterdir()) == sorted(r["name"] for r in runs)
    assert document["seeds"] == [0, 5, 6] and document["engine"]["workers"] == 2
    assert document["robots"][1]["source"] == str(tmp_path / "spec" / "slow.toml")
    assert document["engine"]["versions"]["gaitkit"] and document["spec"]["sha256"]
    for record in runs:
        lone = lone_evolve(record, tmp_path / "lone" / record["name"])
        assert files(out / "runs" / record["name"]) == lone, record["name"]
        best = json.loads(lone["best.json"])
        assert (record["fitness"], record["distance_cm"]) == (best["fitness"], best["distance_cm"])
    summary = (out / "summary.csv").read_text().splitlines()
    assert summary[0].startswith("name,robot,profile,setting,seed,status,fitness,distance_cm")
    assert len(summary) == 13 and summary[1].startswith("bundled-paper-default-s0,bundled,paper,default,0,ran,")
    assert "plain: 6/6 runs" in result.stdout
    assert runs[-1]["command"] == (f"gaitkit evolve --robot {tmp_path / 'spec' / 'slow.toml'} --model paper --seed 6 "
                                   "--population 8 --generations 10 --restart-after 0 --snapshots 5,10 --straight")


def test_a_killed_worker_loses_nothing_and_changes_nothing(scheduler, tmp_path):
    from distributed import Client
    from gaitkit.cga.sweep import run_sweep
    from gaitkit.cga.sweep_spec import load_spec

    from gaitkit import __version__

    spec = load_spec(write_spec(tmp_path / "spec", """
robots = ["bundled"]
seeds = [{ start = 0, count = 2 }]
checkpoint_every = 10
[cga]
population = 16
generations = 300
"""))
    out = tmp_path / "out"
    target = out / "runs" / "bundled-gaitkit-default-s1"
    with Client(scheduler) as client:
        done = {}
        sweep = threading.Thread(target=lambda: done.update(run_sweep(spec, out, client, __version__)))
        sweep.start()
        killed, deadline = None, time.monotonic() + 120
        while killed is None and time.monotonic() < deadline:
            if (target / "checkpoint.json").is_file() and not (target / "best.json").exists():
                holder = lock_holder(target)
                if holder is not None:
                    os.kill(holder, signal.SIGKILL)
                    killed = holder
            time.sleep(0.005)
        sweep.join(timeout=180)
    assert killed is not None, "the run ended before a checkpoint could be caught"
    record = done["bundled-gaitkit-default-s1"]
    assert record["status"] == "resumed" and 0 < record["resumed_from"] < 300, record
    for name, record in done.items():
        assert files(out / "runs" / name) == lone_evolve(record, tmp_path / "lone" / name), name
    with pytest.raises(ProcessLookupError):
        os.kill(killed, 0)


def test_a_killed_sweep_run_again_skips_its_finished_runs(scheduler, tmp_path):
    spec = write_spec(tmp_path / "spec", """
robots = ["bundled"]
seeds = [{ start = 0, count = 3 }]
checkpoint_every = 25
[cga]
population = 16
generations = 150
""")
    out = tmp_path / "out"
    first = subprocess.Popen([sys.executable, "-m", "gaitkit", "sweep", spec, "--out", out, "--scheduler", scheduler],
                             cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    finished, deadline = {}, time.monotonic() + 120
    while not finished and time.monotonic() < deadline:
        for run in (out / "runs").glob("*") if (out / "runs").is_dir() else ():
            if (run / "best.json").is_file() and lock_holder(run) is None and run.name not in finished:
                finished[run.name] = {p: os.stat(run / p) for p in files(run)}
        time.sleep(0.01)
    first.send_signal(signal.SIGKILL)
    first.wait(timeout=30)
    with first.stderr:
        stderr = first.stderr.read().decode()
    assert finished, stderr
    assert first.returncode == -signal.SIGKILL
    assert len(list((out / "runs").glob("*/best.json"))) < 3, "the sweep ended before it was killed"

    again = gaitkit("sweep", spec, "--out", out, "--scheduler", scheduler)
    assert again.returncode == 0, again.stderr
    records = {r["name"]: r for r in sweep_json(out)["runs"]}
    for name, stats in finished.items():
        assert records[name]["status"] == "finished earlier"
        after = {p: os.stat(out / "runs" / name / p) for p in stats}
        assert {p: (s.st_ino, s.st_mtime_ns) for p, s in after.items()} == \
               {p: (s.st_ino, s.st_mtime_ns) for p, s in stats.items()}, name
    for name, record in records.items():
        assert files(out / "runs" / name) == lone_evolve(record, tmp_path / "lone" / name), name


def test_a_grid_point_with_a_bad_robot_fails_alone_and_the_report_shows_it(scheduler, tmp_path):
    from gaitkit.sim.physics.compare import run_comparison
    from gaitkit.sim.robot import default_robot
    from gaitkit.sim.sequence import ActivationSequence

    broken = SERVOBOT.replace("max_back = 300 ", 'max_back = "far" ', 1)
    assert broken != SERVOBOT
    spec = write_spec(tmp_path / "spec", """
robots = ["bundled", "broken.toml"]
seeds = [3]
[cga]
population = 8
generations = 10
[measure]
physics = true
""", [("broken.toml", broken)])
    out = tmp_path / "out"
    result = gaitkit("sweep", spec, "--out", out, "--scheduler", scheduler)
    assert result.returncode == 2 and "Traceback" not in result.stderr
    line = f"{tmp_path / 'spec' / 'broken.toml'}: defaults.max_back: "
    assert f"failed: broken-own-default-s3: {line}" in result.stderr
    assert result.stderr.strip().splitlines()[-1] == (f"gaitkit: error: {out / 'summary.csv'}: 1 of 2 runs failed "
                                                      "(each named above and in the summary)")
    rows = (out / "summary.csv").read_text().splitlines()
    assert rows[1].startswith("bundled-gaitkit-default-s3,bundled,gaitkit,default,3,ran,")
    assert rows[2].startswith("broken-own-default-s3,broken.toml,,default,3,failed,,,,,,,,") and line in rows[2]
    best = json.loads((out / "runs" / "bundled-gaitkit-default-s3" / "best.json").read_text())
    physics = run_comparison(default_robot(), [ActivationSequence.from_marked(best["expanded"])]).physics_cm[0]
    assert sweep_json(out)["runs"][0]["physics_distance_cm"] == physics

    report = gaitkit("report", out)
    assert report.returncode == 0, report.stderr
    page = (out / "report" / "report.html").read_text()
    assert "Failed runs" in page and "broken-own-default-s3" in page and "1 best gaits played in physics" in page
    assert sorted(p.name for p in (out / "report").iterdir()) == ["distances.png", "physics.png", "report.html",
                                                                  "tripod-rate.png"]


@pytest.mark.parametrize(("text", "line"), [
    ('robots = ["bundled"]\nseeds = [1, 1]\n', "seeds: seed 1 is given twice"),
    ('robots = ["bundled"]\nseeds = [0]\n[cga]\npopulation = 1\n', "cga.population: must be at least 2, got 1"),
    ('robots = ["bundled"]\nseeds = [0]\n[settings.x]\nmutation = 0.1\n',
     "settings.x.mutation: not a CGA setting (a field of gaitkit.cga.config.Config)"),
    ('robots = ["bundled"]\nseeds = [{ start = 0 }]\n', "seeds[0]: a range is a table { start = S, count = N }, "
                                                        "got ['start']"),
    ('robots = ["bundled"]\nseed = [0]\n', "seed: unknown key (expected cga, checkpoint_every, measure, profiles, "
                                           "robots, seeds, settings)"),
])
def test_a_malformed_spec_is_one_line_and_exit_2_before_anything_runs(tmp_path, text, line):
    spec = write_spec(tmp_path, text)
    result = gaitkit("sweep", spec, "--out", tmp_path / "out", "--scheduler", "tcp://127.0.0.1:1")
    assert (result.returncode, result.stderr) == (2, f"gaitkit: error: {spec}: {line}\n")
    assert not (tmp_path / "out").exists()


def test_experiment_on_a_scheduler_writes_what_it_writes_alone(scheduler, tmp_path):
    options = ("experiment", "paper", "--populations", 3, "--population", 8, "--generations", 20, "--seed", 4)
    alone = gaitkit(*options, "--out", tmp_path / "alone")
    assert alone.returncode == 0, alone.stderr
    on_dask = gaitkit(*options, "--out", tmp_path / "dask", "--scheduler", scheduler)
    assert on_dask.returncode == 0, on_dask.stderr
    assert "experiment paper: 3/3 runs done" in on_dask.stderr
    assert files(tmp_path / "dask") == files(tmp_path / "alone")
    assert on_dask.stdout == alone.stdout.replace(str(tmp_path / "alone"), str(tmp_path / "dask"))

