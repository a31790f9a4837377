"""``gaitkit compare``: a distance table for several gaits on one robot."""

import click

from ..options import activations_option, load_robot_option, robot_option

__all__ = ["command"]


@click.command("compare")
@click.argument("gaits", nargs=-1, required=True, type=click.Path(dir_okay=False))
@robot_option
@activations_option(300)
def command(gaits, robot_path, activations):
    """Print each GAIT's distance (the paper's centimetres in 300 activations), farthest first."""
    from gaitkit.sim.batch import expand, total_movement
    from gaitkit.sim.model import subunits_to_cm

    from ..gaits import load_gait

    robot = load_robot_option(robot_path)
    sequences = [load_gait(path) for path in gaits]
    totals = total_movement(robot, expand(sequences, activations))
    rows = sorted(zip(gaits, sequences, totals, strict=True), key=lambda row: -row[2])
    click.echo(f"robot: {robot.name} ({robot.source})")
    click.echo(f"{'gait':40}  {'cycle':>5}  {'distance cm':>11}")
    for path, sequence, total in rows:
        click.echo(f"{path:40}  {len(sequence.cycle):>5}  {subunits_to_cm(int(total)):>11.2f}")
