"""Gait analysis: metrics with known answers, the classifier on hand-written gaits and their variants."""

from pathlib import Path

import numpy as np
import pytest
from gaitkit.sim.activation import LEG_COUNT, activation_from_bits
from gaitkit.sim.analysis import (
    NotPeriodicError,
    analyse,
    classify,
    stability_margin,
    steady_cycle,
    tripod_in_nature,
)
from gaitkit.sim.model import support_contains_com
from gaitkit.sim.robot import default_robot
from gaitkit.sim.sequence import ActivationSequence, load_sequence

from tests.robots import random_robot

GAITS = Path(__file__).resolve().parents[2] / "examples" / "gaits"


@pytest.fixture(scope="module")
def robot():
    return default_robot()


def gait(name):
    return load_sequence(GAITS / f"{name}.json")


def swing_gait(schedule, repeat=3, tail=()):
    """A gait whose phases lift the given legs (up and forward) while the others push (down and back)."""
    cycle = []
    for swinging in schedule:
        vertical = [int(leg in swinging) for leg in range(LEG_COUNT)]
        cycle += [activation_from_bits(vertical, [1 - v for v in vertical])] * repeat
    return ActivationSequence(tuple(tail), tuple(cycle))


def rotated(sequence, shift):
    cycle = sequence.cycle
    return ActivationSequence(sequence.tail, cycle[shift:] + cycle[:shift])


TRIPOD = swing_gait([{0, 3, 4}, {1, 2, 5}])
#: Two strides of 6 in a cycle of 12, each phase two activations long.
TRIPOD_TWO_STRIDES = swing_gait([{0, 3, 4}, {1, 2, 5}, {0, 3, 4}, {1, 2, 5}], repeat=3, tail=(0x000,))
SLOW_TRIPOD = swing_gait([{0, 3, 4}, set(), {1, 2, 5}, set()], repeat=2)
TETRAPOD = swing_gait([{3, 4}, {1, 2}, {0, 5}])
#: Each side rear to front, two activations per swing, the left side half a stride behind: swings overlap.
RIPPLE = swing_gait([{4, 3}, {4, 1}, {2, 1}, {2, 5}, {0, 5}, {0, 3}], repeat=1)
OTHER_TETRAPOD = swing_gait([{4, 1}, {2, 5}, {0, 3}], repeat=2)
WAVE = swing_gait([{4}, {2}, {0}, {5}, {3}, {1}], repeat=1)
BACKWARD_WAVE = swing_gait([{0}, {2}, {4}, {1}, {3}, {5}], repeat=1)
BILATERAL = swing_gait([{4, 5}, {2, 3}, {0, 1}])
#: Full speed on the default robot (its asymmetry test compares per-side means), found by the CGA; not of the
#: tripod class.
OTHER_TRIPLES = swing_gait([{1, 3, 4}, {0, 2, 5}], repeat=2)
IRREGULAR = swing_gait([{0}, {1, 2}, {0, 5}, {3, 4}, {0}, {1, 3}], repeat=1)

CASES = {
    "tripod.json": (gait("tripod"), "tripod"),
    "ripple.json": (gait("ripple"), "ripple/tetrapod"),
    "wave.json": (gait("wave"), "wave/metachronal"),
    "random.json": (gait("random"), "other"),
    "all-together.json": (gait("all-together"), "other"),
    "standing.json": (gait("standing"), "other"),
    "tripod": (TRIPOD, "tripod"),
    "tripod-two-strides": (TRIPOD_TWO_STRIDES, "tripod"),
    "slow-tripod": (SLOW_TRIPOD, "tripod"),
    "tetrapod": (TETRAPOD, "ripple/tetrapod"),
    "ripple": (RIPPLE, "ripple/tetrapod"),
    "other-tetrapod": (OTHER_TETRAPOD, "ripple/tetrapod"),
    "wave": (WAVE, "wave/metachronal"),
    "backward-wave": (BACKWARD_WAVE, "other"),
    "bilateral": (BILATERAL, "other"),
    "irregular": (IRREGULAR, "other"),
    "other-triples": (OTHER_TRIPLES, "other"),
}


@pytest.mark.parametrize("name", CASES)
def test_classifier_on_hand_written_gaits(robot, name):
    sequence, expected = CASES[name]
    result = analyse(robot, sequence)
    assert result.classification == expected, result.evidence
    assert result.tripod_in_nature == tripod_in_nature(robot, sequence)
    assert result.evidence


@pytest.mark.parametrize("name", CASES)
def test_classifier_ignores_rotation_and_mirroring(robot, name):
    sequence, expected = CASES[name]
    variants = [sequence.mirrored()]
    variants += [rotated(sequence, shift) for shift in range(1, len(sequence.cycle))]
    variants += [rotated(sequence.mirrored(), len(sequence.cycle) // 2)]
    for variant in variants:
        assert analyse(robot, variant).classification == expected, variant


def test_other_alternating_triples_are_named(robot):
    result = analyse(robot, OTHER_TRIPLES)
    # The balance margin keeps these triples from walking as far as the tripod (docs/model.md).
    assert result.distance_cm < analyse(robot, TRIPOD).distance_cm
    assert any("two groups of three alternate ({R1,R2,L3} and {L1,L2,R3})" in line for line in result.evidence)
    assert not any("alternate" in line for line in analyse(robot, gait("ripple")).evidence)


def test_tripod_metrics(robot):
    result = analyse(robot, gait("tripod"))
    assert result.period == 6 and result.strides == 1 and result.stride_period == 6
    assert result.duty == (0.5,) * 6
    assert result.phase == (0.0, 0.5, 0.5, 0.0, 0.0, 0.5)
    assert result.min_legs_in_stance == 3 and result.legs_in_stance == (3,) * 6
    # 3 x 6000 + 99 x 15000 sixtieths, less a factor cos(0.4 degrees) on the phases walked turned (test_model).
    assert result.distance_cm == pytest.approx(250.5, abs=0.01)
    # Steady state: two 3-activation phases of 15000 sixtieths each (tests/sim/test_model.py by hand).
    assert result.cycle_distance_cm == pytest.approx(2 * 15000 / 6000)
    assert result.belly_down == 0
    assert result.min_margin_mm > 0
    assert all(m > 0 for m in result.margin_mm)


def test_two_strides_per_cycle(robot):
    result = analyse(robot, TRIPOD_TWO_STRIDES)
    assert result.period == 12 and result.strides == 2 and result.stride_period == 6
    assert result.duty == (0.5,) * 6
    assert result.start == 1 + 12 * result.settle_cycles


def test_ripple_and_wave_metrics(robot):
    ripple = analyse(robot, gait("ripple"))
    assert ripple.duty == pytest.approx((2 / 3,) * 6)
    assert ripple.min_legs_in_stance == 4 and ripple.stride_period == 9
    assert ripple.phase == pytest.approx((0, 2 / 3, 2 / 3, 1 / 3, 1 / 3, 0))
    wave = analyse(robot, gait("wave"))
    assert wave.duty == pytest.approx((18 / 21,) * 6)
    assert wave.min_legs_in_stance == 5 and wave.stride_period == 21
    assert wave.phase == pytest.approx((0, 9 / 21, 18 / 21, 6 / 21, 15 / 21, 3 / 21))


def test_standing_and_belly(robot):
    standing = analyse(robot, gait("standing"))
    assert standing.duty == (1.0,) * 6 and standing.strides == 0 and standing.stride_period is None
    assert standing.phase == (None,) * 6
    # All feet forward and down: the nearest support edges are the sides, 90 mm from the CoM.
    assert standing.min_margin_mm == pytest.approx(90.0)
    together = analyse(robot, gait("all-together"))
    assert together.belly_down == 3 and together.min_legs_in_stance == 0
    assert together.margin_mm[:3].count(None) + together.margin_mm[3:].count(None) == 3


def test_steady_state_skips_the_transient(robot):
    # Back, back, forward: the legs creep back one step per cycle until max_back clamps them (0, 100, 200, 200).
    sequence = ActivationSequence((), (0x555, 0x555, 0x000))
    cycle = steady_cycle(robot, sequence)
    assert cycle.settle_cycles == 2 and cycle.start == 6
    assert cycle.steps[0].state.back == (300,) * 6
    assert steady_cycle(robot, sequence, max_cycles=3).start == 6
    with pytest.raises(NotPeriodicError, match="did not repeat within 2 cycle"):
        steady_cycle(robot, sequence, max_cycles=2)


def test_margin_agrees_with_the_model_balance():
    # The model's balance test (CoM at least balance_margin inside) on random robots, random foot
    # positions and random sets of three or more feet.
    rng = np.random.default_rng(3)
    outcomes = set()
    for _ in range(300):
        bot = random_robot(rng)
        feet_x = [leg.foot_x - int(rng.integers(0, leg.max_back + 1)) for leg in bot.legs]
        grounded = tuple(bool(g) for g in rng.random(6) < 0.6)
        if sum(grounded) < 3:
            continue
        margin = stability_margin(bot, feet_x, grounded)
        balanced = support_contains_com(bot, feet_x, grounded)
        assert (margin >= bot.balance_margin) == balanced, (bot, feet_x, grounded, margin)
        outcomes.add(balanced)
    assert outcomes == {True, False}


def test_margin_geometry(robot):
    feet_x = [leg.foot_x for leg in robot.legs]
    square = (True, True, False, False, True, True)   # R1, L1, R3, L3: a 240 x 180 mm rectangle
    assert stability_margin(robot, feet_x, square) == pytest.approx(900)  # 90 mm sideways to R1-R3
    assert stability_margin(robot, feet_x, (True, True, False, False, False, False)) == pytest.approx(-1350)
    assert stability_margin(robot, feet_x, (True,) + (False,) * 5) == pytest.approx(-(1350**2 + 900**2) ** 0.5)
    assert stability_margin(robot, feet_x, (False,) * 6) is None


def test_classify_on_a_stance_matrix():
    tripod = [[t < 3 for t in range(6)] if leg in (1, 2, 5) else [t >= 3 for t in range(6)] for leg in range(6)]
    assert classify([tuple(r) for r in tripod])[0] == "tripod"
    one_late = [list(r) for r in tripod]
    one_late[4] = [t >= 4 for t in range(6)]        # R3 lands a sixth of a stride after R1 and L2
    kind, evidence = classify([tuple(r) for r in one_late])
    assert kind != "tripod" and any("R3" in line for line in evidence)
    assert classify([tuple(r) for r in one_late], tolerance=0.2)[0] == "tripod"


def test_random_gaits_class_is_invariant(robot):
    # On the default robot a full vertical throw takes one activation, so the stance pattern is a function of
    # the activations alone and rotating the cycle rotates it exactly.
    rng = np.random.default_rng(11)
    classes = set()
    for _ in range(60):
        sequence = ActivationSequence((), tuple(int(a) for a in rng.integers(0, 4096, size=int(rng.integers(1, 16)))))
        result = analyse(robot, sequence)
        classes.add(result.classification)
        shift = int(rng.integers(0, len(sequence.cycle)))
        turned = analyse(robot, rotated(sequence, shift))
        assert turned.classification == result.classification
        assert turned.duty == result.duty and turned.min_legs_in_stance == result.min_legs_in_stance
        mirrored = analyse(robot, sequence.mirrored())
        assert mirrored.classification == result.classification
        assert mirrored.duty == tuple(result.duty[leg ^ 1] for leg in range(LEG_COUNT))
    assert "other" in classes


FAMILIES = {
    "tripod": ([{0, 3, 4}, {1, 2, 5}], "tripod"),
    "tetrapod": ([{3, 4}, {1, 2}, {0, 5}], "ripple/tetrapod"),
    "wave": ([{4}, {2}, {0}, {5}, {3}, {1}], "wave/metachronal"),
}


@pytest.mark.parametrize("family", FAMILIES)
def test_families_with_random_timing(robot, family):
    # Each swing lasts the same random number of activations, with random all-legs-down pauses between swings.
    schedule, expected = FAMILIES[family]
    rng = np.random.default_rng(len(family))
    for _ in range(10):
        swing = int(rng.integers(1, 4))
        pause = int(rng.integers(0, 2))
        phases = [group for g in schedule for group in [g] * swing + [set()] * pause]
        sequence = swing_gait(phases, repeat=1, tail=tuple(int(a) for a in rng.integers(0, 4096, 2)))
        result = analyse(robot, sequence)
        assert result.classification == expected, (phases, result.evidence)
        assert result.duty == pytest.approx((1 - swing / len(phases),) * 6)
