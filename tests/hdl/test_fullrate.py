# amaranth: UnusedElaboratable=no
"""Full-rate verification of the real controller (library level; the CLI is tested in tests/gaitkit)."""

import numpy as np
import pytest
from gaitkit.hdl.fullrate import verify_full_rate
from gaitkit.sim.sequence import ActivationSequence

from tests.robots import random_robot


@pytest.mark.parametrize("seed", [3])
def test_full_rate_random_robot_and_gait(seed, tmp_path):
    """A random robot (uneven legs, inverted servos, odd rates) and a random gait, at the real clock."""
    rng = np.random.default_rng(seed)
    robot = random_robot(rng)
    sequence = ActivationSequence(tuple(int(a) for a in rng.integers(0, 4096, 2)),
                                  tuple(int(a) for a in rng.integers(0, 4096, 5)))
    result, _ = verify_full_rate(robot, sequence, 8, tmp_path)
    assert (result.frames, result.activations) == (41, 8)
