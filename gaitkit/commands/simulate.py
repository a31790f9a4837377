"""``gaitkit simulate``: one gait on the leg-state model, step by step."""

import json

import click

from ..options import activations_option, gait_argument, load_robot_option, model_option, robot_option

__all__ = ["command"]


def _balance_word(step):
    if step.belly_down:
        return "belly"
    return "ok" if step.balanced else "FALLS"


def report(robot, gait_path, sequence, count):
    """The simulation result as a JSON-ready dict."""
    from gaitkit.sim.activation import LEG_LABELS
    from gaitkit.sim.model import SUBUNITS, heading_degrees, simulate, subunits_to_cm, subunits_to_mm

    steps = simulate(robot, sequence.activations(count))
    total = 0
    rows = []
    for index, s in enumerate(steps):
        total += s.movement
        rows.append({
            "index": index,
            "activation": f"0x{s.activation:03X}",
            "grounded": [LEG_LABELS[i] for i, g in enumerate(s.grounded) if g],
            "balance": _balance_word(s),
            "movement_mm": subunits_to_mm(s.movement),
            "lateral_mm": subunits_to_mm(s.pose.y),
            "heading_deg": heading_degrees(s.pose.heading),
            "total_mm": subunits_to_mm(total),
            "up": list(s.state.up),
            "back": list(s.state.back),
        })
    pose = steps[-1].pose if steps else None
    return {
        "gait": str(gait_path),
        "sequence": [f"0x{a:03X}" if a >= 0 else a for a in sequence.marked()],
        "robot": {"name": robot.name, "source": robot.source, "sha256": robot.digest},
        "model": robot.profile,
        "activations": count,
        "distance_subunits": total,
        "subunits_per_mm": SUBUNITS * 10,
        "distance_mm": subunits_to_mm(total),
        "distance_cm": subunits_to_cm(total),
        "lateral_cm": subunits_to_cm(pose.y) if pose else 0.0,
        "heading_deg": heading_degrees(pose.heading) if pose else 0.0,
        "steps": rows,
    }


@click.command("simulate")
@gait_argument
@robot_option
@model_option
@activations_option(300)
@click.option("--json", "as_json", is_flag=True, help="Print the result as JSON.")
def command(gait, robot_path, model, activations, as_json):
    """Run GAIT on the leg-state model and print the distance and the per-activation state.

    Legs on the ground use the paper's numbers; "move" is the movement along the initial heading, "left" the
    drift across it and "heading" the body's turn so far, counter-clockwise (docs/model.md).
    """
    from ..gaits import load_gait

    robot = load_robot_option(robot_path, model)
    sequence = load_gait(gait)
    result = report(robot, gait, sequence, activations)
    if as_json:
        click.echo(json.dumps(result, indent=2))
        return
    click.echo(f"{'#':>4}  {'act':5}  {'legs on ground':20}  {'balance':7}  {'move mm':>8}  {'total mm':>9}  "
               f"{'left mm':>8}  {'heading':>8}")
    for row in result["steps"]:
        ground = ",".join(row["grounded"]) or "-"
        click.echo(f"{row['index']:>4}  {row['activation']:5}  {ground:20}  {row['balance']:7}  "
                   f"{row['movement_mm']:>8.2f}  {row['total_mm']:>9.2f}  {row['lateral_mm']:>8.2f}  "
                   f"{row['heading_deg']:>8.2f}")
    click.echo(f"distance: {result['distance_cm']:.2f} cm in {activations} activations on {robot.name} "
               f"({robot.profile} model); drift {result['lateral_cm']:.2f} cm left, "
               f"turned {result['heading_deg']:.1f} degrees")
