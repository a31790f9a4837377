"""``gaitkit export``: a gait for a hobby servo controller (SSC-32, Maestro), to a file or streamed to its port."""

import itertools
import time

import click

from ..options import gait_argument, load_robot_option, robot_option

__all__ = ["command", "stream_rows"]


@click.command("export")
@gait_argument
@robot_option
@click.option("--to", "controller", type=click.Choice(["ssc32", "maestro"]), required=True,
              help="The controller: Lynxmotion SSC-32 (a command stream) or Pololu Maestro (a looping script).")
@click.option("-o", "--out", "out", type=click.Path(dir_okay=False), default=None,
              help="The file to write (the SSC-32 stream of --activations, or the Maestro script).")
@click.option("--port", default=None,
              help="With --to ssc32: stream the gait to the SSC-32 on this serial port in real time instead.")
@click.option("--baud", type=click.IntRange(1200, 3_000_000), default=115_200, show_default=True,
              help="With --port: the SSC-32's baud rate (its jumpers set it).")
@click.option("--activations", type=click.IntRange(min=1, max=1_000_000), default=None,
              show_default="300 to a file, until Ctrl-C to a port",
              help="SSC-32: activations to write, or to stream.")
def command(gait, robot_path, controller, out, port, baud, activations):
    """Write GAIT for a servo controller: per activation the twelve widths the FPGA would produce, on the
    channels of the robot TOML's [servo_controller] table (docs/servo-controllers.md)."""
    from gaitkit.gait_compiler.servo_export import ChannelError, maestro_script, ssc32_lines
    from gaitkit.sim.errors import InputError
    from gaitkit.sim.files import write_atomic

    from ..gaits import load_gait

    if (out is None) == (port is None):
        raise InputError(None, "-o", "give exactly one of -o FILE and --port PORT")
    if port is not None and controller != "ssc32":
        raise InputError(None, "--port", "streaming is for the SSC-32 (a Maestro runs its script on its own)")
    if controller == "maestro" and activations is not None:
        raise InputError(None, "--activations", "a Maestro script loops forever; the option is for the SSC-32")
    robot = load_robot_option(robot_path)
    sequence = load_gait(gait)
    try:
        if port is not None:
            return _stream(robot, sequence, port, baud, activations)
        if controller == "ssc32":
            count = 300 if activations is None else activations
            write_atomic(out, "".join(ssc32_lines(robot, sequence, count)).encode("ascii"))
            click.echo(f"wrote {out}: SSC-32 stream, the start posture and {count} group moves of 100 ms")
        else:
            from pathlib import Path

            write_atomic(out, maestro_script(robot, sequence, Path(gait).name))
            click.echo(f"wrote {out}: Maestro script, start posture, then the steady-state cycle forever")
    except ChannelError as exc:                   # a channel beyond the controller's
        raise InputError(robot.source, "servo_controller.channels", str(exc)) from None


def stream_rows(robot, sequence):
    """The start posture's widths, then those after each activation, forever: the activations before the
    steady state once, then the steady-state cycle's over and over."""
    from gaitkit.gait_compiler.servo_export import activation_widths
    from gaitkit.sim.analysis import steady_cycle

    steady = steady_cycle(robot, sequence)
    rows = activation_widths(robot, sequence.activations(steady.start + len(steady.steps)))
    return itertools.chain(rows[:steady.start + 1], itertools.cycle(rows[steady.start + 1:]))


def _stream(robot, sequence, port, baud, activations):
    import serial

    from gaitkit.gait_compiler.servo_export import ssc32_line
    from gaitkit.sim.errors import DeviceError, InputError
    from gaitkit.sim.servo import ACTIVATION_US

    period = ACTIVATION_US / 1e6
    try:
        line = serial.serial_for_url(str(port), baudrate=baud, write_timeout=2)
    except (serial.SerialException, OSError, ValueError) as exc:
        raise InputError(port, "--port", f"cannot open the serial port: {exc}") from None
    rows = stream_rows(robot, sequence)
    total = None if activations is None else activations + 1
    sent = 0
    click.echo(f"streaming to {port} at {baud} baud, one group move every 100 ms"
               + ("" if total is None else f", {activations} activations") + "; Ctrl-C stops", err=True)
    start = time.monotonic()
    try:
        with line:
            for k, widths in enumerate(itertools.islice(rows, total)):
                # Each line at its activation's start: sleeping to the schedule, not per line, keeps the long
                # run's timing from drifting by the writes' own time.
                delay = start + k * period - time.monotonic()
                if delay > 0:
                    time.sleep(delay)
                line.write(ssc32_line(robot, widths, None if k == 0 else ACTIVATION_US // 1000).encode("ascii"))
                sent += 1
            line.flush()
    except (serial.SerialException, OSError) as exc:
        raise DeviceError(f"{port}: the serial port failed after {sent} lines: {exc}") from None
    click.echo(f"sent {sent} lines to {port} in {time.monotonic() - start:.1f} s")
