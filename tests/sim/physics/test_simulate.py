"""Physics rollouts: the bundled gaits rank as they should, mirror images mirror, results repeat exactly."""

import math
from pathlib import Path

import numpy as np
import pytest
from gaitkit.sim.activation import mirror
from gaitkit.sim.physics.simulate import PhysicsRobot, simulate
from gaitkit.sim.robot import default_robot
from gaitkit.sim.sequence import ActivationSequence, load_sequence

from tests.robots import random_robot

GAITS = Path(__file__).resolve().parents[3] / "examples" / "gaits"
#: The tripod with the right legs' horizontal servos held forward: only the left legs push, so it turns right.
LEFT_PUSH = ActivationSequence((), (0x929,) * 3 + (0x292,) * 3)


@pytest.fixture(scope="module")
def robot():
    return PhysicsRobot(default_robot())


def test_tripod_beats_wave_beats_random(robot):
    names = ("tripod", "wave", "random")
    results = robot.run([load_sequence(GAITS / f"{name}.json").activations(150) for name in names])
    tripod, wave, rand = (r.distance_cm for r in results)
    assert tripod > wave > rand
    assert tripod > 100
    assert all(r.upright for r in results[:2])
    # The tripod walks straight: along its heading, hardly turning, its path the straight line.
    assert abs(results[0].heading_deg) < 5 and abs(results[0].lateral_cm) < 5
    assert results[0].walked_cm == pytest.approx(tripod, rel=0.02)


def test_standing_still_stays_put(robot):
    (result,) = robot.run([load_sequence(GAITS / "standing.json").activations(30)])
    assert abs(result.distance_cm) < 0.1 and abs(result.heading_deg) < 0.1 and result.upright


def test_mirror_image_drifts_the_other_way(robot):
    mirrored = ActivationSequence((), tuple(map(mirror, LEFT_PUSH.cycle)))
    assert mirrored == LEFT_PUSH.mirrored()
    turn, mirror_turn = robot.run([LEFT_PUSH.activations(60), mirrored.activations(60)])
    assert turn.heading_deg < -10
    assert mirror_turn.heading_deg == pytest.approx(-turn.heading_deg, rel=0.05)
    assert mirror_turn.lateral_cm == pytest.approx(-turn.lateral_cm, rel=0.05, abs=0.2)
    assert mirror_turn.distance_cm == pytest.approx(turn.distance_cm, rel=0.05, abs=0.2)


def test_same_inputs_same_result_whatever_the_batch(robot):
    sequences = [load_sequence(GAITS / f"{name}.json") for name in ("ripple", "random", "tripod")]
    together = robot.run([s.activations(40) for s in sequences])
    alone = simulate(default_robot(), sequences[1:2], 40, nthread=1)
    assert together == robot.run([s.activations(40) for s in sequences])
    assert alone[0] == together[1]


def test_rows_must_have_one_length(robot):
    with pytest.raises(ValueError, match="one length"):
        robot.run([[0] * 3, [0] * 4])


def test_nthread_checked():
    with pytest.raises(ValueError, match="got 0"):
        PhysicsRobot(default_robot(), nthread=0)


def test_random_robots_simulate_to_finite_results():
    rng = np.random.default_rng(3)
    for _ in range(4):
        results = PhysicsRobot(random_robot(rng)).run(rng.integers(0, 4096, size=(2, 30)).tolist())
        for result in results:
            assert all(math.isfinite(v) for v in (result.distance_cm, result.lateral_cm, result.heading_deg))
            assert abs(result.distance_cm) < 100
