"""SSC-32 streams and Maestro scripts carry the golden trace's widths, channel by channel.

The expected widths come from sim.trace.golden_trace at 12 MHz (the FPGA's): frame ``F*k + 1`` shows activation
``k``'s positions. The Maestro script is run by a small interpreter of its language here (servo, delay,
begin/repeat), so what is checked is what a Maestro would play."""

import dataclasses
import re

import pytest
from gaitkit.gait_compiler.servo_export import maestro_script, ssc32_lines
from gaitkit.sim.physics.families import robot_variants
from gaitkit.sim.robot import default_robot
from gaitkit.sim.sequence import load_sequence
from gaitkit.sim.servo import servo_plan
from gaitkit.sim.trace import golden_trace

from tests.cli import GAITS

CHANNELS = (16, 17, 18, 19, 20, 21, 0, 1, 2, 3, 4, 5)


def expected(robot, sequence, count):
    """Per activation boundary (the start posture, then after each activation) the twelve widths in us."""
    plan = servo_plan(robot, 12_000_000)
    trace = golden_trace(robot, plan, sequence.activations(count))
    frames = [0] + [plan.frames_per_activation * k + 1 for k in range(count)]
    return [tuple(int(plan.width_us(w)) for w in trace.widths[f]) for f in frames]


def by_servo(robot, channel_widths):
    return tuple(channel_widths[channel] for channel in robot.channels)


def run_maestro(script, activations):
    """The targets (us, by channel) in force at each delay, the first ``activations + 1`` of them."""
    tokens = [t for line in script.splitlines() for t in line.split("#")[0].split()]
    begin = tokens.index("begin")
    stack, targets, held = [], {}, []
    k = 0
    while len(held) <= activations:
        token = tokens[k]
        if token == "servo":
            channel, target = stack.pop(), stack.pop()
            targets[channel] = target / 4
        elif token == "delay":
            stack.pop()
            held.append(dict(targets))
        elif token == "repeat":
            k = begin
        elif token != "begin":
            stack.append(int(token))
        k += 1
    return held


@pytest.mark.parametrize("gait", ["tripod", "wave", "ripple", "random"])
@pytest.mark.parametrize("variant", ["nominal", "half-rate-R2"])
def test_both_controllers_play_the_golden_trace(gait, variant):
    robot = dataclasses.replace(robot_variants(default_robot())[variant], channels=CHANNELS)
    sequence = load_sequence(GAITS / f"{gait}.json")
    want = expected(robot, sequence, 40)
    lines = ssc32_lines(robot, sequence, 40)
    assert len(lines) == 41 and all(line.endswith("\r") for line in lines)
    assert not lines[0].rstrip().endswith("T100") and all(line.endswith(" T100\r") for line in lines[1:])
    got = [by_servo(robot, {int(c): int(w) for c, w in re.findall(r"#(\d+)P(\d+)", line)}) for line in lines]
    assert got == want
    held = run_maestro(maestro_script(robot, sequence), 40)
    assert [by_servo(robot, {c: int(w) for c, w in h.items()}) for h in held] == want


def test_a_channel_beyond_the_maestro_is_refused():
    robot = dataclasses.replace(default_robot(), channels=(*range(11), 30))
    with pytest.raises(ValueError, match="channels 0..23, got 30"):
        maestro_script(robot, load_sequence(GAITS / "tripod.json"))
    assert ssc32_lines(robot, load_sequence(GAITS / "tripod.json"), 1)[0].startswith("#0P")
