"""``gaitkit build``: a bitstream for a real board, with the gait in block RAM, and its resource report."""

import json

import click

from ..options import MAX_SEED, gait_argument, load_robot_option, robot_option

__all__ = ["BOARD_NAMES", "command"]

#: The ``--board`` choices (``hdl.boards.BOARDS``; kept here so that ``--help`` needs no Amaranth import).
BOARD_NAMES = ("icebreaker", "icestick")


def build_report(gait_path, robot, sequence, image, board, result, version):
    """The build's JSON report: resources, bitstream, and every input's provenance."""
    import hashlib
    from importlib.metadata import version as package_version
    from pathlib import Path

    from gaitkit.hdl.toolchain import TOOLS

    packages = sorted({"amaranth", "amaranth-boards", *(package for _, package in TOOLS.values())})
    return {
        "gaitkit": version,
        "board": board.name,
        "board_title": board.title,
        "clock_hz": board.clock_hz,
        "gait": {"path": str(gait_path), "sha256": hashlib.sha256(Path(gait_path).read_bytes()).hexdigest(),
                 "tail": len(sequence.tail), "cycle": len(sequence.cycle)},
        "robot": {"name": robot.name, "source": robot.source, "sha256": robot.digest},
        "rom": {"depth": image.depth, "used": image.used, "rle": bool(image.rle)},
        "verilog_sha256": result.verilog_sha256,
        "bitstream": {"path": str(result.bitstream), "sha256": result.sha256,
                      "bytes": result.bitstream.stat().st_size},
        "resources": result.report.to_dict(),
        "tools": {package: package_version(package) for package in packages},
    }


class BuildTiming:
    """The build's progress line on stderr: each stage as it starts, and every 10 s the time so far and, from the
    last build of the same design kind on this machine (in gaitkit's cache folder), about how long is left."""

    def __init__(self, kind, stream=None, every=10.0):
        import sys
        import time

        from gaitkit.hdl.simcache import cache_root

        self.kind, self.stream, self.every = kind, stream or sys.stderr, every
        self.path = cache_root() / "build-seconds.json"
        self.previous = self._recorded().get(kind)
        self.stage, self.shown = None, 0.0
        self.started = time.monotonic()

    def _recorded(self):
        import json

        try:
            data = json.loads(self.path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return {}
        return data if isinstance(data, dict) else {}

    def __call__(self, stage, seconds):
        if stage == self.stage and seconds - self.shown < self.every:
            return
        self.stage, self.shown = stage, seconds
        if self.previous is None or not isinstance(self.previous, int | float):
            left = "no estimate yet (the first build of this kind here)"
        else:
            left = f"about {max(0.0, self.previous - seconds):.0f} s left (the last took {self.previous:.0f} s)"
        click.echo(f"build: {stage}, {seconds:.0f} s so far; {left}", file=self.stream)

    def done(self):
        """Record this build's time for the next estimate (best effort: a cache that cannot be written is none)."""
        import contextlib
        import json
        import time

        from gaitkit.sim.errors import InputError
        from gaitkit.sim.files import write_atomic

        record = {**self._recorded(), self.kind: round(time.monotonic() - self.started, 1)}
        with contextlib.suppress(InputError, OSError):
            write_atomic(self.path, json.dumps(record, indent=2) + "\n")


@click.command("build")
@gait_argument
@robot_option
@click.option("--board", type=click.Choice(BOARD_NAMES), required=True, help="The board to build for.")
@click.option("-o", "--out", "--output", "out_dir", type=click.Path(file_okay=False), required=True,
              help="Output folder: gaitkit.bin, report.json, and build/ with every intermediate file and log.")
@click.option("--rle", is_flag=True, help="Use the run-length ROM layout.")
@click.option("--seed", type=click.IntRange(min=0, max=MAX_SEED), default=1, show_default=True,
              help="nextpnr's placement seed (Fmax varies a little with it; the same seed, the same bitstream).")
@click.option("--program", is_flag=True, help="Program the board afterwards (iceprog or openFPGALoader).")
@click.option("--no-loader", "no_loader", is_flag=True,
              help="Leave out the download line (UART and loader, docs/download.md): the gait is fixed.")
def command(gait, robot_path, board, out_dir, rle, seed, program, no_loader):
    """Build a bitstream playing GAIT on a real board with the YoWASP toolchain from PyPI, and print its
    resource report (also written to OUT/report.json)."""
    from pathlib import Path

    from gaitkit.gait_compiler import compile_sequence
    from gaitkit.hdl.bitstream import build_bitstream
    from gaitkit.hdl.bitstream import program as program_board
    from gaitkit.hdl.boards import board_by_name
    from gaitkit.hdl.top import GaitController
    from gaitkit.sim.files import write_atomic

    from .. import __version__
    from ..gaits import load_gait

    robot = load_robot_option(robot_path)
    sequence = load_gait(gait)
    image = compile_sequence(sequence, rle=rle, source=gait)
    target = board_by_name(board)
    controller = GaitController(robot, image, target.clock_hz, debug=True, loader=not no_loader)
    click.echo(f"building {gait} for the {target.title} ...", err=True)
    timing = BuildTiming(f"{target.name}{'' if no_loader else '+loader'}")
    result = build_bitstream(target, controller, out_dir, seed=seed, progress=timing)
    timing.done()
    report = build_report(gait, robot, sequence, image, target, result, __version__)
    report["nextpnr_seed"] = seed
    write_atomic(Path(out_dir) / "report.json", json.dumps(report, indent=2) + "\n")
    for line in result.report.lines():
        click.echo(line)
    click.echo(f"bitstream    {result.bitstream} (sha256 {result.sha256[:16]}...)")
    click.echo(f"report       {Path(out_dir) / 'report.json'}")
    if program:
        command_run = program_board(target, result.bitstream)
        click.echo(f"programmed   {' '.join(command_run)}")
