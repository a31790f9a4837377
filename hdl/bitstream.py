"""Building a bitstream for a board with the YoWASP toolchain, and programming it.

The build is Amaranth's own iCE40 flow (Yosys ``synth_ice40``, nextpnr-ice40, icepack) with two
additions: nextpnr writes its ``--report`` JSON and Yosys a ``stat -json`` after synthesis, which
:mod:`hdl.report` reads. Intermediate files and logs go to ``DIR/build``; the bitstream is copied to
``DIR/NAME.bin`` only once the whole flow has succeeded.
"""

import hashlib
import os
import shutil
import subprocess
import time
from dataclasses import dataclass
from pathlib import Path

from gaitkit.sim.files import write_atomic

from .boards import Board, BoardTop, make_platform
from .report import read_report
from .toolchain import ToolchainError, tool_environment

__all__ = ["BuildResult", "build_bitstream", "find_programmer", "program"]


@dataclass(frozen=True)
class BuildResult:
    """A finished build: where the bitstream is and what it used."""

    bitstream: Path
    build_dir: Path
    report: object          #: :class:`hdl.report.ResourceReport`
    sha256: str             #: of the bitstream
    verilog_sha256: str     #: of the controller's Verilog synthesised ("" when elaborated to RTLIL)


#: The build's stages, each known done when its output file exists (Yosys's netlist, nextpnr's ASCII bitstream).
STAGES = (("synthesis (Yosys)", ".json"), ("place and route (nextpnr)", ".asc"), ("packing (icepack)", ".bin"))


def build_stage(build_dir, name="gaitkit"):
    """The stage a build in ``build_dir`` is in: the first of :data:`STAGES` whose output is not there yet."""
    for stage, suffix in STAGES:
        if not (Path(build_dir) / f"{name}{suffix}").exists():
            return stage
    return STAGES[-1][0]


def build_bitstream(board, controller, out_dir, name="gaitkit", seed=1, via_verilog=True, progress=None):
    """Synthesise, place, route and pack ``controller`` for ``board``; returns a :class:`BuildResult`.

    ``controller`` is a component with a 12-bit ``pwm`` output in the ``sync`` domain (see
    :class:`hdl.boards.BoardTop`); ``seed`` is nextpnr's placement seed (the same inputs and seed give the
    same bitstream); ``progress(stage, seconds)`` is called about once a second while the tools run. With
    ``via_verilog`` (the default) the controller is converted to Verilog first
    (:func:`hdl.verilog.to_verilog`, a :class:`hdl.top.GaitController` then) and that text is
    synthesised, the same text ``gaitkit verify --full-rate`` simulates; otherwise the
    platform elaborates it straight to RTLIL. Raises :class:`hdl.toolchain.ToolchainError` if a tool fails.
    """
    if not isinstance(board, Board):
        raise TypeError(f"board must be a Board, got {board!r}")
    if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    out_dir = Path(out_dir)
    build_dir = out_dir / "build"
    platform = make_platform(board)
    if via_verilog:
        from .verilog import TOP_NAME, to_verilog

        top = BoardTop(board, controller, verilog=to_verilog(controller), verilog_name=TOP_NAME)
    else:
        top = BoardTop(board, controller)
    plan = platform.prepare(
        top, name,
        nextpnr_opts=f"--seed {seed} --report {name}.nextpnr.json",
        script_after_synth=f"tee -q -o {name}.stat.json stat -json",
        debug_verilog=True)
    plan.extract(build_dir)
    env = tool_environment()
    log_path = build_dir / "build.log"
    started = time.monotonic()
    with open(log_path, "w", encoding="utf-8") as log:
        process = subprocess.Popen(["sh", f"build_{name}.sh"], cwd=build_dir, env=env, stdout=log,
                                   stderr=subprocess.STDOUT)
        try:
            while True:
                try:
                    returncode = process.wait(timeout=1.0)
                    break
                except subprocess.TimeoutExpired:
                    if progress is not None:
                        progress(build_stage(build_dir, name), time.monotonic() - started)
        except BaseException:
            process.kill()          # a Ctrl-C stops the tools too, not only the wait for them
            process.wait()
            raise
    if returncode != 0:
        tail = "\n".join(log_path.read_text(encoding="utf-8", errors="replace").splitlines()[-15:])
        raise ToolchainError(f"the {board.name} build failed (exit {returncode}); log: {log_path}\n{tail}")
    report = read_report(build_dir, name, board.name, f"{platform.device}-{platform.package}")
    data = (build_dir / f"{name}.bin").read_bytes()
    bitstream = out_dir / f"{name}.bin"
    write_atomic(bitstream, data)
    verilog_sha256 = hashlib.sha256(top.verilog.encode()).hexdigest() if top.verilog is not None else ""
    return BuildResult(bitstream, build_dir, report, hashlib.sha256(data).hexdigest(), verilog_sha256)


def find_programmer(board, env=None):
    """The argument list (without the bitstream) of the first programmer for ``board`` found on
    ``env["PATH"]`` (default: this process's environment), or None. ``$ICEPROG`` overrides the
    ``iceprog`` command, as in amaranth-boards."""
    env = os.environ if env is None else env
    for command in board.programmer:
        executable = env.get("ICEPROG", command) if command == "iceprog" else command
        path = shutil.which(executable, path=env.get("PATH", os.defpath))
        if path is None:
            continue
        if command == "openFPGALoader":
            return [path, "-b", board.name] if board.name == "icebreaker" else [path, "-c", "ft2232"]
        return [path]
    return None


def program(board, bitstream):
    """Program ``bitstream`` into ``board``'s FPGA; :class:`ToolchainError` if no programmer is installed
    or it fails. Returns the command run."""
    command = find_programmer(board)
    if command is None:
        raise ToolchainError(f"no programmer installed for the {board.name} (tried {', '.join(board.programmer)}; "
                             f"iceprog is in the Debian package fpga-icestorm); the bitstream is {bitstream}")
    command = [*command, str(bitstream)]
    result = subprocess.run(command, check=False)
    if result.returncode != 0:
        raise ToolchainError(f"{' '.join(command)} failed (exit {result.returncode})")
    return command
