"""Options and arguments shared by several commands."""

import click

__all__ = ["activation_time_option", "activations_option", "clock_option", "gait_argument", "json_option",
           "load_plan_option", "load_robot_option", "restart_option", "robot_option"]


def robot_option(function):
    """``--robot FILE``: the robot description (default: the bundled ServoBot)."""
    return click.option("--robot", "robot_path", type=click.Path(dir_okay=False), default=None,
                        help="Robot description TOML (default: the bundled nominal ServoBot).")(function)


def restart_option(function):
    """``--restart-after N``: generations without a new champion before a population starts again (0: never)."""
    from gaitkit.cga.config import Config  # here, not above: only the commands that take the option need it

    return click.option("--restart-after", type=int, default=None,
                        help="Start a population again from random individuals, keeping its best so far, after N "
                             "generations without a new best (0: never, the paper's algorithm; "
                             f"default {Config.restart_after}).")(function)


def load_robot_option(robot_path):
    """The robot named by ``--robot``, or the bundled default."""
    from gaitkit.sim.robot import default_robot, load_robot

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


def activation_time_option(function):
    """``--activation-ms MS``: how long each activation is held (a multiple of the 20 ms frame)."""
    return click.option("--activation-ms", "activation_ms", type=click.IntRange(min=1), default=100,
                        show_default=True, help="Time each activation is held, a multiple of 20 ms.")(function)


def load_plan_option(robot, clock_hz, activation_ms=100):
    """The :class:`sim.servo.ServoPlan` for ``--clock`` and ``--activation-ms``; bad values are bad input."""
    from gaitkit.sim.errors import InputError
    from gaitkit.sim.servo import servo_plan

    try:
        return servo_plan(robot, clock_hz, activation_us=activation_ms * 1000)
    except (TypeError, ValueError) as exc:
        option = "--activation-ms" if "activation_us" in str(exc) else "--clock"
        raise InputError(option, None, str(exc)) from None


def json_option(function):
    """``--json``: print the result as JSON (parameter ``as_json``)."""
    return click.option("--json", "as_json", is_flag=True, help="Print the result as JSON.")(function)
