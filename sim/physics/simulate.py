"""Playing activation sequences on the physics stand-in: MuJoCo's batched rollout, on every core.

The robot is placed in its start posture just above the floor and left to settle (``settle_ms``, all
servos holding); from the settled state every sequence then plays ``count`` activations of 100 ms each. The
distance is the body origin's displacement along the settled heading; lateral drift is positive to the
robot's left; the heading change is positive counter-clockwise seen from above (a left turn).
"""

import math
import os
from dataclasses import dataclass

from ..activation import LEG_COUNT, horizontal_bit, vertical_bit
from ..model import DISTANCE_ACTIVATIONS
from ..robot import ACTIVATION_MS
from .mjcf import LENGTH_UNIT_M, leg_geometry, mjcf, servo_rates

__all__ = ["UPRIGHT_TILT_DEG", "PhysicsResult", "PhysicsRobot", "simulate", "yaw_of"]

#: The body counts as fallen once its up axis tilts further than this from vertical.
UPRIGHT_TILT_DEG = 60.0
#: Activations per rollout call: bounds the memory of the per-step states to a few hundred kB a sequence.
_CHUNK_ACTIVATIONS = 10


@dataclass(frozen=True)
class PhysicsResult:
    """What one sequence did in physics."""

    distance_cm: float      #: displacement along the heading the robot had after settling
    lateral_cm: float       #: displacement across it, positive to the left
    heading_deg: float      #: heading change, positive counter-clockwise (left)
    upright: bool           #: the body never tilted more than :data:`UPRIGHT_TILT_DEG`
    max_tilt_deg: float     #: the largest tilt seen
    walked_cm: float        #: each activation's displacement along the heading it started with, summed

    def as_dict(self):
        return {"distance_cm": self.distance_cm, "lateral_cm": self.lateral_cm, "heading_deg": self.heading_deg,
                "upright": self.upright, "max_tilt_deg": self.max_tilt_deg, "walked_cm": self.walked_cm}


class PhysicsRobot:
    """One robot's compiled MuJoCo model and its settled starting state, reusable for many rollouts."""

    def __init__(self, robot, nthread=None):
        import mujoco
        import numpy as np

        if nthread is None:
            nthread = os.cpu_count() or 1
        if isinstance(nthread, bool) or not isinstance(nthread, int) or nthread < 1:
            raise ValueError(f"nthread must be a positive integer, got {nthread!r}")
        self.robot = robot
        self.xml = mjcf(robot)
        self.model = mujoco.MjModel.from_xml_string(self.xml)
        self.nthread = nthread
        self.steps_per_activation = round(ACTIVATION_MS / robot.physics.timestep_ms)
        self._state_spec = mujoco.mjtState.mjSTATE_FULLPHYSICS.value
        self._data = [mujoco.MjData(self.model) for _ in range(nthread)]
        # Controls per leg: (lift when the bit is 1, lift when 0, swing when 1, swing when 0).
        rates = np.array(servo_rates(robot))
        self._lift = np.stack([rates[:, 0], -rates[:, 1]], axis=1)
        self._swing = np.stack([rates[:, 2], -rates[:, 3]], axis=1)
        self.settled = self._settle()

    def _settle(self):
        import mujoco
        import numpy as np

        model, data = self.model, self._data[0]
        mujoco.mj_resetData(model, data)
        for index, (leg, geometry) in enumerate(zip(self.robot.legs, leg_geometry(self.robot), strict=True)):
            lift = leg.start_up * LENGTH_UNIT_M
            swing = geometry.swing_angle(leg.start_back * LENGTH_UNIT_M)
            # Actuators 2i and 2i+1 are leg i's lift and swing servos; each starts holding where it stands.
            for actuator, value in ((2 * index, lift), (2 * index + 1, swing)):
                data.qpos[model.jnt_qposadr[model.actuator_trnid[actuator, 0]]] = value
                data.act[actuator] = value
        data.ctrl[:] = 0
        for _ in range(round(self.robot.physics.settle_ms / self.robot.physics.timestep_ms)):
            mujoco.mj_step(model, data)
        state = np.empty(mujoco.mj_stateSize(model, self._state_spec))
        mujoco.mj_getState(model, data, state, self._state_spec)
        state[0] = 0.0
        return state

    def controls(self, activations):
        """The (N, 12) actuator controls of N activations: per leg, lift then swing."""
        import numpy as np

        activations = np.asarray(activations, dtype=np.int64)
        out = np.empty((len(activations), 2 * LEG_COUNT))
        for leg in range(LEG_COUNT):
            up = np.array([vertical_bit(int(a), leg) for a in activations], dtype=bool)
            back = np.array([horizontal_bit(int(a), leg) for a in activations], dtype=bool)
            out[:, 2 * leg] = np.where(up, self._lift[leg, 0], self._lift[leg, 1])
            out[:, 2 * leg + 1] = np.where(back, self._swing[leg, 0], self._swing[leg, 1])
        return out

    def run(self, activation_rows, progress=None):
        """Play each row of activations (all rows the same length) from the settled state; ``progress(done,
        total)`` is called after each chunk of activations (all rows advance together)."""
        import numpy as np
        from mujoco import rollout

        rows = [list(row) for row in activation_rows]
        if not rows:
            return []
        count = len(rows[0])
        if any(len(row) != count for row in rows):
            raise ValueError(f"all activation rows must have one length, got {sorted({len(r) for r in rows})}")
        batch = len(rows)
        controls = np.stack([self.controls(row) for row in rows])
        state = np.tile(self.settled, (batch, 1))
        start = _pose(state)
        yaw_samples = [start[:, 3]]
        walked = np.zeros(batch)
        previous = start
        max_tilt = np.zeros(batch)
        threads = min(self.nthread, batch) if batch > 1 else 0
        data = self._data[:max(threads, 1)]
        with rollout.Rollout(nthread=threads) as pool:
            for first in range(0, count, _CHUNK_ACTIVATIONS):
                chunk = np.repeat(controls[:, first:first + _CHUNK_ACTIVATIONS], self.steps_per_activation, axis=1)
                states, _ = pool.rollout(self.model, data, state, chunk)
                tilt = _tilt_deg(states)
                max_tilt = np.maximum(max_tilt, tilt.max(axis=1))
                ends = states[:, self.steps_per_activation - 1::self.steps_per_activation]
                for k in range(ends.shape[1]):
                    pose = _pose(ends[:, k])
                    yaw_samples.append(pose[:, 3])
                    walked += ((pose[:, 0] - previous[:, 0]) * np.cos(previous[:, 3])
                               + (pose[:, 1] - previous[:, 1]) * np.sin(previous[:, 3]))
                    previous = pose
                state = states[:, -1].copy()
                if progress is not None:
                    progress(min(first + _CHUNK_ACTIVATIONS, count), count)
        end = _pose(state)
        heading = np.unwrap(np.stack(yaw_samples, axis=1), axis=1)
        results = []
        for b in range(batch):
            x0, y0, _, yaw0 = start[b]
            dx, dy = end[b, 0] - x0, end[b, 1] - y0
            along = dx * math.cos(yaw0) + dy * math.sin(yaw0)
            across = -dx * math.sin(yaw0) + dy * math.cos(yaw0)
            results.append(PhysicsResult(distance_cm=float(along * 100), lateral_cm=float(across * 100),
                                         heading_deg=float(math.degrees(heading[b, -1] - heading[b, 0])),
                                         upright=bool(max_tilt[b] <= UPRIGHT_TILT_DEG),
                                         max_tilt_deg=float(max_tilt[b]), walked_cm=float(walked[b] * 100)))
        return results


def yaw_of(qw, qx, qy, qz):
    """The heading (radians, counter-clockwise) of a body with orientation quaternion (w, x, y, z); arrays too."""
    import numpy as np

    return np.arctan2(2 * (qx * qy + qw * qz), 1 - 2 * (qy * qy + qz * qz))


def _pose(states):
    """(..., 4) body x, y, z and yaw from FULLPHYSICS states (time, then the free joint's qpos)."""
    import numpy as np

    x, y, z = states[..., 1], states[..., 2], states[..., 3]
    yaw = yaw_of(*(states[..., 4 + k] for k in range(4)))
    return np.stack([x, y, z, yaw], axis=-1)


def _tilt_deg(states):
    import numpy as np

    qx, qy = states[..., 5], states[..., 6]
    return np.degrees(np.arccos(np.clip(1 - 2 * (qx * qx + qy * qy), -1.0, 1.0)))


def simulate(robot, sequences, count=DISTANCE_ACTIVATIONS, nthread=None, progress=None):
    """:class:`PhysicsResult` of each :class:`~sim.sequence.ActivationSequence` over ``count`` activations
    (``progress``: see :meth:`PhysicsRobot.run`)."""
    return PhysicsRobot(robot, nthread).run([s.activations(count) for s in sequences], progress)
