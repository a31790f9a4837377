"""The batch evaluator agrees exactly with the scalar reference, for thousands of sequences and robots."""

import numpy as np
import pytest
from gaitkit.sim.batch import evaluate, expand, total_movement
from gaitkit.sim.model import simulate
from gaitkit.sim.robot import default_robot
from gaitkit.sim.sequence import ActivationSequence

from tests.robots import random_robot


def assert_agree(robot, activations):
    batch = evaluate(robot, activations)
    for row, acts in enumerate(activations):
        steps = simulate(robot, [int(a) for a in acts])
        assert [s.movement for s in steps] == batch.movement[row].tolist()
        assert [list(s.grounded) for s in steps] == batch.grounded[row].tolist()
        assert [s.balanced for s in steps] == batch.balanced[row].tolist()
        assert [s.belly_down for s in steps] == batch.belly_down[row].tolist()
        assert [list(s.state.up) for s in steps] == batch.up[row].tolist()
        assert [list(s.state.back) for s in steps] == batch.back[row].tolist()
        assert [s.thrust_right for s in steps] == batch.thrust_right[row].tolist()
        assert [s.thrust_left for s in steps] == batch.thrust_left[row].tolist()


def test_agree_on_default_robot_random_sequences():
    rng = np.random.default_rng(1)
    assert_agree(default_robot(), rng.integers(0, 4096, size=(1000, 40)))


@pytest.mark.parametrize("seed", range(40))
def test_agree_on_random_robots(seed):
    rng = np.random.default_rng(1000 + seed)
    robot = random_robot(rng)
    # Mix uniformly random words with structured ones (few distinct words) that reach balance more often.
    uniform = rng.integers(0, 4096, size=(30, 30))
    palette = rng.integers(0, 4096, size=4)
    structured = palette[rng.integers(0, 4, size=(30, 30))]
    # And words that keep most feet down, so that grounding, balance and asymmetry all come into play.
    lifted = rng.random(size=(30, 30, 6)) < 0.2
    horizontal = rng.integers(0, 2, size=(30, 30, 6))
    shifts = 11 - 2 * np.arange(6)
    mostly_down = ((lifted << shifts) | (horizontal << (shifts - 1))).sum(axis=-1)
    assert_agree(robot, np.concatenate([uniform, structured, mostly_down]))


def test_expand_and_total_movement():
    robot = default_robot()
    seqs = [ActivationSequence((0x555,), (0x969, 0x696)), ActivationSequence((), (0x000,))]
    acts = expand(seqs, 7)
    assert acts[0].tolist() == [0x555, 0x969, 0x696, 0x969, 0x696, 0x969, 0x696]
    totals = total_movement(robot, acts)
    assert totals.tolist() == [sum(s.movement for s in simulate(robot, list(row))) for row in acts.tolist()]


def test_rejects_wrong_shape():
    with pytest.raises(ValueError, match="shape"):
        evaluate(default_robot(), np.zeros(5, dtype=np.int64))
