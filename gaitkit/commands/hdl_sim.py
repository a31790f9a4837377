"""``gaitkit hdl-sim``: simulate the HDL controller cycle by cycle and compare it with the golden trace."""

import click

from ..options import (
    activation_time_option,
    activations_option,
    clock_option,
    gait_argument,
    load_plan_option,
    load_robot_option,
    robot_option,
)

__all__ = ["command"]

#: The most cycles simulated: about an hour at the simulator's 20-30 thousand cycles a second.
MAX_CYCLES = 10 ** 8


@click.command("hdl-sim")
@gait_argument
@robot_option
@activations_option(4)
@activation_time_option
@clock_option(120e3)
@click.option("--rle", is_flag=True, help="Use the run-length ROM layout.")
@click.option("--vcd", type=click.Path(dir_okay=False), default=None,
              help="Write the waveforms to this VCD file (and a GTKWave save file beside it, .gtkw).")
def command(gait, robot_path, activation_ms, activations, clock_hz, rle, vcd):
    """Simulate GAIT on the Amaranth controller and check every PWM frame against the model.

    Exits 1 naming the first differing frame and servo. Simulation runs at roughly 20-30 thousand
    cycles a second: keep the clock scaled down (at 120 kHz an activation is 12000 cycles).
    """
    import time
    from pathlib import Path

    from gaitkit.gait_compiler import compile_sequence
    from gaitkit.hdl import GaitController
    from gaitkit.hdl.verify import verify
    from gaitkit.sim.errors import InputError
    from gaitkit.sim.files import check_writable

    from ..gaits import load_gait

    cycles = activations * activation_ms * clock_hz / 1000
    if cycles > MAX_CYCLES:
        raise InputError("--clock", None, f"{activations} activations of {activation_ms} ms at this clock are "
                                          f"{cycles:.3g} cycles, more than the {MAX_CYCLES:.0e} simulated in "
                                          f"hours; scale the clock down, got {clock_hz:g}")
    robot = load_robot_option(robot_path)
    load_plan_option(robot, clock_hz, activation_ms)
    sequence = load_gait(gait)
    image = compile_sequence(sequence, rle=rle, source=gait)
    if vcd is not None:
        check_writable(vcd)     # before the controller: one unused would warn on stderr
    controller = GaitController(robot, image, clock_hz, activation_us=activation_ms * 1000)
    gtkw = None if vcd is None else Path(vcd).with_suffix(".gtkw")
    from gaitkit.sim.trace import frame_count

    from ..progress import Progress

    frames = frame_count(activations, controller.plan.frames_per_activation)
    progress = Progress("hdl-sim", frames, unit="frame", score=None, after=2.0)
    start = time.perf_counter()
    result = verify(controller, activations, vcd=vcd, gtkw=gtkw, progress=lambda done, total: progress(done))
    seconds = time.perf_counter() - start
    plan = controller.plan
    click.echo(f"hdl-sim: {result.frames} frames x 12 servos match the model ({activations} activations, "
               f"{'RLE' if rle else 'plain'} ROM, {result.cycles} cycles at {plan.clock_hz} Hz, "
               f"{float(plan.step_us):g} us steps, {result.cycles / seconds:,.0f} cycles/s)")
    if vcd is not None:
        click.echo(f"wrote {vcd} and {gtkw}")
