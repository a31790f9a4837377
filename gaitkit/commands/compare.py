"""``gaitkit compare``: a distance table for several gaits on one robot, with both tripod verdicts."""

import click

from ..options import activations_option, load_robot_option, model_option, robot_option

__all__ = ["command"]


@click.command("compare")
@click.argument("gaits", nargs=-1, required=True, type=click.Path(dir_okay=False))
@robot_option
@model_option
@activations_option(300)
def command(gaits, robot_path, model, activations):
    """Print each GAIT's distance (the paper's centimetres in 300 activations), farthest first, whether it is a
    tripod in nature (the paper's support test) and its gait class (by phases)."""
    from gaitkit.sim.batch import expand, total_movement
    from gaitkit.sim.model import subunits_to_cm

    from ..gaits import load_gait
    from ..render import verdicts
    from .show import steady_analysis

    robot = load_robot_option(robot_path, model)
    sequences = [load_gait(path) for path in gaits]
    totals = total_movement(robot, expand(sequences, activations))
    rows = sorted(zip(gaits, sequences, totals, strict=True), key=lambda row: -row[2])
    click.echo(f"robot: {robot.name} ({robot.source})")
    click.echo(f"{'gait':40}  {'cycle':>5}  {'distance cm':>11}  {verdicts.IN_NATURE:16}  {verdicts.GAIT_CLASS}")
    for path, sequence, total in rows:
        analysis = steady_analysis(robot, sequence, path)
        click.echo(f"{path:40}  {len(sequence.cycle):>5}  {subunits_to_cm(int(total)):>11.2f}  "
                   f"{verdicts.yes_no(analysis.tripod_in_nature):16}  {analysis.classification}")
    click.echo(verdicts.LEGEND)
