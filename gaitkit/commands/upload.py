"""``gaitkit upload``: compile a gait and download it to the running controller over its serial line."""

import click

from ..options import FiniteFloatRange, gait_argument, load_robot_option, robot_option

__all__ = ["command", "port_options"]


def port_options(function):
    """``--port``, ``--baud`` and ``--timeout``, shared with ``gaitkit query``."""
    function = click.option("--timeout", type=FiniteFloatRange(0.01, 60), default=1.0, show_default=True,
                            help="Seconds to wait for each reply (3 retries follow a missing one), and twice "
                                 "that (at least 2 s) for an uploaded gait to be switched in.")(function)
    function = click.option("--baud", type=click.IntRange(1200, 3_000_000), default=115_200, show_default=True,
                            help="The line's baud rate (the controller's gateware fixes it).")(function)
    return function


@click.command("upload")
@gait_argument
@click.option("--port", default=None, help="Serial port of the board, or the PATH of a gaitkit sim-board.")
@port_options
@robot_option
@click.option("--rle", is_flag=True, help="Send the run-length layout.")
@click.option("--depth", type=click.IntRange(2, 1 << 15), default=256, show_default=True,
              help="The controller's bank depth in words (the image must fit).")
@click.option("--dry-run", is_flag=True, help="Send nothing: write the LOAD frame's bytes to -o.")
@click.option("-o", "--out", "--output", "output", type=click.Path(dir_okay=False), default=None,
              help="With --dry-run: the frame file.")
def command(gait, port, timeout, baud, robot_path, rle, depth, dry_run, output):
    """Compile GAIT and send it to the controller on --port (docs/download.md): the board switches to it at
    its next activation boundary, and the command prints what it then plays. Exit status 4 if the board
    does not answer or refuses the frame."""
    from gaitkit.gait_compiler import compile_sequence
    from gaitkit.hdl import protocol
    from gaitkit.sim.errors import InputError
    from gaitkit.sim.files import write_atomic

    from ..gaits import load_gait

    robot = load_robot_option(robot_path)
    sequence = load_gait(gait)
    image = compile_sequence(sequence, depth=depth, rle=rle, source=gait)
    data = protocol.load_frame(image)
    crc = protocol.image_crc(image.words[:image.used])
    if dry_run:
        if output is None:
            raise InputError(None, "--dry-run", "needs -o FRAME.bin, the file to write the frame to")
        write_atomic(output, data)
        click.echo(f"wrote {output}: LOAD frame of {len(data)} bytes, image of {image.used} words, CRC 0x{crc:04X}")
        return
    if output is not None:
        raise InputError(None, "-o", "only with --dry-run (a real upload writes no file)")
    if port is None:
        raise InputError(None, "--port", "missing: name the board's serial port (or use --dry-run -o FILE)")
    from gaitkit.hdl.link import Link

    with Link(port, baud, timeout) as link:
        # A board switches within one activation (100 ms); a simulated one on a busy machine takes longer.
        status = link.load(image, settle=max(2.0, 2 * timeout))
    click.echo(f"{port}: LOAD {gait} ({image.used} words, CRC 0x{crc:04X}) for {robot.name}: accepted")
    click.echo(f"{port}: {status.line()}")
