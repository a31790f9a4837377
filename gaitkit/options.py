"""Options and arguments shared by several commands."""

import click

__all__ = ["activations_option", "gait_argument", "json_option", "load_robot_option", "robot_option"]


def robot_option(function):
    """``--robot FILE``: the robot description (default: the bundled ServoBot)."""
    return click.option("--robot", "robot_path", type=click.Path(dir_okay=False), default=None,
                        help="Robot description TOML (default: the bundled nominal ServoBot).")(function)


def load_robot_option(robot_path):
    """The robot named by ``--robot``, or the bundled default."""
    from sim.robot import default_robot, load_robot

    return default_robot() if robot_path is None else load_robot(robot_path)


def gait_argument(function):
    """``GAIT``: an activation-sequence file, a chromosome file or an evolve result."""
    return click.argument("gait", type=click.Path(dir_okay=False))(function)


def activations_option(default):
    """``--activations N`` with a given default."""
    return click.option("--activations", type=click.IntRange(min=1), default=default, show_default=True,
                        help="Number of activations to play (100 ms each).")


def json_option(function):
    """``--json``: print the result as JSON (parameter ``as_json``)."""
    return click.option("--json", "as_json", is_flag=True, help="Print the result as JSON.")(function)
