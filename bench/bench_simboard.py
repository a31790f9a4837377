"""``make bench``: `gaitkit sim-board` on the tripod against real time (issue 14's goal: at least 1.0x, 50 frames a
wall second at 12 MHz), as the whole command for 20 s from a warm cache, and the simulation's own speed when it
simulates every cycle (--no-skip, not paced)."""

import subprocess
import sys
import tempfile
import time
from pathlib import Path

from bench_files import ROOT, TRIPOD

SECONDS = 20
#: Frames a second at real time: 20 ms frames.
REALTIME_FRAMES = 50
TARGET_RATIO = 1.0
FULL_FRAMES = 150


def _board(work, seconds, *extra):
    """The whole ``gaitkit sim-board`` command for ``seconds`` of wall time: (frames logged, its last line)."""
    frames = Path(work) / "frames.jsonl"
    result = subprocess.run([sys.executable, "-m", "gaitkit", "sim-board", "--link", str(Path(work) / "board"),
                             "--frames", str(frames), "--seconds", str(seconds), "--work-dir", str(Path(work) / "w"),
                             *extra], capture_output=True, text=True, cwd=ROOT, check=True)
    return len(frames.read_text().splitlines()), result.stderr.strip().splitlines()[-1]


def bench_simboard():
    from gaitkit.gait_compiler import compile_sequence
    from gaitkit.hdl.simboard import compile_board, run_board
    from gaitkit.hdl.top import GaitController
    from gaitkit.sim.robot import default_robot
    from gaitkit.sim.sequence import load_sequence

    with tempfile.TemporaryDirectory(prefix="gaitkit-bench-board-") as work:
        _board(work, 1)                                  # compiles the board's simulator into the cache, untimed
        for extra in ((), ("--no-skip",)):
            frames, last = _board(work, SECONDS, *extra)
            ratio = frames / SECONDS / REALTIME_FRAMES
            if extra:
                how = "every cycle simulated (--no-skip), for comparison"
            else:
                how = f"as shipped (target >= {TARGET_RATIO:g}x: {'ok' if ratio >= TARGET_RATIO else 'MISSED'})"
            print(f"simboard/wall  {frames / SECONDS:8.1f} frames/s = {ratio:.2f} x real time over {SECONDS} s, {how}; "
                  f"{last}")
        controller = GaitController(default_robot(), compile_sequence(load_sequence(TRIPOD)), 12_000_000,
                                    loader=True)
        simulator = compile_board(controller, Path(work) / "run")
        start = time.perf_counter()
        run_board(simulator, controller, FULL_FRAMES, skip=False)
        seconds = time.perf_counter() - start
    cycles = FULL_FRAMES * controller.plan.frame_cycles
    print(f"simboard/full  {cycles / seconds / 1e6:8.2f} M cycles/s = {cycles / seconds / 12e6:.2f} x real time, "
          f"{FULL_FRAMES} frames simulated every cycle, not paced (the harness alone)")


if __name__ == "__main__":
    bench_simboard()
