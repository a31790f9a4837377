"""Options and arguments shared by several commands, and the bounds of every numeric option.

Every numeric option has both bounds (docs/conventions.md lists them): a negative, infinite, NaN or huge value
is a usage error (one line, exit code 2) before anything runs, never an OverflowError deep inside.
"""

import math

import click

__all__ = ["MAX_ACTIVATIONS", "MAX_ACTIVATION_MS", "MAX_CLOCK_HZ", "MAX_COUNT", "MAX_SEED", "FiniteFloatRange",
           "activation_time_option", "activations_option", "clock_option", "gait_argument", "json_option",
           "load_plan_option", "load_robot_option", "model_option", "restart_option", "robot_option", "straight_option"]

#: --activations: 10^5 activations are 2.8 hours of walking, far beyond any measurement.
MAX_ACTIVATIONS = 100_000
#: --activation-ms: one minute per activation.
MAX_ACTIVATION_MS = 60_000
#: --clock: 1 GHz, beyond any FPGA fabric clock (the pulse resolution is 12 cycles).
MAX_CLOCK_HZ = 1e9
#: decode --count and other counts of played activations.
MAX_COUNT = 1_000_000
#: Seeds (--seed of build): nextpnr takes a 32-bit seed.
MAX_SEED = 2 ** 32 - 1


class FiniteFloatRange(click.FloatRange):
    """A float within [min, max] that is also finite: click's FloatRange lets NaN through (every comparison
    with NaN is false)."""

    name = "float range"

    def convert(self, value, param, ctx):
        number = click.FLOAT.convert(value, param, ctx)
        if not math.isfinite(number):
            self.fail(f"{value!r} is not a finite number.", param, ctx)
        return super().convert(number, param, ctx)


def robot_option(function):
    """``--robot FILE``: the robot description (default: the bundled ServoBot)."""
    return click.option("--robot", "robot_path", type=click.Path(dir_okay=False), default=None,
                        show_default="the bundled nominal ServoBot", help="Robot description TOML.")(function)


def restart_option(function):
    """``--restart-after N``: generations without a new champion before a population starts again (0: never)."""
    from gaitkit.cga.config import Config  # here, not above: only the commands that take the option need it

    return click.option("--restart-after", type=int, default=None, show_default=str(Config.restart_after),
                        help="Start a population again from random individuals, keeping its best so far, after N "
                             "generations without a new best (0: never, as in the paper).")(function)


#: The model profiles, as sim.robot.MODEL_PROFILES names them (stated here so that --help need not import sim).
MODEL_CHOICES = ("paper", "gaitkit")


def model_option(function):
    """``--model paper|gaitkit``: the model profile, overriding the robot file's ``[model] profile``."""
    return click.option("--model", "model", type=click.Choice(MODEL_CHOICES), default=None,
                        show_default="the robot file's [model] profile, else gaitkit",
                        help="Model profile (docs/model.md): paper = the paper's Figure 3 as written, gaitkit = "
                             "the planar model with heading.")(function)


def straight_option(function):
    """``--straight``: the fitness penalises drift and turning (Config.straight; ours, not the paper's)."""
    return click.option("--straight", is_flag=True,
                        help="Evolve for walking straight: the fitness is the distance less the drift off the "
                             "initial heading and less the turn's share of the distance (docs/cga.md; not in "
                             "the paper).")(function)


def load_robot_option(robot_path, model=None):
    """The robot named by ``--robot``, or the bundled default, with the ``--model`` profile if one is given."""
    from gaitkit.sim.robot import default_robot, load_robot

    robot = default_robot() if robot_path is None else load_robot(robot_path)
    return robot.with_profile(model)


def gait_argument(function):
    """``GAIT``: an activation-sequence file, a chromosome file or an evolve result."""
    return click.argument("gait", type=click.Path(dir_okay=False))(function)


def activations_option(default):
    """``--activations N`` with a given default."""
    return click.option("--activations", type=click.IntRange(min=1, max=MAX_ACTIVATIONS), default=default,
                        show_default=True,
                        help="Number of activations to play (100 ms each).")


def clock_option(default):
    """``--clock HZ``: the controller's clock frequency; the pulse resolution is 12 cycles."""
    return click.option("--clock", "clock_hz", type=FiniteFloatRange(min=1.0, max=MAX_CLOCK_HZ), default=default,
                        show_default=True,
                        help="Clock frequency in Hz (pulse resolution = 12 cycles: 1 us at 12 MHz).")


def activation_time_option(function):
    """``--activation-ms MS``: how long each activation is held (a multiple of the 20 ms frame)."""
    return click.option("--activation-ms", "activation_ms", type=click.IntRange(min=1, max=MAX_ACTIVATION_MS),
                        default=100,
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
