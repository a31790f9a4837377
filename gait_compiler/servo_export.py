"""A gait for a hobby servo controller instead of an FPGA: Lynxmotion SSC-32 commands or a Pololu Maestro script.

Both carry the widths the FPGA's servo bank produces (:func:`sim.trace.golden_trace` at 12 MHz, where a step
is exactly 1 us): the start posture, then per activation the twelve widths of the leg state after it. Servo
``s = 2 * leg + axis`` (docs/conventions.md) goes to controller channel ``robot.channels[s]`` (the robot
TOML's ``[servo_controller] channels``).

* **SSC-32** (:func:`ssc32_lines`): one group move per activation, ``#<ch>P<us> ... T<ms>`` ending in a carriage
  return, the move spread over the activation (``T`` = its 100 ms), as the SSC-32 manual's group move. The
  SSC-32 keeps no sequence, so the host sends every line (``gaitkit export --port`` does, in real time); a file
  holds a given number of activations.
* **Maestro** (:func:`maestro_script`): a script for the Maestro's own interpreter. Targets are in quarter
  microseconds (``<target> <channel> servo``), ``<ms> delay`` holds each activation, and the steady-state
  cycle (:func:`sim.analysis.steady_cycle`: the leg state repeats) loops in ``begin ... repeat``, so the
  Maestro plays the gait forever on its own. Widths change at once, as the FPGA's do; the servos move at
  their own speed.
"""

from gaitkit.sim.analysis import steady_cycle
from gaitkit.sim.servo import ACTIVATION_US, servo_plan
from gaitkit.sim.trace import FRAME_LATENCY, golden_trace

__all__ = ["CONTROLLERS", "MAESTRO_CHANNELS", "SSC32_CHANNELS", "ChannelError", "activation_widths", "maestro_script",
           "ssc32_line", "ssc32_lines"]

#: Channels each controller has (the Mini Maestro 24 is the largest Maestro).
SSC32_CHANNELS = 32
MAESTRO_CHANNELS = 24
CONTROLLERS = ("ssc32", "maestro")
#: The clock whose 12-cycle step is exactly one microsecond: widths in us are the trace's steps.
_CLOCK_HZ = 12_000_000


class ChannelError(ValueError):
    """A servo is mapped to a channel the controller does not have."""


def _plan(robot):
    return servo_plan(robot, _CLOCK_HZ)


def _check_channels(robot, channels):
    for servo, channel in enumerate(robot.channels):
        if channel >= channels:
            raise ChannelError(f"servo {servo} is mapped to channel {channel}; this controller has channels "
                             f"0..{channels - 1}, got {channel}")


def activation_widths(robot, activations):
    """The start posture's twelve widths (us), then those after each of ``activations``: len + 1 rows, read off
    the golden trace (frame 0, then the first frame showing each activation)."""
    plan = _plan(robot)
    trace = golden_trace(robot, plan, [int(a) for a in activations])
    frames = [0] + [FRAME_LATENCY + plan.frames_per_activation * k for k in range(len(trace.activations))]
    return [tuple(int(plan.width_us(w)) for w in trace.widths[f]) for f in frames]


def ssc32_line(robot, widths, move_ms=None):
    """One SSC-32 group move: every servo's channel and width, then ``T<ms>`` if given, and a carriage return."""
    _check_channels(robot, SSC32_CHANNELS)
    pairs = sorted(zip(robot.channels, widths, strict=True))
    return " ".join(f"#{channel}P{width}" for channel, width in pairs) + ("" if move_ms is None else f" T{move_ms}") \
        + "\r"


def ssc32_lines(robot, sequence, activations):
    """The SSC-32 lines of ``activations`` activations of ``sequence``: the start posture at once, then one
    group move per activation spread over it."""
    rows = activation_widths(robot, sequence.activations(activations))
    move_ms = ACTIVATION_US // 1000
    return [ssc32_line(robot, rows[0])] + [ssc32_line(robot, row, move_ms) for row in rows[1:]]


def maestro_script(robot, sequence, title="gait"):
    """A Maestro script that plays ``sequence`` forever: the start posture, the activations before the steady
    state once, then the steady-state cycle in a loop."""
    _check_channels(robot, MAESTRO_CHANNELS)
    steady = steady_cycle(robot, sequence)
    played = sequence.activations(steady.start + len(steady.steps))
    rows = activation_widths(robot, played)
    delay = ACTIVATION_US // 1000

    def targets(widths, indent=""):
        pairs = sorted(zip(robot.channels, widths, strict=True))
        return indent + " ".join(f"{4 * width} {channel} servo" for channel, width in pairs)

    # Names go into comments, which end at a line break: none may break a line.
    title, name = (" ".join(str(text).split()) for text in (title, robot.name))
    lines = [f"# {title} on {name}: written by gaitkit export --to maestro (docs/servo-controllers.md)",
             "# targets in quarter-microseconds; one activation every 100 ms",
             "# start posture, held 500 ms",
             targets(rows[0]), "500 delay",
             f"# {steady.start} activations before the steady state, once"]
    for k in range(steady.start):
        lines += [f"{targets(rows[k + 1])} {delay} delay  # activation {k}: 0x{played[k]:03X}"]
    lines.append(f"# the steady-state cycle: {len(steady.steps)} activations, forever")
    lines.append("begin")
    for k in range(steady.start, steady.start + len(steady.steps)):
        lines.append(f"{targets(rows[k + 1], '  ')} {delay} delay  # 0x{played[k]:03X}")
    lines.append("repeat")
    return "\n".join(lines) + "\n"
