"""``gaitkit physics``: one gait on the MuJoCo stand-in for the actual robot."""

import json

import click

from ..options import activations_option, gait_argument, json_option, load_robot_option, robot_option

__all__ = ["command", "versions"]


def versions():
    """The versions that determine a physics result, for output files."""
    from importlib.metadata import version

    import mujoco

    from .. import __version__

    return {"gaitkit": __version__, "mujoco": mujoco.__version__, "mujoco-core": version("mujoco-core")}


@click.command("physics")
@gait_argument
@robot_option
@activations_option(300)
@json_option
@click.option("--path", "path_png", type=click.Path(dir_okay=False), default=None,
              help="Also draw the top view of the body's path and the feet's footprints to this PNG (or .svg).")
@click.option("--animate", "animate_gif", type=click.Path(dir_okay=False), default=None,
              help="Also write a GIF of the walk, one frame per activation, in real time.")
@click.option("--view", type=click.Choice(["auto", "3d", "top"]), default="auto", show_default=True,
              help="The animation's view: MuJoCo's rendering (3d; needs EGL or OSMesa and PyOpenGL), the top "
                   "view, or 3d where it can render and the top view elsewhere (auto).")
def command(gait, robot_path, activations, as_json, path_png, animate_gif, view):
    """Run GAIT in physics (MuJoCo, generated from the robot TOML) and print how far it walked.

    Distance is along the heading after settling, lateral drift positive to the robot's left, heading
    change positive counter-clockwise; the model's distance is printed alongside.
    """
    import dataclasses

    from gaitkit.sim.batch import expand, total_movement
    from gaitkit.sim.files import check_writable
    from gaitkit.sim.model import subunits_to_cm
    from gaitkit.sim.physics.simulate import UPRIGHT_TILT_DEG, simulate

    from ..gaits import load_gait

    if animate_gif and view != "top":
        from gaitkit.sim.physics.render import prefer_offscreen

        prefer_offscreen()          # before mujoco is first imported: it reads MUJOCO_GL then
    robot = load_robot_option(robot_path)
    sequence = load_gait(gait)
    for target in filter(None, (path_png, animate_gif)):
        check_writable(target)
    from ..progress import Progress

    progress = Progress("physics", activations, unit="activation", score=None, after=2.0)
    result = simulate(robot, [sequence], activations, progress=lambda done, total: progress(done))[0]
    if path_png or animate_gif:
        _draw(robot, sequence, activations, gait, path_png, animate_gif, view, stderr=as_json)
    model_cm = subunits_to_cm(int(total_movement(robot, expand([sequence], activations))[0]))
    if as_json:
        report = {
            "gait": str(gait),
            "sequence": [f"0x{a:03X}" if a >= 0 else a for a in sequence.marked()],
            "robot": {"name": robot.name, "source": robot.source, "sha256": robot.digest},
            "physics_parameters": dataclasses.asdict(robot.physics),
            "versions": versions(),
            "activations": activations,
            **result.as_dict(),
            "upright_tilt_deg": UPRIGHT_TILT_DEG,
            "model_distance_cm": model_cm,
        }
        click.echo(json.dumps(report, indent=2))
        return
    click.echo(f"robot: {robot.name} ({robot.source}), {activations} activations in physics")
    click.echo(f"distance:       {result.distance_cm:9.2f} cm along the initial heading (model: {model_cm:.2f} cm)")
    click.echo(f"lateral drift:  {result.lateral_cm:9.2f} cm (positive: to the left)")
    click.echo(f"heading change: {result.heading_deg:9.2f} deg (positive: turned left)")
    click.echo(f"walked:         {result.walked_cm:9.2f} cm along its own (turning) heading")
    click.echo(f"upright:        {'yes' if result.upright else 'NO'} (largest tilt {result.max_tilt_deg:.1f} deg)")


def _draw(robot, sequence, activations, gait, path_png, animate_gif, view, stderr=False):
    """The top-view chart and the animation of the walk (sim.physics.track and .render, gaitkit.render.track)."""
    from pathlib import Path

    from gaitkit.sim.files import write_atomic
    from gaitkit.sim.physics.simulate import PhysicsRobot
    from gaitkit.sim.physics.track import track

    from ..render.track import track_animation, track_chart

    physics_robot = PhysicsRobot(robot, nthread=1)
    played = sequence.activations(activations)
    walked = track(physics_robot, played)
    title = f"{Path(gait).name} in physics ({robot.name})"
    if path_png:
        fmt = "svg" if str(path_png).lower().endswith(".svg") else "png"
        write_atomic(path_png, track_chart(walked, title, fmt))
        click.echo(f"wrote {path_png}", err=stderr)      # stdout may be --json's document
    if animate_gif:
        gif, how = None, "seen from above"
        if view != "top":
            from gaitkit.sim.errors import ToolchainError
            from gaitkit.sim.physics.render import RenderUnavailable, render_walk

            from ..render.track import frames_gif

            try:
                gif, how = frames_gif(render_walk(physics_robot, played)), "rendered by MuJoCo"
            except RenderUnavailable as exc:
                if view == "3d":
                    raise ToolchainError(f"{exc}; install libegl1 (or libosmesa6 and MUJOCO_GL=osmesa) and "
                                         "pyopengl, or use --view top") from None
                click.echo(f"gaitkit: {exc}; drawing the top view instead", err=True)
        if gif is None:
            gif = track_animation(walked, title)
        write_atomic(animate_gif, gif)
        click.echo(f"wrote {animate_gif} ({how})", err=stderr)
