"""The model must be physically sensible on the default robot, and its formulas hold as documented."""

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from gaitkit.sim.batch import expand, total_movement
from gaitkit.sim.model import (
    DISTANCE_ACTIVATIONS,
    SUBUNITS,
    LegsState,
    distance,
    fitness,
    heading_degrees,
    initial_state,
    simulate,
    step,
    walk,
)
from gaitkit.sim.robot import default_robot
from gaitkit.sim.sequence import ActivationSequence, load_sequence

GAITS = Path(__file__).resolve().parents[2] / "examples" / "gaits"


def gait(name):
    return load_sequence(GAITS / f"{name}.json")


@pytest.fixture(scope="module")
def robot():
    return default_robot()


def test_gait_ranking(robot):
    # The physics stand-in's order (docs/physics.md): tripod 263.5, all legs together 113.4, ripple 55.7,
    # wave 44.7 cm; a random gait goes nowhere much.
    d = {name: distance(robot, gait(name)) for name in ("tripod", "ripple", "wave", "random", "all-together")}
    assert d["tripod"] > d["all-together"] > d["ripple"] > d["wave"] > abs(d["random"])


def test_many_random_gaits_lose_to_the_tripod(robot):
    # The 200 gaits go through the kernel (tests/sim/test_kernel.py holds it equal to this model), the ten that
    # come closest through the model itself: the same proof in a fraction of the time.
    rng = np.random.default_rng(7)
    tripod = distance(robot, gait("tripod"))
    gaits = [ActivationSequence((), tuple(int(a) for a in rng.integers(0, 4096, size=int(rng.integers(1, 20)))))
             for _ in range(200)]
    moved = total_movement(robot, expand(gaits, DISTANCE_ACTIVATIONS))
    assert moved.max() < tripod / 2
    for row in np.argsort(moved)[-10:]:
        assert distance(robot, gaits[row]) == moved[row]


def test_tripod_distance_by_hand(robot):
    # In sixtieths. An activation that keeps the stance tripod pushes its 3 feet back 50 in each half, an equal
    # push that moves the body 2 x 50 x 60 = 6000 without turning it. An activation that swaps the tripods: at
    # its middle all six feet are half-way (-100) and bear load, three pushing +50 and three returning -50; the
    # six equal-stiffness loads are symmetric front to back, so the mean push is 0 and the body only turns
    # (the two tripods' feet lie on opposite sides: +0.48 degrees, undone at the next swap); in its second half
    # only the new tripod is down and pushes +50 each: +3000. So a 3-activation phase makes 3000 + 2 x 6000,
    # except the very first, which starts with every foot down: 3 x 6000. Every other phase walks turned by the
    # swap's turn, which costs it a factor cos(turn) of its 15000 along the initial heading (and one subunit of
    # rounding at most, where a swap's second half is turned into the activation's frame).
    steps = simulate(robot, gait("tripod").activations(4))
    assert [s.movement for s in steps] == [6000, 6000, 6000, 3000]
    turn = steps[3].pose.heading
    assert steps[2].pose.heading == 0 and turn > 0
    expected = 3 * 6000 + 49 * 15000 + 50 * 15000 * math.cos(heading_degrees(turn) * math.pi / 180)
    assert abs(distance(robot, gait("tripod")) - expected) <= 100
    assert simulate(robot, gait("tripod").activations(7))[-1].pose.heading == 0


def test_paper_profile_applies_figure_3_once_per_activation(robot):
    # Once per activation the swap is instantaneous: every activation of the tripod pushes 3 x 100 back.
    paper = robot.with_profile("paper")
    assert [s.movement for s in simulate(paper, gait("tripod").activations(7))] == [6000] * 7
    assert all(s.pose.y == 0 and s.pose.heading == 0 for s in simulate(paper, gait("random").activations(50)))


def test_a_gait_pushing_with_one_side_turns(robot):
    # The right tripod legs push back while the left ones return: the body spins clockwise, going nowhere.
    from gaitkit.sim.activation import RIGHT_LEGS, activation_from_bits

    def phase(swing):
        # Right legs push back in stance and return in swing; left legs the other way round.
        return (activation_from_bits([int(i in swing) for i in range(6)],
                                     [int((i in RIGHT_LEGS) != (i in swing)) for i in range(6)]),) * 3

    spin = ActivationSequence((), phase({1, 2, 5}) + phase({0, 3, 4}))
    walked = walk(robot, spin)
    assert walked.heading_deg > 360                          # counter-clockwise, more than a whole turn
    assert abs(walked.distance_cm) < 0.1 * walk(robot, gait("tripod")).distance_cm
    assert abs(walk(robot, spin.mirrored()).heading_deg + walked.heading_deg) < 0.01


def test_standing_still_goes_nowhere(robot):
    assert distance(robot, gait("standing")) == 0
    assert all(s.movement == 0 and s.balanced for s in simulate(robot, gait("standing").activations(50)))


def test_all_legs_together_lose_balance(robot):
    steps = simulate(robot, gait("all-together").activations(12))
    assert any(s.belly_down and not s.balanced for s in steps)


@pytest.mark.parametrize("name", ["tripod", "ripple", "wave", "random", "all-together"])
def test_mirror_image_goes_as_far(robot, name):
    seq = gait(name)
    assert distance(robot, seq.mirrored()) == distance(robot, seq)


@pytest.mark.parametrize("leg", range(6))
def test_one_weak_leg_walks_a_tripod_less_far(robot, leg):
    weak = robot.with_leg(leg, **{f"rate_{d}": max(1, getattr(robot.legs[leg], f"rate_{d}") // 2)
                                  for d in ("up", "down", "back", "forward")})
    assert distance(weak, gait("tripod")) < distance(robot, gait("tripod"))


def test_fitness_is_100_activations(robot):
    seq = gait("ripple")
    assert fitness(robot, seq) == sum(s.movement for s in simulate(robot, seq.activations(100)))


def test_step_clamps_at_limits(robot):
    state = initial_state(robot)
    for _ in range(10):
        state = step(robot, state, 0x555).state
    assert state.back == tuple(leg.max_back for leg in robot.legs)
    assert state.up == tuple(leg.max_down for leg in robot.legs)


def test_unbalanced_penalty_and_asymmetry_as_documented(robot):
    # The paper's rules (the paper profile). Only the right legs down: three collinear feet cannot hold the CoM.
    paper = robot.with_profile("paper")
    right_down = 0b01_10_01_10_01_10
    s = step(paper, initial_state(paper), right_down)
    assert s.grounded == (True, False, True, False, True, False)
    assert not s.balanced
    # Right legs pushed 100 each, no left legs grounded so no asymmetry term: mean 100, minus the penalty.
    assert s.movement == SUBUNITS * 100 - SUBUNITS * paper.balance_penalty

    # A tripod with leg 1 halved: per-side means 75 (left) and 100 (right), half the difference taken off.
    weak = paper.with_leg(1, rate_back=50)
    s = step(weak, initial_state(weak), 0x969)
    mean = SUBUNITS * 250 // 3
    assert s.movement == mean - (SUBUNITS * 100 - SUBUNITS * 150 // 2) // 2


def test_a_body_out_of_balance_tips_and_moves_its_tipped_share(robot):
    # gaitkit: the same right legs, unable to hold the body, tip it onto its belly edge: no penalty, but only
    # tipped_percent of the motion their push would give.
    # From a posture with the left legs already up (at the start, they would still be below the belly half-way
    # through lifting, and the body would tip onto them).
    right_down = 0b01_10_01_10_01_10
    lifted = LegsState(up=(-300, 100) * 3, back=(0,) * 6)
    s = step(robot, lifted, right_down)
    assert not s.balanced
    assert s.movement == SUBUNITS * 100 * robot.tipped_percent // 100
    assert step(dataclasses.replace(robot, tipped_percent=0), lifted, right_down).movement == 0


def test_a_body_inside_its_support_but_within_the_margin_rocks_over_the_weakest_edge(robot):
    from gaitkit.sim.model import belly_corners
    from gaitkit.sim.rules import SUBUNITS, rocked_motion, rocking_support

    # L1, R3, L3 down (legs 1, 4, 5), R1, R2, L2 up: the CoM is 9 mm inside the diagonal R3-L1, short of the
    # 15 mm margin. The body tips over that diagonal and lands on R1's raised foot (14.4 cm out, 40 mm up: a
    # smaller angle than the belly's front right corner, 9.5 cm out, 30 mm up).
    feet_x = [leg.foot_x for leg in robot.legs]
    feet_y = [leg.foot_y for leg in robot.legs]
    ups = [100, -300, 100, 100, -300, -300]
    mask = 0b110010
    assert belly_corners(robot) == (1300, -1300, 319)
    assert rocking_support(feet_x, feet_y, ups, mask, 0, 0, *belly_corners(robot)) == (1, 4, 0)
    # R1 swinging back on the floor pushes the right front forward, L1 and R3 push the body back: it turns left.
    d = [100, -100, 0, 0, -100, 0]
    forward, left, turn = rocked_motion(feet_x[1], feet_y[1], d[1], feet_x[4], feet_y[4], d[4], feet_x[0], feet_y[0],
                                        d[0])
    assert turn > 0 and forward < 0
    # As a step: the rocked motion, not the standing one (which would move it straight back), whole.
    state = LegsState(up=(100, -300, 100, 100, -300, -300), back=(0, 200, 0, 0, 200, 200))
    s = step(robot, state, 0b11_00_11_11_00_00)
    assert s.grounded == (False, True, False, False, True, True) and not s.balanced
    assert s.pose.heading > 0
    # Standing on the same feet, it would move straight back by the feet's 10 mm in each half.
    assert (forward, left) != (-SUBUNITS * 100, 0)


def test_contact_tolerance_grounds_nearly_lowest_feet(robot):
    # Leg 0 cannot reach as low as the others: 10 (1 mm) short.
    short = robot.with_leg(0, max_down=robot.legs[0].max_down + 10, start_up=robot.legs[0].max_down + 10)
    assert all(step(short, initial_state(short), 0x555).grounded)
    import dataclasses
    rigid = dataclasses.replace(short, contact_tolerance=5)
    assert step(rigid, initial_state(rigid), 0x555).grounded == (False, True, True, True, True, True)


def test_collinear_feet_never_balance_even_with_the_com_on_their_line(robot):
    import dataclasses

    from gaitkit.sim.model import support_contains_com

    right_only = (True, False, True, False, True, False)
    feet_x = [leg.foot_x for leg in robot.legs]
    on_line = dataclasses.replace(robot, com_x=2000, com_y=-900, balance_margin=0)
    assert not support_contains_com(on_line, feet_x, right_only)
    inside = dataclasses.replace(robot, com_x=0, com_y=-900, balance_margin=0)
    assert not support_contains_com(inside, feet_x, right_only)


def test_balance_margin_is_a_distance_from_every_edge(robot):
    import dataclasses

    from gaitkit.sim.model import support_contains_com

    # Feet 0, 1, 4, 5 stand on a 2400 x 1800 rectangle around the CoM: 900 from the side edges,
    # 1050 from the rear edge and 1350 from the front edge, so the nearest edge is 900 away.
    corners = (True, True, False, False, True, True)
    feet_x = [leg.foot_x for leg in robot.legs]
    assert support_contains_com(dataclasses.replace(robot, balance_margin=900), feet_x, corners)
    assert not support_contains_com(dataclasses.replace(robot, balance_margin=901), feet_x, corners)
    # Off-centre: the CoM 899 from the right edge fails a 900 margin.
    shifted = dataclasses.replace(robot, com_y=-1, balance_margin=900)
    assert not support_contains_com(shifted, feet_x, corners)


def test_only_the_classic_tripod_alternation_walks_at_full_speed(robot):
    from itertools import combinations

    from gaitkit.sim.activation import activation_from_bits

    def word(swing):
        return activation_from_bits([int(i in swing) for i in range(6)], [int(i not in swing) for i in range(6)])

    best = {}
    for group in combinations(range(6), 3):
        other = tuple(sorted(set(range(6)) - set(group)))
        gait_ = ActivationSequence((), (word(set(group)),) * 3 + (word(set(other)),) * 3)
        best[frozenset((group, other))] = distance(robot, gait_)
    ranked = sorted(best.items(), key=lambda item: -item[1])
    assert ranked[0][0] == frozenset(((0, 3, 4), (1, 2, 5)))
    assert ranked[0][1] > ranked[1][1]


@pytest.mark.parametrize("profile", ["paper", "gaitkit"])
def test_memoised_steps_are_the_rules_worked_afresh(profile):
    """step() keeps each (state, activation)'s result per robot: a memoised step must equal Figure 3 worked
    again from scratch, and equal robots that are different objects must not share entries wrongly."""
    from gaitkit.sim import model

    from tests.robots import random_robot

    rng = np.random.default_rng(3)
    robots = [default_robot().with_profile(profile)]
    robots += [dataclasses.replace(random_robot(rng), profile=profile) for _ in range(3)]
    for robot in robots:
        sequence = [int(a) for a in rng.integers(0, 4096, 4)] * 20     # cyclic: later steps come from the memo
        steps = model.simulate(robot, sequence)
        state = model.initial_state(robot)
        for activation, made in zip(sequence, steps, strict=True):
            after, motion, grounded, belly_down, balanced = model._activation(
                robot, model.profile_number(robot), state, activation)
            assert (made.state, made.grounded, made.belly_down, made.balanced) == (after, grounded, belly_down,
                                                                                    balanced)
            state = after
        assert model.simulate(dataclasses.replace(robot), sequence) == steps
