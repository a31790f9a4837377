"""The compiled kernel equals the scalar reference exactly, in both profiles, on sequences and robots of every
kind: the rules are one definition (sim/rules.py), run as Python by the reference and compiled by the kernel."""

import dataclasses

import numba
import numpy as np
import pytest
from gaitkit.sim.batch import expand, total_movement, walks
from gaitkit.sim.kernel import MEMO_TYPE, TABLES_TYPE, call_memo, kernel_tables, play_words
from gaitkit.sim.model import simulate, walk
from gaitkit.sim.robot import MODEL_PROFILES, default_robot
from gaitkit.sim.sequence import ActivationSequence

from tests.robots import random_robot


def assert_agree(robot, activations):
    """Row by row: the kernel's distance, drift and heading, and the reference's last pose."""
    played = walks(robot, activations)
    for row, acts in enumerate(activations):
        pose = simulate(robot, [int(a) for a in acts])[-1].pose
        assert (pose.x, pose.y, pose.heading) == tuple(played[row].tolist()), (row, [hex(a) for a in acts])


def mixed_words(rng, rows, count):
    """Uniformly random words, structured ones (few distinct words, which balance more often), and words that
    keep most feet down, so that grounding, tipping, balance and turning all come into play."""
    uniform = rng.integers(0, 4096, size=(rows, count))
    palette = rng.integers(0, 4096, size=4)
    structured = palette[rng.integers(0, 4, size=(rows, count))]
    lifted = rng.random(size=(rows, count, 6)) < 0.2
    horizontal = rng.integers(0, 2, size=(rows, count, 6))
    shifts = 11 - 2 * np.arange(6)
    mostly_down = ((lifted << shifts) | (horizontal << (shifts - 1))).sum(axis=-1)
    return np.concatenate([uniform, structured, mostly_down])


@pytest.mark.parametrize("profile", MODEL_PROFILES)
def test_agree_on_default_robot_random_sequences(profile):
    rng = np.random.default_rng(1)
    assert_agree(default_robot().with_profile(profile), mixed_words(rng, 60, 40))


def test_random_sequences_rock_bodies_over_their_weakest_edge():
    """The words above reach the gaitkit profile's rocking rule (the CoM inside the support, within the margin),
    so the agreement covers it: at an activation's end, some bodies out of balance hold their CoM inside."""
    from gaitkit.sim.model import support_contains_com

    robot = default_robot()
    rocked = 0
    for acts in mixed_words(np.random.default_rng(1), 60, 40)[::10]:
        for s in simulate(robot, [int(a) for a in acts]):
            feet_x = [leg.foot_x - s.state.back[i] for i, leg in enumerate(robot.legs)]
            rocked += not s.balanced and support_contains_com(robot, feet_x, s.grounded, margin=0)
    assert rocked >= 10


@pytest.mark.parametrize("seed", range(24))
def test_agree_on_random_robots(seed):
    rng = np.random.default_rng(1000 + seed)
    robot = dataclasses.replace(random_robot(rng), profile=MODEL_PROFILES[seed % 2],
                                tipped_percent=int(rng.integers(0, 101)))
    assert_agree(robot, mixed_words(rng, 10, 30))


@pytest.mark.parametrize("profile", MODEL_PROFILES)
def test_cycles_skipped_by_repetition_equal_the_played_out_sequence(profile):
    """The kernel's shortcuts (whole passes, repeated steps, the memo) against the expanded sequence."""
    robot = default_robot().with_profile(profile)
    rng = np.random.default_rng(7)
    sequences = [ActivationSequence([int(v) for v in rng.integers(0, 4096, rng.integers(0, 3))],
                                    [int(v) for v in rng.integers(0, 4096, rng.integers(1, 6))]) for _ in range(40)]
    # Memo rows, a converged family; the tripod turns at each swap, so its passes are replayed turned.
    sequences += [ActivationSequence([], [0x969] * 3 + [0x696] * 3)] * 20
    tail = max(len(s.tail) for s in sequences)
    cycle = max(len(s.cycle) for s in sequences)
    words = np.zeros((len(sequences), tail + cycle), dtype=np.int64)
    repetitions = np.zeros_like(words)
    for row, s in enumerate(sequences):
        words[row, :len(s.tail)], repetitions[row, :len(s.tail)] = s.tail, 1
        words[row, tail:tail + len(s.cycle)], repetitions[row, tail:tail + len(s.cycle)] = s.cycle, 1
    for count in (1, 7, 100, 300):
        played = play_words(robot, words, repetitions, tail, count)
        expanded = walks(robot, expand(sequences, count))
        assert played.tolist() == expanded.tolist()
    one = walk(robot, sequences[-1], 300)
    assert (one.distance, one.lateral, one.heading) == tuple(played[-1].tolist())


def test_expand_and_total_movement():
    robot = default_robot()
    seqs = [ActivationSequence((0x555,), (0x969, 0x696)), ActivationSequence((), (0x000,))]
    acts = expand(seqs, 7)
    assert acts[0].tolist() == [0x555, 0x969, 0x696, 0x969, 0x696, 0x969, 0x696]
    totals = total_movement(robot, acts)
    assert totals.tolist() == [sum(s.movement for s in simulate(robot, list(row))) for row in acts.tolist()]


def test_rejects_wrong_shape():
    with pytest.raises(ValueError, match="shape"):
        walks(default_robot(), np.zeros(5, dtype=np.int64))


def test_movements_are_the_reference_steps():
    robot = default_robot()
    rows = mixed_words(np.random.default_rng(3), 5, 20)
    from gaitkit.sim.batch import movements

    assert movements(robot, rows).tolist() == [[s.movement for s in simulate(robot, [int(a) for a in row])]
                                               for row in rows]


def test_declared_table_type_is_every_robots_tables():
    """The kernel's entry points are compiled for declared types (one compile each, not one per constant a
    caller passes): every robot's tables must have exactly the declared type, or its calls would fail."""
    rng = np.random.default_rng(5)
    robots = [default_robot(), default_robot().with_profile("paper")] + [random_robot(rng) for _ in range(6)]
    for robot in robots:
        assert numba.typeof(kernel_tables(robot)) == TABLES_TYPE
    assert numba.typeof(call_memo(3, 2)) == MEMO_TYPE




@pytest.mark.parametrize("variant", ["nominal", "half-rate-R2", "slow-lift-L1", "short-stroke-L"])
def test_without_the_balance_table_the_kernel_decides_alike(variant):
    """balance_table=False (calibration's many candidate robots) decides each case as it meets it: the same
    walks as with the table."""
    from gaitkit.sim.physics.families import robot_variants

    robot = robot_variants(default_robot())[variant]
    assert len(kernel_tables(robot)[10]) > 0, "the robot must have a table for the comparison to mean anything"
    assert len(kernel_tables(robot, balance_table=False)[10]) == 0
    activations = mixed_words(np.random.default_rng(300), 20, 40)
    assert walks(robot, activations, balance_table=False).tolist() == walks(robot, activations).tolist()
