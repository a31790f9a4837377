"""``gaitkit verify --full-rate``: the controller's Verilog in CXXRTL at the real 12 MHz clock, against the
golden trace. The tests play 10 activations of the tripod (51 frames, 1 s of robot time) and 24 of the wave, a
few frames past where their state repeats; ``make bench`` plays 300 and 36,000."""

import hashlib
import json
import os

import pytest
from gaitkit.sim import trace as trace_module

from gaitkit.cli import main
from tests.cli import GAITS, ROOT, gaitkit


@pytest.mark.parametrize(("gait", "robot", "rle", "activations", "repeat"),
                         [("tripod.json", None, False, 10, (11, 41)),
                          ("wave.json", "servobot.toml", True, 24, (11, 116))])
def test_full_rate_matches_the_golden_trace(gait, robot, rle, activations, repeat, tmp_path):
    """Both gaits past the frame where their state repeats an earlier frame's: the frames after it are proven,
    not simulated, and must equal the golden trace too."""
    extra = (["--robot", ROOT / "robots" / robot] if robot else []) + (["--rle"] if rle else [])
    result = gaitkit("verify", GAITS / gait, "--full-rate", "--activations", activations, "--json", "--keep",
                     tmp_path, *extra)
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    frames = activations * 5 + 1
    assert report["match"] is True and report["rom"] == ("rle" if rle else "plain")
    assert (report["activations"], report["frames"]) == (activations, frames)
    assert report["activation_frames_checked"] == frames - 1
    assert report["cycles"] == frames * 240_000 + 1000
    first, again = repeat
    assert report["skip"] is True
    assert report["repeat"] == {"frame": again, "repeats_frame": first, "period_frames": again - first}
    assert (report["simulated_frames"], report["proven_frames"]) == (again, frames - again)
    assert report["simulated_cycles"] == again * 240_000
    assert report["cycles_per_second"] > 0 and report["realtime_ratio"] > 0
    assert (tmp_path / "gait_top.v").read_text().startswith("// gaitkit gait controller: module gait_top")
    assert (tmp_path / "design.cc").is_file()
    assert report["verilog_sha256"] == hashlib.sha256((tmp_path / "gait_top.v").read_bytes()).hexdigest()


def test_full_rate_text_report():
    result = gaitkit("verify", GAITS / "tripod.json", "--full-rate", "--activations", 2)
    assert result.returncode == 0, result.stderr
    lines = result.stdout.strip().splitlines()
    assert lines[0].startswith("full-rate OK: 11 frames x 12 servos (2 activations")
    assert lines[1] == "frames: 11 simulated, 0 proven (no frame's state repeated an earlier frame's)"
    assert "cycles/s" in lines[2] and "x real time" in lines[2]


def test_no_skip_simulates_every_cycle():
    result = gaitkit("verify", GAITS / "tripod.json", "--full-rate", "--activations", 2, "--no-skip", "--json")
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    assert (report["skip"], report["repeat"], report["simulated_frames"], report["proven_frames"]) == (False, None,
                                                                                                       11, 0)
    assert report["simulated_cycles"] == report["cycles"] == 11 * 240_000 + 1000
    text = gaitkit("verify", GAITS / "tripod.json", "--full-rate", "--activations", 2, "--no-skip")
    assert text.stdout.splitlines()[1] == "frames: 11 simulated (every cycle: --no-skip)"


def _perturb_golden_trace(monkeypatch, frame, servo):
    """Make the model's golden trace one step wider in ``frame`` for ``servo``."""
    real = trace_module.golden_trace

    def perturbed(robot, plan, activations):
        trace = real(robot, plan, activations)
        widths = [list(row) for row in trace.widths]
        widths[frame][servo] += 1
        return trace_module.Trace(trace.activations, tuple(map(tuple, widths)), trace.step_us)

    monkeypatch.setattr(trace_module, "golden_trace", perturbed)


def test_a_proven_frame_that_differs_is_caught(monkeypatch, capsys):
    """Frame 45 is past the tripod's repeat (frame 41): its pulses are proven, not simulated, and a golden
    trace differing there must still fail, naming it."""
    _perturb_golden_trace(monkeypatch, 45, 2)
    with pytest.raises(SystemExit) as exit_info:
        main(["verify", str(GAITS / "tripod.json"), "--full-rate", "--activations", "10"])
    assert exit_info.value.code == 1
    assert capsys.readouterr().err.startswith("gaitkit: error: frame 45 (t = 900.0 ms, during activation 9), servo 2 ")


def test_mismatch_names_the_frame_and_exits_1(monkeypatch, capsys):
    """A golden trace that differs in one frame must be caught by the whole CLI path, naming that frame."""
    _perturb_golden_trace(monkeypatch, 23, 7)
    with pytest.raises(SystemExit) as exit_info:
        main(["verify", str(GAITS / "tripod.json"), "--full-rate", "--activations", "6"])
    assert exit_info.value.code == 1
    assert capsys.readouterr().err == ("gaitkit: error: frame 23 (t = 460.0 ms, during activation 4), servo 7 (leg 3 "
                                       "L2, horizontal): HDL pulse 1666 us (19992 cycles), model 1667 us (20004 "
                                       "cycles)\n")


def test_full_rate_is_the_only_mode_and_its_flag_is_optional():
    plain = gaitkit("verify", GAITS / "tripod.json", "--activations", 2)
    flagged = gaitkit("verify", GAITS / "tripod.json", "--full-rate", "--activations", 2)
    assert plain.returncode == flagged.returncode == 0, plain.stderr
    assert plain.stdout.splitlines()[0] == flagged.stdout.splitlines()[0]
    assert plain.stdout.startswith("full-rate OK: 11 frames x 12 servos (2 activations")


def test_bad_robot_is_one_line(tmp_path):
    robot = tmp_path / "robot.toml"
    robot.write_text("format = 1\n")
    result = gaitkit("verify", GAITS / "tripod.json", "--full-rate", "--robot", robot)
    assert result.returncode == 2
    assert len(result.stderr.strip().splitlines()) == 1 and str(robot) in result.stderr


def test_missing_compiler_is_a_tool_failure(tmp_path):
    env = {**os.environ, "CXX": str(tmp_path / "no-such-g++")}
    result = gaitkit("verify", GAITS / "tripod.json", "--full-rate", "--activations", 1, env=env)
    assert result.returncode == 3
    assert result.stderr.strip().splitlines()[-1] == (f"gaitkit: error: no C++ compiler '{tmp_path / 'no-such-g++'}' "
                                                      "found (set $CXX, or install g++)")


@pytest.mark.parametrize("clock", ["12000000.5", "5e5"])
def test_clock_is_a_float_like_every_commands_but_a_whole_number_of_hz(clock):
    """--clock is one type across commands (``12e6`` is accepted, as hdl-sim and build take it); the harness
    counts whole cycles, so a fraction of a hertz or less than 1 MHz is bad input before anything compiles."""
    result = gaitkit("verify", GAITS / "tripod.json", "--clock", clock, "--activations", 1)
    assert result.returncode == 2
    assert result.stderr.startswith("gaitkit: error: --clock: must be a whole number of Hz, at least 1e+06")
