"""``gaitkit trace``: the golden trace, each PWM frame's predicted pulse widths per servo."""

import json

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

__all__ = ["command", "report"]


def report(robot, plan, gait_path, sequence, count):
    """The trace as a JSON-ready dict (widths in steps and in microseconds)."""
    from gaitkit.sim.activation import AXES
    from gaitkit.sim.servo import activation_bit
    from gaitkit.sim.trace import FRAME_LATENCY, frame_activation, golden_trace

    from .. import __version__

    activations = sequence.activations(count)
    trace = golden_trace(robot, plan, activations)
    frames = []
    for index, widths in enumerate(trace.widths):
        shown = frame_activation(index, plan.frames_per_activation)
        frames.append({
            "frame": index,
            "shows_activation": shown,
            "widths_steps": list(widths),
            "widths_us": [float(w * plan.step_us) for w in widths],
        })
    return {
        "gaitkit": __version__,
        "gait": str(gait_path),
        "robot": {"name": robot.name, "source": robot.source, "sha256": robot.digest},
        "clock_hz": plan.clock_hz,
        "step_us": float(plan.step_us),
        "frame_steps": plan.frame_steps,
        "frames_per_activation": plan.frames_per_activation,
        "frame_latency": FRAME_LATENCY,
        "servos": [{"servo": s.servo, "leg": s.leg, "axis": AXES[s.axis], "activation_bit": activation_bit(s.servo),
                    "low_steps": s.low, "high_steps": s.high} for s in plan.servos],
        "activations": [f"0x{a:03X}" for a in activations],
        "frames": frames,
    }


@click.command("trace")
@gait_argument
@robot_option
@activations_option(10)
@activation_time_option
@clock_option(12e6)
@click.option("--json", "as_json", is_flag=True, help="Print the trace as JSON.")
def command(gait, robot_path, activation_ms, activations, clock_hz, as_json):
    """Print the pulse widths (us) the model predicts for every 20 ms PWM frame of GAIT.

    Frame 0 shows the start posture; activation k shows in frames 5k+1 .. 5k+5. Servo s = 2*leg + axis
    (axis 0 vertical, 1 horizontal) follows activation bit 11 - s. Widths are quantised to the
    controller's step (12 clock cycles).
    """
    from ..gaits import load_gait

    robot = load_robot_option(robot_path)
    plan = load_plan_option(robot, clock_hz, activation_ms)
    sequence = load_gait(gait)
    result = report(robot, plan, gait, sequence, activations)
    if as_json:
        click.echo(json.dumps(result, indent=2))
        return
    click.echo(f"robot: {robot.name}; step {float(plan.step_us):g} us at {plan.clock_hz} Hz; widths in us, "
               "servo s = 2*leg + axis")
    click.echo(f"{'frame':>5}  {'act':>4}  " + " ".join(f"{f's{s}':>6}" for s in range(12)))
    for row in result["frames"]:
        shown = "-" if row["shows_activation"] is None else str(row["shows_activation"])
        click.echo(f"{row['frame']:>5}  {shown:>4}  " + " ".join(f"{w:>6g}" for w in row["widths_us"]))
