"""The walk as MuJoCo renders it: offscreen frames of the physics stand-in, seen by a camera that follows it.

Offscreen rendering needs an OpenGL backend without a display: EGL (``MUJOCO_GL=egl``, the default chosen
here) or OSMesa (``MUJOCO_GL=osmesa``), from the system's Mesa libraries, and PyOpenGL. MuJoCo reads
``MUJOCO_GL`` when it first loads its rendering module, so :func:`prefer_offscreen` must run before anything
imports ``mujoco``'s renderer. :func:`render_walk` raises :class:`RenderUnavailable` with the reason where it
cannot render; callers then draw the top view instead (:mod:`gaitkit.render.track`).

Only the copy of the model used for drawing is recoloured (floor, belly, feet) and lit more brightly; the
physics is the reference and is not touched: the frames are the states :meth:`PhysicsRobot.run` steps through.
"""

import os

from ..activation import LEG_COUNT, LEG_LABELS

__all__ = ["RenderUnavailable", "prefer_offscreen", "render_walk"]

#: Per-leg foot colours (RGBA), the order of matplotlib's tab10 as the top view uses.
_FOOT_RGBA = ((0.12, 0.47, 0.71, 1), (1.0, 0.5, 0.05, 1), (0.17, 0.63, 0.17, 1), (0.84, 0.15, 0.16, 1),
              (0.58, 0.4, 0.74, 1), (0.55, 0.34, 0.29, 1))


class RenderUnavailable(RuntimeError):
    """MuJoCo cannot render offscreen here; the message says why (no backend, no PyOpenGL, no GL driver)."""


def prefer_offscreen():
    """On a machine without a display, choose EGL for MuJoCo's rendering unless ``MUJOCO_GL`` already names a
    backend. MuJoCo picks its backend when ``mujoco`` is first imported, so a program that renders calls this
    first (``gaitkit physics --animate`` does; gaitkit's modules import mujoco only inside their functions). It
    is not called on import: the environment variable would pass to every child process. With a display,
    MuJoCo's default (GLFW) renders offscreen too."""
    if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        os.environ.setdefault("MUJOCO_GL", "egl")


def render_walk(physics_robot, activations, width=480, height=360, every_ms=100):
    """RGB frames (``numpy`` arrays, height x width x 3) of one row of ``activations`` played from the settled
    start posture: the first at time 0, then one every ``every_ms``."""
    import mujoco

    model = physics_robot.model
    stride = round(every_ms / physics_robot.robot.physics.timestep_ms)
    if stride < 1:
        raise ValueError(f"every_ms must be at least the {physics_robot.robot.physics.timestep_ms} ms timestep, "
                         f"got {every_ms}")
    try:
        renderer = mujoco.Renderer(_drawn(physics_robot.xml), height, width)
    except Exception as exc:        # an ImportError, a missing GL library, an EGL error: all mean "cannot here"
        raise RenderUnavailable(f"MuJoCo cannot render offscreen (MUJOCO_GL={os.environ.get('MUJOCO_GL', '')!r}): "
                                f"{type(exc).__name__}: {exc}") from None
    data = mujoco.MjData(model)
    mujoco.mj_setState(model, data, physics_robot.settled, mujoco.mjtState.mjSTATE_FULLPHYSICS.value)
    mujoco.mj_forward(model, data)
    camera = mujoco.MjvCamera()
    camera.type = mujoco.mjtCamera.mjCAMERA_TRACKING
    camera.trackbodyid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "body")
    camera.distance, camera.elevation, camera.azimuth = 0.5, -30.0, 135.0
    frames = []
    with renderer:
        def snap():
            renderer.update_scene(data, camera=camera)
            frames.append(renderer.render().copy())

        snap()
        import numpy as np

        controls = np.repeat(physics_robot.controls(list(activations)), physics_robot.steps_per_activation, axis=0)
        for step, control in enumerate(controls, start=1):
            data.ctrl[:] = control
            mujoco.mj_step(model, data)
            if step % stride == 0:
                snap()
    return frames


def _drawn(xml):
    """The stand-in's model as drawn: a checkered floor (so that a camera following the body shows it move), a
    blue belly, each foot its leg's colour, brighter light. Only assets and colours differ from the physics
    model, so the physics model's states draw on it as they are."""
    import mujoco

    assets = ('<asset><texture name="gaitkit_grid" type="2d" builtin="checker" width="256" height="256" '
              'rgb1="0.82 0.84 0.87" rgb2="0.7 0.72 0.76"/><material name="gaitkit_grid" texture="gaitkit_grid" '
              'texrepeat="40 40"/></asset>')
    head, rest = xml.split(">", 1)
    floor = '<geom name="floor" '
    drawn_xml = head + ">" + assets + rest.replace(floor, floor + 'material="gaitkit_grid" ', 1)
    drawn = mujoco.MjModel.from_xml_string(drawn_xml)
    ids = {name: mujoco.mj_name2id(drawn, mujoco.mjtObj.mjOBJ_GEOM, name)
           for name in ("belly", *(f"{label}_foot" for label in LEG_LABELS))}
    drawn.geom_rgba[ids["belly"]] = (0.25, 0.4, 0.7, 1)
    for leg in range(LEG_COUNT):
        drawn.geom_rgba[ids[f"{LEG_LABELS[leg]}_foot"]] = _FOOT_RGBA[leg]
    drawn.vis.headlight.ambient[:] = 0.4
    drawn.vis.headlight.diffuse[:] = 0.6
    return drawn
