"""Where the body and feet went in physics: the top view of one walk, sampled in time.

:func:`track` plays a sequence from the settled start posture (as :meth:`PhysicsRobot.run` does) and records,
every ``every_ms``, the body's position and heading and each foot's position and floor contact, all in the
*start frame*: x along the heading the robot had after settling, y to its left, in centimetres; the heading
change in degrees, counter-clockwise positive. The last sample is the pose :meth:`PhysicsRobot.run` measures
its distance from (a test holds them equal).
"""

import math
from dataclasses import dataclass

import numpy as np

from ..activation import LEG_COUNT, LEG_LABELS
from ..robot import ACTIVATION_MS
from .simulate import yaw_of

__all__ = ["Track", "track"]


@dataclass(frozen=True, eq=False)
class Track:
    """One walk's samples (``F`` of them, the first at time 0)."""

    times_s: np.ndarray     #: (F,) seconds since the first activation began
    body_cm: np.ndarray     #: (F, 2) body origin x, y in the start frame
    heading_deg: np.ndarray  #: (F,) heading change since the start, unwrapped
    feet_cm: np.ndarray     #: (F, 6, 2) each foot's x, y in the start frame
    contact: np.ndarray     #: (F, 6) whether each foot touches the floor
    every_ms: float         #: the sampling period
    activations: int


def track(physics_robot, activations, every_ms=20.0):
    """The :class:`Track` of one row of ``activations`` played on ``physics_robot`` (a :class:`PhysicsRobot`)."""
    import mujoco

    timestep = physics_robot.robot.physics.timestep_ms
    stride = round(every_ms / timestep)
    if stride < 1 or abs(stride * timestep - every_ms) > 1e-9 or ACTIVATION_MS % every_ms:
        raise ValueError(f"every_ms must be a multiple of the {timestep} ms timestep dividing {ACTIVATION_MS} ms, "
                         f"got {every_ms}")
    model = physics_robot.model
    data = mujoco.MjData(model)
    activations = list(activations)
    controls = np.repeat(physics_robot.controls(activations), physics_robot.steps_per_activation, axis=0)
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS.value
    mujoco.mj_setState(model, data, physics_robot.settled, spec)
    mujoco.mj_forward(model, data)
    feet = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"{label}_foot") for label in LEG_LABELS]
    floor = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "floor")
    body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "body")
    origin = data.xpos[body][:2].copy()
    yaw0 = float(yaw_of(*data.xquat[body]))
    rotation = np.array([[math.cos(yaw0), math.sin(yaw0)], [-math.sin(yaw0), math.cos(yaw0)]])

    def sample():
        touching = np.zeros(LEG_COUNT, dtype=bool)
        for c in data.contact[:data.ncon]:
            for leg, geom in enumerate(feet):
                if {c.geom1, c.geom2} == {geom, floor}:
                    touching[leg] = True
        body_xy = rotation @ (data.xpos[body][:2] - origin) * 100
        feet_xy = (data.geom_xpos[feet][:, :2] - origin) @ rotation.T * 100
        return body_xy, float(yaw_of(*data.xquat[body])) - yaw0, feet_xy, touching

    samples = [sample()]
    for step, control in enumerate(controls, start=1):
        data.ctrl[:] = control
        mujoco.mj_step(model, data)
        if step % stride == 0:
            mujoco.mj_forward(model, data)      # contacts and positions of the state reached
            samples.append(sample())
    body_xy, yaw, feet_xy, touching = (np.array(column) for column in zip(*samples, strict=True))
    return Track(times_s=np.arange(len(samples)) * every_ms / 1000, body_cm=body_xy,
                 heading_deg=np.degrees(np.unwrap(yaw)), feet_cm=feet_xy, contact=touching, every_ms=every_ms,
                 activations=len(activations))

