"""End to end through a real serial API: gaitkit sim-board (the controller's Verilog in CXXRTL at 12 MHz, its
UART on a pty), gaitkit upload of the tripod and then the wave; the logged PWM frames equal the model's trace
of the sequence actually played, both switch points included."""

import json
import signal
import subprocess
import sys
import time

import pytest
from gaitkit.gait_compiler import compile_sequence, play
from gaitkit.hdl import protocol as p
from gaitkit.hdl.simboard import SimBoard, compile_board, run_board
from gaitkit.hdl.top import GaitController
from gaitkit.sim.robot import default_robot
from gaitkit.sim.sequence import load_sequence
from gaitkit.sim.trace import golden_trace

from tests.cli import GAITS, ROOT, gaitkit


def image(name):
    return compile_sequence(load_sequence(GAITS / f"{name}.json"))


def crc_of(img):
    return f"0x{p.image_crc(img.words[:img.used]):04X}"


@pytest.fixture(scope="module")
def controller():
    return GaitController(default_robot(), image("ripple"), 12_000_000, loader=True)


def test_upload_tripod_then_wave_plays_the_models_trace(controller, tmp_path):
    frames_path = tmp_path / "frames.jsonl"
    link = tmp_path / "board"
    seen = []
    with SimBoard(controller, tmp_path / "work", link, frames=frames_path, on_frame=seen.append) as board:
        for name in ("tripod", "wave"):
            # Each upload wakes a board replaying a repeated state: the frames after it are simulated from a
            # restored state, and must still be the model's.
            assert board.replaying.wait(timeout=120)
            result = gaitkit("upload", GAITS / f"{name}.json", "--port", link, "--timeout", "5")
            assert result.returncode == 0, result.stderr
            assert f"CRC {crc_of(image(name))}" in result.stdout.splitlines()[-1]
        mark = len(seen)
        while len(seen) < mark + 12:
            time.sleep(0.05)
    assert board.wakes >= 2
    check_frames(controller, frames_path, ["ripple", "tripod", "wave"])


def test_skipping_gives_the_frames_of_simulating_every_cycle(controller, tmp_path):
    """The tripod's LOAD sent from the start, then 200 frames (4 s): the replies and frames are the same whether
    the repeated state is replayed (it is found, after the switch) or every cycle simulated."""
    simulator = compile_board(controller, tmp_path / "work")
    data = p.load_frame(image("tripod"))
    skipped = run_board(simulator, controller, 200, data)
    full = run_board(simulator, controller, 200, data, skip=False)
    assert [line for line in skipped if line.startswith("R ")] == ["R 47 30"]
    assert [line for line in skipped if not line.startswith("R ")] == full
    assert sum(line.startswith("F ") for line in full) == 200
    assert sum(line.startswith("T ") for line in full) == p.REPLY_LENGTH + 7


def check_frames(controller, frames_path, names):
    """The logged frames show the images ``names`` in turn, each switched in at an activation boundary, and
    every frame's widths equal the model's trace of the activations actually played."""
    records = [json.loads(line) for line in frames_path.read_text().splitlines()]
    assert [r["frame"] for r in records] == list(range(len(records)))
    crcs = [r["image_crc"] for r in records]
    images = [image(name) for name in names]
    starts = [0] + [crcs.index(crc_of(img)) for img in images[1:]]
    ends = starts[1:] + [len(crcs)]
    # The image CRC changes only at activation boundaries (every 5th frame), once per upload.
    assert crcs == [crc_of(img) for img, start, end in zip(images, starts, ends, strict=True)
                    for _ in range(end - start)]
    assert all(start % 5 == 0 for start in starts) and starts == sorted(set(starts))
    total = -(-len(records) // 5)
    played = []
    for img, start, end in zip(images, starts, [*starts[1:], 5 * total], strict=True):
        played += play(img, (end - start) // 5)
    trace = golden_trace(controller.robot, controller.plan, played)
    step_us = float(controller.plan.step_us)
    for record in records:
        expected = [w * step_us for w in trace.widths[record["frame"]]]
        assert record["widths_us"] == expected, f"frame {record['frame']}"
    return records


def test_corrupted_frames_leave_the_gait_undisturbed(controller, tmp_path):
    import numpy as np
    import serial

    from tests.hdl.test_loader import corruption_events

    rng = np.random.default_rng(1415)
    events, _ = corruption_events(rng, None, 40)
    frames_path = tmp_path / "frames.jsonl"
    link = tmp_path / "board"
    replies = []
    with SimBoard(controller, tmp_path / "work", link, frames=frames_path):
        port = serial.Serial(str(link), 115_200, timeout=5)
        pending = bytearray()
        for event in events[:-len(p.load_frame(image("wave"))) - 1]:     # the campaign's good frame: below
            if event[0] == "byte":
                pending.append(event[1])
            elif event[0] == "gap" and pending:
                port.write(pending)
                pending.clear()
                reply = port.read(p.REPLY_LENGTH + 7)       # every corrupted frame here gets a reply
                replies.append(p.parse_reply(reply))
        port.close()
        result = gaitkit("upload", GAITS / "tripod.json", "--port", link, "--timeout", "5")
        assert result.returncode == 0, result.stderr
        time.sleep(0.5)
    assert len(replies) == 40 and not any(r.ok for r in replies)
    check_frames(controller, frames_path, ["ripple", "tripod"])


def test_sim_board_command_stops_cleanly_on_sigterm(controller, tmp_path):
    # The command compiles the same model (the cache has it from the test above) and runs until SIGTERM.
    link = tmp_path / "board"
    frames = tmp_path / "frames.jsonl"
    process = subprocess.Popen([sys.executable, "-m", "gaitkit", "sim-board", "--link", str(link), "--gait",
                                str(GAITS / "ripple.json"), "--frames", str(frames), "--work-dir",
                                str(tmp_path / "work")], cwd=ROOT, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 300
    while not link.is_symlink() and time.monotonic() < deadline:
        time.sleep(0.1)
    result = gaitkit("query", "--port", link, "--timeout", "5")
    assert result.returncode == 0, result.stderr
    assert f"CRC {crc_of(image('ripple'))}" in result.stdout
    # The log is written beside its name while the board runs: wait for a few frames in it.
    temporary = frames.with_name(f".{frames.name}.tmp")
    while (not temporary.exists() or temporary.read_text().count("\n") < 3) and time.monotonic() < deadline:
        time.sleep(0.1)
    process.send_signal(signal.SIGTERM)
    _, stderr = process.communicate(timeout=30)
    assert process.returncode == 0, stderr
    assert not link.exists() and not link.is_symlink()
    records = [json.loads(line) for line in frames.read_text().splitlines()]
    assert records and all(r["image_crc"] == crc_of(image("ripple")) for r in records)
