"""Options and arguments shared by several commands."""

import click

__all__ = ["activations_option", "clock_option", "gait_argument", "load_plan_option", "load_robot_option",
           "robot_option"]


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


def clock_option(default):
    """``--clock HZ``: the controller's clock frequency; the pulse resolution is 12 cycles."""
    return click.option("--clock", "clock_hz", type=float, default=default, show_default=True,
                        help="Clock frequency in Hz (pulse resolution = 12 cycles: 1 us at 12 MHz).")


def load_plan_option(robot, clock_hz):
    """The :class:`sim.servo.ServoPlan` for ``--clock``; a bad clock is bad input (exit 2)."""
    from sim.errors import InputError
    from sim.servo import servo_plan

    try:
        return servo_plan(robot, clock_hz)
    except (TypeError, ValueError) as exc:
        raise InputError("--clock", None, str(exc)) from None
