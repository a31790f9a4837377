"""The progress line's companion: the notice that the CGA kernels are being compiled (gaitkit.progress)."""

import io
import time

from gaitkit.cga import run

from gaitkit import progress


def test_a_slow_warm_up_is_announced_and_its_end_said(monkeypatch):
    monkeypatch.setattr(run, "warm_up", lambda: time.sleep(0.3))
    stream = io.StringIO()
    progress.kernels_ready(stream, after=0.05)
    lines = stream.getvalue().splitlines()
    assert lines[0] == "gaitkit: compiling the CGA kernels, once per install (about 70 s on 2 cores) ..."
    assert lines[1].startswith("gaitkit: compiled in ") and len(lines) == 2


def test_kernels_loaded_from_the_cache_say_nothing(monkeypatch):
    calls = []
    monkeypatch.setattr(run, "warm_up", lambda: calls.append(1))
    stream = io.StringIO()
    progress.kernels_ready(stream, after=5)
    assert calls == [1] and stream.getvalue() == ""


def test_the_warm_up_runs_the_compiled_path_in_a_fresh_process():
    # In a process of its own: afterwards the run's kernels hold a compiled signature (from the disk cache or
    # compiled there), so the run timed after it compiles nothing.
    import subprocess
    import sys

    code = ("from gaitkit.cga import compiled, fitness, run\n"
            "run.warm_up()\n"
            "kernels = (compiled._generations, fitness.play_batch, compiled.repair_rows)   # those Python calls\n"
            "print(all(len(k.signatures) > 0 for k in kernels))")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert result.stdout.strip() == "True", result.stderr


def test_a_short_job_prints_nothing_and_a_long_one_its_steps_and_end(monkeypatch):
    clock = [100.0]
    monkeypatch.setattr(progress.time, "monotonic", lambda: clock[0])
    quick, slow = io.StringIO(), io.StringIO()
    short = progress.Progress("physics", 10, stream=quick, unit="activation", score=None, after=2.0)
    for done in range(1, 11):
        clock[0] += 0.1
        short(done)
    assert quick.getvalue() == ""
    long = progress.Progress("physics", 10, stream=slow, unit="activation", score=None, after=2.0)
    for done in range(1, 11):
        clock[0] += 1.0
        long(done)
    lines = slow.getvalue().splitlines()
    assert lines[0] == "physics: activation 2/10  1 activations/s  8 s left"
    assert lines[-1] == "physics: activation 10/10  1 activations/s  0 s left" and len(lines) == 9


def test_build_timing_names_stages_and_estimates_from_the_last_build(tmp_path, monkeypatch):
    from gaitkit.hdl.bitstream import build_stage

    from gaitkit.commands.build import BuildTiming

    monkeypatch.setenv("GAITKIT_CACHE_DIR", str(tmp_path / "cache"))
    assert build_stage(tmp_path) == "synthesis (Yosys)"
    (tmp_path / "gaitkit.json").write_text("{}")
    assert build_stage(tmp_path) == "place and route (nextpnr)"
    first = io.StringIO()
    timing = BuildTiming("icestick+loader", first)
    timing("synthesis (Yosys)", 1.0)
    timing("synthesis (Yosys)", 5.0)          # same stage, under 10 s later: quiet
    timing("place and route (nextpnr)", 6.0)
    assert first.getvalue().splitlines() == [
        "build: synthesis (Yosys), 1 s so far; no estimate yet (the first build of this kind here)",
        "build: place and route (nextpnr), 6 s so far; no estimate yet (the first build of this kind here)"]
    timing.done()
    second = io.StringIO()
    BuildTiming("icestick+loader", second)("synthesis (Yosys)", 0.0)
    assert "s left (the last took" in second.getvalue()


def test_hdl_simulation_reports_each_frame():
    from gaitkit.gait_compiler import compile_sequence
    from gaitkit.hdl import GaitController
    from gaitkit.hdl.verify import verify
    from gaitkit.sim.robot import default_robot
    from gaitkit.sim.sequence import ActivationSequence

    seen = []
    image = compile_sequence(ActivationSequence([], [0x555, 0xAAA]))
    result = verify(GaitController(default_robot(), image, 60e3), 1, progress=lambda done, total: seen.append(
        (done, total)))
    assert seen == [(k, result.frames) for k in range(1, result.frames + 1)]
