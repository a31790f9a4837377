"""``gaitkit sim-board``: a simulated board on a pseudo-terminal, for ``gaitkit upload --port PATH``."""

import click

from ..options import load_robot_option, robot_option

__all__ = ["command"]


@click.command("sim-board")
@click.option("--link", "link", type=click.Path(dir_okay=False), required=True,
              help="Where to link the pseudo-terminal's name (the PATH to give upload/query --port).")
@click.option("--gait", type=click.Path(dir_okay=False), default=None,
              show_default="the bundled tripod", help="The gait the board starts with.")
@robot_option
@click.option("--frames", "frames", type=click.Path(dir_okay=False), default=None,
              help="Log every PWM frame as a JSON line (frame, widths_us, image_crc); in place when stopped.")
@click.option("--work-dir", type=click.Path(file_okay=False), default="build/sim-board", show_default=True,
              help="Where the CXXRTL model is compiled.")
@click.option("--seconds", type=click.FloatRange(0, 86_400), default=0, show_default=True,
              help="Stop after this many seconds of wall time (0: run until SIGTERM or Ctrl-C).")
@click.option("--no-skip", "no_skip", is_flag=True,
              help="Simulate every cycle, even while a repeated state could be replayed (docs/download.md).")
def command(link, gait, robot_path, frames, work_dir, seconds, no_skip):
    """Run the controller's Verilog (with the download line) at its real 12 MHz clock in CXXRTL, its UART
    on a pseudo-terminal linked at --link, until SIGTERM or Ctrl-C; both stop it cleanly (exit 0)."""
    import signal
    import threading
    import time
    from pathlib import Path

    from gaitkit.gait_compiler import compile_sequence
    from gaitkit.hdl.simboard import SimBoard
    from gaitkit.hdl.top import GaitController

    from ..gaits import load_gait

    robot = load_robot_option(robot_path)
    gait = gait or str(Path(__file__).resolve().parents[2] / "examples" / "gaits" / "tripod.json")
    image = compile_sequence(load_gait(gait), source=gait)
    controller = GaitController(robot, image, 12_000_000, loader=True, debug=True)
    click.echo("compiling the board's CXXRTL model (about a minute the first time) ...", err=True)
    board = SimBoard(controller, work_dir, link, frames=frames, skip=not no_skip)
    stop = threading.Event()
    previous = {sig: signal.signal(sig, lambda *_: stop.set()) for sig in (signal.SIGTERM, signal.SIGINT)}
    try:
        board.start()
        click.echo(f"sim-board: {link} -> {board.link.resolve()}, playing {gait}; SIGTERM or Ctrl-C stops",
                   err=True)
        deadline = time.monotonic() + seconds if seconds else None
        while not stop.wait(0.2) and (deadline is None or time.monotonic() < deadline):
            pass
    finally:
        board.stop()
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    click.echo(f"sim-board: stopped after {board.frames} frames ({board.repeats} repeats replayed)", err=True)
