"""The top view of a walk: its last sample is the pose the physics measures distances from."""

import numpy as np
import pytest
from gaitkit.sim.physics.simulate import PhysicsRobot
from gaitkit.sim.physics.track import track
from gaitkit.sim.robot import default_robot
from gaitkit.sim.sequence import load_sequence

from tests.cli import GAITS


@pytest.fixture(scope="module")
def physics_robot():
    return PhysicsRobot(default_robot(), nthread=1)


@pytest.mark.parametrize("gait", ["tripod", "ripple"])
def test_track_ends_where_the_physics_measures(physics_robot, gait):
    activations = load_sequence(GAITS / f"{gait}.json").activations(30)
    walked = track(physics_robot, activations)
    result = physics_robot.run([activations])[0]
    assert walked.body_cm[-1].tolist() == pytest.approx([result.distance_cm, result.lateral_cm], abs=1e-9)
    assert walked.heading_deg[-1] == pytest.approx(result.heading_deg, abs=1e-9)
    assert walked.body_cm.shape == (30 * 5 + 1, 2) and walked.feet_cm.shape == (151, 6, 2)
    assert walked.body_cm[0].tolist() == [0.0, 0.0] and walked.times_s[-1] == pytest.approx(3.0)
    # Walking, every foot is on the floor part of the time and off it part of the time.
    assert ((walked.contact.mean(axis=0) > 0.2) & (walked.contact.mean(axis=0) < 0.9)).all()


def test_a_standing_robot_keeps_every_foot_down(physics_robot):
    walked = track(physics_robot, [0x000] * 5, every_ms=50)
    assert walked.contact.all() and np.abs(walked.body_cm).max() < 0.5


@pytest.mark.parametrize("every_ms", [3.0, 0.0, 30.0])
def test_sampling_period_must_divide_the_activation(physics_robot, every_ms):
    with pytest.raises(ValueError, match="every_ms"):
        track(physics_robot, [0], every_ms=every_ms)
