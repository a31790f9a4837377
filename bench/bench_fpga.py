"""``make bench``: the tripod's bitstream on each board against the resource targets, and the full-rate
CXXRTL verification speed (300 activations = 30 s of robot time) against real time."""

import os
import tempfile
import time
from pathlib import Path

from bench_files import TRIPOD

#: At most this many logic cells on the iCEstick (HX1K: 1280), and Fmax at least this multiple of the clock.
ICESTICK_CELLS = 300
#: ... and with the download line (issue 14's goal).
ICESTICK_LOADER_CELLS = 450
FMAX_RATIO = 4.0
#: 300 activations (30 s of robot time) verified in at most this many seconds.
VERIFY_ACTIVATIONS = 300
VERIFY_SECONDS = 30.0


def _verdict(ok):
    return "ok" if ok else "MISSED"


def bench_fpga():
    from gaitkit.gait_compiler import compile_sequence
    from gaitkit.hdl.bitstream import build_bitstream
    from gaitkit.hdl.boards import BOARDS
    from gaitkit.hdl.fullrate import verify_full_rate
    from gaitkit.hdl.report import module_breakdown
    from gaitkit.hdl.top import GaitController
    from gaitkit.sim.robot import default_robot
    from gaitkit.sim.sequence import load_sequence

    robot = default_robot()
    sequence = load_sequence(TRIPOD)
    image = compile_sequence(sequence)
    print(f"fpga/load      {os.getloadavg()[0]:12.2f}    1-minute load average (2 cores: above 1, figures are "
          "pessimistic)")
    with tempfile.TemporaryDirectory(prefix="gaitkit-bench-") as work:
        # As `gaitkit build` builds them (with the download line), and without it (--no-loader).
        for name, loader in (("icestick", True), ("icebreaker", True), ("icestick", False)):
            board = BOARDS[name]
            controller = GaitController(robot, image, board.clock_hz, debug=True, loader=loader)
            start = time.perf_counter()
            report = build_bitstream(board, controller, Path(work) / f"{name}-{loader}").report
            seconds = time.perf_counter() - start
            cells = f"{report.logic_cells:5d} / {report.logic_cells_available} cells"
            if name == "icestick":
                target = ICESTICK_LOADER_CELLS if loader else ICESTICK_CELLS
                cells += f"  (target <= {target}: {_verdict(report.logic_cells <= target)})"
            name = name if loader else f"{name}-no-loader"
            print(f"fpga/{name:10}{cells}")
            print(f"fpga/{name:10}{report.flip_flops:5d} flip-flops, {report.lut4} LUT4, {report.carries} carry, "
                  f"{report.block_rams} block RAMs, {report.io_pins} I/O pins")
            print(f"fpga/{name:10}{report.fmax_mhz:8.2f} MHz Fmax = {report.fmax_ratio:.2f} x 12 MHz  (target >= "
                  f"{FMAX_RATIO:g}x: {_verdict(report.fmax_ratio >= FMAX_RATIO)}); build {seconds:.1f} s")
        controller = GaitController(robot, image, 12_000_000, debug=True)
        rtlil = build_bitstream(BOARDS["icestick"], controller, Path(work) / "rtlil", via_verilog=False).report
        print(f"fpga/icestick {rtlil.logic_cells:5d} cells, {rtlil.flip_flops} flip-flops, {rtlil.lut4} LUT4, "
              f"{rtlil.block_rams} block RAMs when the platform elaborates the controller to RTLIL itself "
              "(the build synthesises its Verilog)")
        # Without the debug outputs: on the boards they are left unconnected, and synthesis drops their logic.
        quiet = GaitController(robot, image, 12_000_000, debug=False)
        for row in module_breakdown(quiet, Path(work) / "breakdown"):
            print(f"fpga/module    {row.module:16} {row.lut4:4d} LUT4 {row.carries:4d} carry {row.flip_flops:4d} FF "
                  f"{row.block_rams:2d} BRAM  (unflattened synth_ice40, before packing)")
        start = time.perf_counter()
        result, simulator = verify_full_rate(robot, sequence, VERIFY_ACTIVATIONS, Path(work) / "cxxrtl")
        total = time.perf_counter() - start
    robot_seconds = result.cycles / result.clock_hz
    print(f"fpga/verify    {result.cycles_per_second / 1e6:12.1f} M cycles/s wall = {result.realtime_ratio:.2f} x real "
          f"time; {result.cycles_per_cpu_second / 1e6:.1f} M cycles/s CPU = "
          f"{result.cycles_per_cpu_second / result.clock_hz:.2f} x")
    print(f"fpga/verify    {result.seconds:12.1f} s simulating {robot_seconds:.1f} s of robot time (CPU "
          f"{result.cpu_seconds:.1f} s; target <= {VERIFY_SECONDS:g} s: {_verdict(result.seconds <= VERIFY_SECONDS)}); "
          f"compile {simulator.compile_seconds:.1f} s, whole command {total:.1f} s")
