"""The HDL commands end to end: trace, hdl-sim (pass, mismatch, VCD), verilog, and their bad input."""

import json
import subprocess
import sys
from pathlib import Path

from tests.cli import GAITS, ROOT, gaitkit


def test_trace_json():
    result = gaitkit("trace", GAITS / "tripod.json", "--activations", 3, "--json")
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    assert data["step_us"] == 1 and data["frame_steps"] == 20000 and data["frame_latency"] == 1
    assert len(data["frames"]) == 16 and data["activations"] == ["0x969"] * 3
    assert data["frames"][0]["shows_activation"] is None
    assert data["frames"][0]["widths_us"] == [1000, 2000, 2000, 1000] * 3
    assert [f["shows_activation"] for f in data["frames"][1:7]] == [0] * 5 + [1]
    assert data["frames"][1]["widths_us"][0] == 2000  # leg 0 lifted by the first 0x969
    assert data["servos"][3] == {"servo": 3, "leg": 1, "axis": "horizontal", "activation_bit": 8,
                                 "low_steps": 1000, "high_steps": 2000}
    assert data["robot"]["sha256"] and data["gaitkit"]


def test_trace_text_at_a_scaled_clock():
    result = gaitkit("trace", GAITS / "wave.json", "--activations", 1, "--clock", 120e3)
    assert result.returncode == 0, result.stderr
    assert "step 100 us" in result.stdout and len(result.stdout.splitlines()) == 2 + 6


def test_trace_activation_time():
    result = gaitkit("trace", GAITS / "tripod.json", "--activations", 2, "--activation-ms", 40, "--json")
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    assert data["frames_per_activation"] == 2
    assert [f["shows_activation"] for f in data["frames"]] == [None, 0, 0, 1, 1]
    bad = gaitkit("trace", GAITS / "tripod.json", "--activation-ms", 30)
    assert bad.returncode == 2 and bad.stderr.startswith("gaitkit: error: --activation-ms: ") and "30000" in bad.stderr


def test_hdl_sim_passes_and_writes_a_vcd(tmp_path):
    vcd = tmp_path / "waves" / "tripod.vcd"
    result = gaitkit("hdl-sim", GAITS / "tripod.json", "--activations", 1, "--clock", 60e3, "--rle", "--vcd", vcd)
    assert result.returncode == 0, result.stderr
    assert "6 frames x 12 servos match the model" in result.stdout
    assert vcd.read_text().startswith("$date") or "$timescale" in vcd.read_text()
    gtkw = vcd.with_suffix(".gtkw").read_text()
    assert f'[dumpfile] "{vcd}"' in gtkw and "pwm" in gtkw
    assert sorted(p.name for p in vcd.parent.iterdir()) == ["tripod.gtkw", "tripod.vcd"]


def test_hdl_sim_mismatch_exits_1_naming_frame_and_servo():
    # Corrupt the golden trace the command compares with: the HDL must then be reported as wrong.
    code = (
        "import sys, dataclasses, gaitkit.hdl.verify as v\n"
        "real = v.golden_trace\n"
        "def shifted(robot, plan, played):\n"
        "    t = real(robot, plan, played)\n"
        "    widths = [list(f) for f in t.widths]; widths[2][5] += 1\n"
        "    return dataclasses.replace(t, widths=tuple(map(tuple, widths)))\n"
        "v.golden_trace = shifted\n"
        "from gaitkit.cli import main\n"
        f"main(['hdl-sim', {str(GAITS / 'tripod.json')!r}, '--activations', '1', '--clock', '60000'])\n"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert result.returncode == 1, result.stderr
    # The message of `gaitkit verify --full-rate`'s comparison too (hdl.pulses.compare).
    assert result.stderr == ("gaitkit: error: frame 2 (t = 40.0 ms, during activation 0), servo 5 (leg 2 R2, "
                             "horizontal): HDL pulse 1600 us (96 cycles), model 1800 us (108 cycles)\n")


def test_hdl_sim_bad_clock_exit_2():
    result = gaitkit("hdl-sim", GAITS / "tripod.json", "--clock", 1000)
    assert result.returncode == 2
    assert result.stderr.strip().count("\n") == 0 and "--clock" in result.stderr and "1000" in result.stderr


def test_verilog_writes_the_top_module(tmp_path):
    out = tmp_path / "gait_top.v"
    result = gaitkit("verilog", GAITS / "wave.json", "--clock", 12e6, "-o", out)
    assert result.returncode == 0, result.stderr
    text = out.read_text()
    assert "module gait_top(" in text and "// image_sha256: " in text
    for port in ("input clk", "input rst", "output [11:0] pwm", "output [11:0] activation", "output [7:0] address"):
        assert port in text.replace("wire ", "")


def test_verilog_bad_gait_exit_2_and_nothing_written(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text("[1, 2]")
    out = tmp_path / "gait_top.v"
    result = gaitkit("verilog", bad, "-o", out)
    assert result.returncode == 2 and str(bad) in result.stderr and "Traceback" not in result.stderr
    assert not out.exists() and not list(Path(tmp_path).glob(".*"))
