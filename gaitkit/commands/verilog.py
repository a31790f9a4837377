"""``gaitkit verilog``: the controller for one gait, robot and clock as synthesisable Verilog."""

import click

from ..options import (
    activation_time_option,
    clock_option,
    gait_argument,
    load_plan_option,
    load_robot_option,
    robot_option,
)

__all__ = ["command"]


@click.command("verilog")
@gait_argument
@robot_option
@activation_time_option
@clock_option(12e6)
@click.option("--rle", is_flag=True, help="Use the run-length ROM layout.")
@click.option("--no-debug", "no_debug", is_flag=True, help="Leave out the activation and address outputs.")
@click.option("-o", "--out", "--output", "output", type=click.Path(dir_okay=False), required=True,
              help="Verilog file to write.")
def command(gait, robot_path, activation_ms, clock_hz, rle, no_debug, output):
    """Write GAIT's controller as Verilog: module gait_top(clk, rst, pwm[11:0], activation[11:0],
    address); see docs/hdl.md for the ports and the Verilator lint flags."""
    from gaitkit.gait_compiler import compile_sequence
    from gaitkit.hdl import GaitController
    from gaitkit.hdl.verilog import TOP_NAME, to_verilog
    from gaitkit.sim.files import write_atomic

    from .. import __version__
    from ..gaits import load_gait

    robot = load_robot_option(robot_path)
    load_plan_option(robot, clock_hz, activation_ms)
    image = compile_sequence(load_gait(gait), rle=rle, source=gait)
    controller = GaitController(robot, image, clock_hz, activation_us=activation_ms * 1000, debug=not no_debug)
    provenance = {"gaitkit": __version__, "gait": str(gait), "robot_sha256": robot.digest,
                  "image_sha256": image.digest}
    text = to_verilog(controller, provenance)
    write_atomic(output, text)
    click.echo(f"wrote {output}: module {TOP_NAME}, {plan_summary(controller.plan)}")


def plan_summary(plan):
    """One line about the clock and pulse resolution."""
    return f"{plan.clock_hz} Hz clock, {float(plan.step_us):g} us pulse steps, {plan.frame_steps}-step frames"
