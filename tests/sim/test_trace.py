"""The golden trace's timing: which frame shows which activation."""

import numpy as np
from gaitkit.sim.model import initial_state, simulate
from gaitkit.sim.robot import default_robot
from gaitkit.sim.servo import FRAMES_PER_ACTIVATION, servo_plan
from gaitkit.sim.trace import frame_activation, frame_count, golden_trace

from tests.robots import random_robot


def test_frame_timing():
    assert [frame_activation(f) for f in range(12)] == [None, 0, 0, 0, 0, 0, 1, 1, 1, 1, 1, 2]
    assert frame_count(0) == 1 and frame_count(3) == 1 + 3 * FRAMES_PER_ACTIVATION
    assert frame_activation(frame_count(3) - 1) == 2


def test_trace_follows_the_model():
    rng = np.random.default_rng(3)
    for robot in (default_robot(), random_robot(rng)):
        plan = servo_plan(robot, 120_000)
        activations = rng.integers(0, 4096, size=7).tolist()
        trace = golden_trace(robot, plan, activations)
        states = [initial_state(robot)] + [s.state for s in simulate(robot, activations)]
        assert len(trace.widths) == frame_count(7)
        assert trace.widths[0] == plan.widths(states[0])
        for frame in range(1, len(trace.widths)):
            assert trace.widths[frame] == plan.widths(states[frame_activation(frame) + 1])
        assert trace.widths_us()[0][0] == float(trace.widths[0][0] * plan.step_us)


def test_tripod_moves_opposite_legs_opposite_ways():
    robot = default_robot()
    plan = servo_plan(robot, 12_000_000)
    trace = golden_trace(robot, plan, [0x969])
    # 0x969: legs 0, 3, 4 up and forward; legs 1, 2, 5 down and back (docs/conventions.md).
    assert trace.widths[1][0] == 2000 and trace.widths[1][6] == 1000  # leg 0 up (right), leg 3 up (left)
    assert trace.widths[1][3] == 1333 and trace.widths[1][7] == 1000  # leg 1 a third back, leg 3 stays forward
