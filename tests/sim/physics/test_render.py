"""MuJoCo's offscreen frames of a walk (EGL here and in CI; elsewhere the test skips without a backend)."""

import os

import numpy as np
import pytest
from gaitkit.sim.physics.render import RenderUnavailable, render_walk
from gaitkit.sim.physics.simulate import PhysicsRobot
from gaitkit.sim.robot import default_robot
from gaitkit.sim.sequence import load_sequence

from tests.cli import GAITS


def _frames(activations, **options):
    try:
        return render_walk(PhysicsRobot(default_robot(), nthread=1), activations, **options)
    except RenderUnavailable as exc:
        if os.environ.get("CI"):
            raise       # CI installs Mesa's EGL (.ci/run) and PyOpenGL: rendering must work there
        pytest.skip(str(exc))


def test_frames_follow_the_walk():
    frames = _frames(load_sequence(GAITS / "tripod.json").activations(4), width=160, height=120)
    assert len(frames) == 5 and all(f.shape == (120, 160, 3) and f.dtype == np.uint8 for f in frames)
    assert frames[0].std() > 10          # a scene, not a blank buffer
    # The legs move between activations, so consecutive frames differ.
    assert all(np.abs(a.astype(int) - b).sum() > 0 for a, b in zip(frames, frames[1:], strict=False))


def test_sampling_faster_than_the_timestep_is_refused():
    with pytest.raises(ValueError, match="every_ms"):
        render_walk(PhysicsRobot(default_robot(), nthread=1), [0], every_ms=1)
