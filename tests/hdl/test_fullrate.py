# amaranth: UnusedElaboratable=no
"""Full-rate verification of the real controller (library level; the CLI is tested in tests/gaitkit)."""

import numpy as np
import pytest
from gaitkit.hdl.fullrate import MARGIN_CYCLES, verify_full_rate
from gaitkit.sim.robot import default_robot, load_robot
from gaitkit.sim.sequence import ActivationSequence, load_sequence

from tests.cli import GAITS, ROOT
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
    assert result.simulated_frames + result.proven_frames == 41


@pytest.mark.parametrize(("gait", "robot", "rle"), [("tripod.json", None, False)])
def test_skipping_equals_simulating_every_cycle(gait, robot, rle, tmp_path):
    """A bundled gait (the CLI test's design, so its simulator is cached): 300 activations proven from a repeat
    measure, over the cycles both cover, what simulating every cycle to a partial frame past the repeat
    measures. (The wave, whose state repeats only at frame 116, would cost 20 s more here: the CLI test checks
    its proven frames against the golden trace instead.)"""
    robot = default_robot() if robot is None else load_robot(ROOT / "robots" / robot)
    _, simulator = verify_full_rate(robot, load_sequence(GAITS / gait), 1, tmp_path, rle=rle)
    frames = 300 * 5 + 1
    skipped = simulator.run(frames * 240_000 + MARGIN_CYCLES, frame_cycles=240_000)
    first, again = skipped.repeat
    assert first > 0 and skipped.simulated_cycles == again * 240_000
    cycles = (again + 2) * 240_000 + 100_000
    full = simulator.run(cycles)
    assert full.repeat is None and full.simulated_cycles == cycles
    assert len(full.held) == again + 3 and skipped.held[:again + 3] == full.held   # the last frame's pwm[0] fell
    for servo in range(12):
        ends = skipped.rises[servo] + skipped.widths[servo]
        assert len(skipped.widths[servo]) == frames
        assert np.array_equal(skipped.rises[servo][ends < cycles], full.rises[servo])
        assert np.array_equal(skipped.widths[servo][ends < cycles], full.widths[servo])


def test_the_harness_reports_each_second_of_robot_time(tmp_path):
    """A long simulation says where it is: the harness writes a progress line every PROGRESS_CYCLES cycles
    (a second of robot time at 12 MHz), passed on as progress(cycle, cycles)."""
    from gaitkit.hdl.cxxrtl import PROGRESS_CYCLES

    calls = []
    result, _ = verify_full_rate(default_robot(), load_sequence(GAITS / "tripod.json"), 12, tmp_path, skip=False,
                                 progress=lambda cycle, cycles: calls.append((cycle, cycles)))
    assert result.frames > 0
    assert [cycle // PROGRESS_CYCLES for cycle, _ in calls] == [0] and calls[0][0] == PROGRESS_CYCLES - 1
    assert calls[0][1] > PROGRESS_CYCLES
