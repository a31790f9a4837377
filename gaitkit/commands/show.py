"""``gaitkit show``: a gait's diagram, metrics and both tripod verdicts on the leg-state model."""

import click

from ..options import gait_argument, load_robot_option, model_option, robot_option

__all__ = ["command", "steady_analysis"]


def steady_analysis(robot, sequence, source):
    """:func:`sim.analysis.analyse`, with a gait that never settles reported as bad input naming ``source``."""
    from gaitkit.sim.analysis import NotPeriodicError, analyse
    from gaitkit.sim.errors import InputError

    try:
        return analyse(robot, sequence)
    except NotPeriodicError as exc:
        raise InputError(source, None, str(exc)) from None


@click.command("show")
@gait_argument
@robot_option
@model_option
@click.option("--png", "png_path", type=click.Path(dir_okay=False), default=None,
              help="Also draw the stance bars over two cycles into this PNG file.")
@click.option("--svg", "svg_path", type=click.Path(dir_okay=False), default=None,
              help="Also draw them into this SVG file.")
def command(gait, robot_path, model, png_path, svg_path):
    """Print GAIT's diagram over one steady-state cycle (legs by the paper's numbers and R1-R3/L1-L3), its
    duty factors, phases, stride, stability margin, whether it is a tripod in nature (the paper's support
    test) and its gait class (by phases) with the evidence."""
    from gaitkit.sim.files import check_writable, write_atomic

    from ..gaits import load_gait
    from ..render.terminal import diagram, metrics
    from ..render.verdicts import chart_title

    robot = load_robot_option(robot_path, model)
    sequence = load_gait(gait)
    analysis = steady_analysis(robot, sequence, gait)
    for path in (png_path, svg_path):
        if path:
            check_writable(path)    # before anything is printed: a failure is the only output
    click.echo(f"gait: {gait}   robot: {robot.name} ({robot.source})")
    for line in diagram(analysis) + metrics(analysis):
        click.echo(line)
    if png_path or svg_path:
        from pathlib import Path

        from ..render.plots import gait_chart

        title = chart_title(Path(gait).name, analysis)
        for path, fmt in ((png_path, "png"), (svg_path, "svg")):
            if path:
                write_atomic(path, gait_chart(analysis, title, fmt))
                click.echo(f"wrote {path}")
