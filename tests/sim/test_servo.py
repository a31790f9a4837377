"""The shared servo definition: mapping, step quantisation, and the fixed-point position rule."""

from fractions import Fraction

import numpy as np
import pytest
from gaitkit.sim.activation import horizontal_bit, vertical_bit
from gaitkit.sim.model import initial_state, simulate
from gaitkit.sim.robot import default_robot
from gaitkit.sim.servo import (
    ACTIVATION_US,
    FRAME_US,
    FRAMES_PER_ACTIVATION,
    SERVO_COUNT,
    activation_bit,
    servo_index,
    servo_plan,
    step_us,
)

from tests.robots import random_robot


def test_timing_constants():
    assert FRAME_US * FRAMES_PER_ACTIVATION == ACTIVATION_US == 100_000
    assert step_us(12_000_000) == 1
    assert step_us(120_000) == 100
    assert step_us(12e6) == 1


def test_servo_mapping_follows_the_activation_bits():
    rng = np.random.default_rng(1)
    for activation in rng.integers(0, 4096, size=50).tolist():
        for leg in range(6):
            assert (activation >> activation_bit(servo_index(leg, 0))) & 1 == vertical_bit(activation, leg)
            assert (activation >> activation_bit(servo_index(leg, 1))) & 1 == horizontal_bit(activation, leg)
    assert sorted(activation_bit(s) for s in range(SERVO_COUNT)) == list(range(12))


def test_default_robot_at_one_microsecond():
    plan = servo_plan(default_robot(), 12_000_000)
    assert plan.frame_steps == 20_000 and plan.frame_cycles == 240_000 and plan.activation_cycles == 1_200_000
    assert [(s.low, s.high) for s in plan.servos] == [(1000, 2000)] * 12
    # Right legs: up = 2000 us, left legs mirrored; everyone starts down and forward.
    assert plan.widths(initial_state(default_robot())) == (1000, 2000, 2000, 1000) * 3
    assert plan.max_width == 2000


def test_pulse_ends_quantise_to_nearest_step_halves_up():
    robot = default_robot().with_leg(0, pulse_up=1050, pulse_down=1149)
    servo = servo_plan(robot, 120_000).servos[0]  # 100 us steps
    assert (servo.low, servo.high) == (11, 11)
    assert servo.width(0) == servo.width(servo.throw) == 11


@pytest.mark.parametrize("seed", range(20))
def test_widths_reach_both_ends_and_stay_inside(seed):
    rng = np.random.default_rng(seed)
    robot = random_robot(rng)
    clock = int(rng.choice([60_000, 120_000, 1_000_000, 12_000_000, 48_000_000]))
    plan = servo_plan(robot, clock)
    for servo in plan.servos:
        widths = [servo.width(p) for p in range(servo.throw + 1)]
        assert widths[0] == servo.low and widths[-1] == servo.high
        assert widths == sorted(widths)
        assert servo.q(servo.throw) + 1 < 1 << plan.q_bits
        exact = [servo.low + Fraction(p * (servo.high - servo.low), servo.throw) for p in range(servo.throw + 1)]
        assert all(-1 < w - e < 1 for w, e in zip(widths, exact, strict=True))


@pytest.mark.parametrize("seed", range(20))
def test_position_rule_matches_the_model(seed):
    rng = np.random.default_rng(100 + seed)
    robot = random_robot(rng)
    plan = servo_plan(robot, 120_000)
    activations = rng.integers(0, 4096, size=60).tolist()
    positions = [s.start for s in plan.servos]
    state = initial_state(robot)
    assert plan.widths(state) == tuple(s.width(p) for s, p in zip(plan.servos, positions, strict=True))
    for step in simulate(robot, activations):
        positions = [s.move(p, (step.activation >> activation_bit(s.servo)) & 1)
                     for s, p in zip(plan.servos, positions, strict=True)]
        expected = [s.position((step.state.up if s.axis == 0 else step.state.back)[s.leg]) for s in plan.servos]
        assert positions == expected
        assert all(0 <= p <= s.throw for s, p in zip(plan.servos, positions, strict=True))


def test_bad_arguments_name_the_value():
    robot = default_robot()
    with pytest.raises(ValueError, match=r"need >= 60000 Hz, got 59999$"):
        servo_plan(robot, 59_999)
    with pytest.raises(ValueError, match=r"got 1000.5$"):
        servo_plan(robot, 1000.5)
    with pytest.raises(TypeError, match=r"got True$"):
        servo_plan(robot, True)
    with pytest.raises(ValueError, match=r"cycles_per_step must be >= 12, got 11$"):
        servo_plan(robot, 12e6, cycles_per_step=11)
    with pytest.raises(TypeError, match=r"got 'robot'$"):
        servo_plan("robot", 12e6)


def test_activation_time_is_whole_frames():
    robot = default_robot()
    assert servo_plan(robot, 12e6).frames_per_activation == FRAMES_PER_ACTIVATION
    assert servo_plan(robot, 12e6, activation_us=40_000).frames_per_activation == 2
    assert servo_plan(robot, 12e6, activation_us=40_000).activation_cycles == 480_000
    with pytest.raises(ValueError, match=r"multiple of the 20000 us frame, got 30000$"):
        servo_plan(robot, 12e6, activation_us=30_000)
    with pytest.raises(ValueError, match=r"activation_us must be >= 20000, got 0$"):
        servo_plan(robot, 12e6, activation_us=0)
