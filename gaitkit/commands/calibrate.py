"""``gaitkit calibrate``: fit the model's parameters to walks measured on the robot, and write the fitted robot.

The walks come from a measurements CSV (a tape measure on the real robot; docs/calibration.md) or, with
``--physics-robot``, from the physics stand-in of another robot file that plays the true robot the model does
not know; then gaitkit chooses its own probe gaits (:mod:`sim.probes`). Either way some walks are held out of
the fit and the prediction error on them is printed before and after, apart from the error on the fitted walks.
"""

import dataclasses
import json
import time
from pathlib import Path

import click

from ..options import MAX_SEED, load_robot_option, robot_option

__all__ = ["command", "walk_labelled"]

#: Probes walked by default: more than the 24 rates, so that the design can separate them.
DEFAULT_PROBES = 32
#: Held-out gaits per validation family walked by default (--physics-robot).
DEFAULT_HELD_OUT = 6
#: The held-out gaits' family seed (a held-out seed in the model's convention: docs/physics.md).
HELD_OUT_SEED = 0


@click.command("calibrate")
@robot_option
@click.option("--measurements", "measurements", type=click.Path(dir_okay=False), default=None,
              help="CSV of walks measured on the robot: gait, activations, distance_cm[, lateral_cm, heading_deg].")
@click.option("--physics-robot", "physics_robot", type=click.Path(dir_okay=False), default=None,
              help="Robot TOML whose physics stand-in plays the true robot; gaitkit chooses the probe walks.")
@click.option("-o", "--out", "out", type=click.Path(dir_okay=False), required=True,
              help="The fitted robot TOML to write.")
@click.option("--fit", "kind", type=click.Choice(["rates", "rates+body"]), default="rates", show_default=True,
              help="What to fit: the 24 per-leg rates, or also the body's centre of mass, contact tolerance, "
                   "balance margin and tipped share (docs/calibration.md compares them).")
@click.option("--seed", type=click.IntRange(min=0, max=MAX_SEED), default=0, show_default=True,
              help="Seed of the fit (CMA-ES) and of the held-out rows of a measurements file.")
@click.option("--evaluations", type=click.IntRange(min=1, max=1_000_000), default=3000, show_default=True,
              help="Candidate robots CMA-ES may try.")
@click.option("--probes", type=click.IntRange(min=1, max=1000), default=DEFAULT_PROBES, show_default=True,
              help="With --physics-robot: probe walks to fit to.")
@click.option("--held-out", "held_out", type=click.IntRange(min=0, max=1000), default=None,
              show_default=f"{DEFAULT_HELD_OUT} per family, or a quarter of the rows",
              help="Walks held out of the fit: with --physics-robot, per validation family; with --measurements, "
                   "rows.")
@click.option("--activations", type=click.IntRange(min=1, max=10_000), default=100, show_default=True,
              help="With --physics-robot: activations per walk.")
@click.option("--report", "report_path", type=click.Path(dir_okay=False), default=None,
              help="Also write every walk, prediction and fitted value as JSON to this file.")
def command(robot_path, measurements, physics_robot, out, kind, seed, evaluations, probes, held_out, activations,
            report_path):
    """Fit the model to measured walks and write the fitted robot as a new robot TOML.

    The fitted file carries a comment block naming the model it started from, where the walks came from, the
    seed and the errors; the prediction errors before and after are printed for the fitted walks and, apart,
    for walks held out of the fit.
    """
    import numpy as np

    from gaitkit.sim import calibration
    from gaitkit.sim.files import check_writable, write_atomic
    from gaitkit.sim.robot_writer import robot_toml

    if (measurements is None) == (physics_robot is None):
        raise click.UsageError("give exactly one of --measurements and --physics-robot")
    robot = load_robot_option(robot_path)
    for path in filter(None, (out, report_path)):
        check_writable(path)
    rng = np.random.default_rng([seed, 15])
    started = time.monotonic()
    if physics_robot is not None:
        fitted_walks, held_walks, truth = _physics_walks(robot, physics_robot, probes, held_out, activations)
    else:
        fitted_walks, held_walks, truth = _measured_walks(measurements, held_out, rng)
    walked = time.monotonic() - started
    from ..progress import Progress

    progress = Progress("calibrate", evaluations, unit="evaluation", score="loss")
    result = calibration.fit(robot, fitted_walks, rng, kind=kind, evaluations=evaluations,
                             progress=lambda done, total, best: progress(done, f"{best:.1f} cm^2"))
    summaries = {name: (calibration.summarise(robot, walks), calibration.summarise(result.robot, walks))
                 for name, walks in (("fitted", fitted_walks), ("held_out", held_walks)) if walks}
    _echo(robot, truth, result, summaries, fitted_walks, held_walks, walked, time.monotonic() - started - walked)
    comments = _comments(robot, truth, result, summaries, seed)
    fitted = dataclasses.replace(result.robot, name=f"{robot.name} [calibrated]")
    text = robot_toml(fitted, comments)
    if report_path is not None:
        write_atomic(report_path, json.dumps(_report(robot, truth, result, summaries, fitted_walks, held_walks, seed),
                                             indent=2) + "\n")
    try:
        write_atomic(out, text)
    except BaseException:
        if report_path is not None:      # both outputs or neither
            Path(report_path).unlink(missing_ok=True)
        raise
    click.echo(f"wrote {out}")


def walk_labelled(walker, labelled, activations, what):
    """``walker.walk`` with a line saying what is being walked and how long it took."""
    started = time.monotonic()
    walks = walker.walk(labelled, activations)
    click.echo(f"walked {len(walks)} {what} ({activations} activations each) in {time.monotonic() - started:.1f} s")
    return walks


def _physics_walks(robot, physics_robot, probes, held_out, activations):
    from gaitkit.sim.physics.families import FAMILIES, generate
    from gaitkit.sim.physics.walker import PhysicsWalker
    from gaitkit.sim.probes import PROBE_SEED, probe_gaits
    from gaitkit.sim.robot import load_robot

    true_robot = load_robot(physics_robot)
    walker = PhysicsWalker(true_robot)
    chosen = probe_gaits(robot, probes, activations)
    per_family = DEFAULT_HELD_OUT if held_out is None else held_out
    held = [(f"{family} #{k}", s) for family in FAMILIES for k, s in enumerate(generate(family, HELD_OUT_SEED,
                                                                                       per_family))]
    fitted_walks = walk_labelled(walker, chosen, activations, f"probes (family seed {PROBE_SEED}) in physics")
    held_walks = walk_labelled(walker, held, activations, f"held-out gaits (family seed {HELD_OUT_SEED})") \
        if held else []
    truth = {"kind": "physics", "robot": str(physics_robot), "sha256": true_robot.digest, "name": true_robot.name,
             "probe_seed": PROBE_SEED, "held_out_seed": HELD_OUT_SEED, "activations": activations}
    return fitted_walks, held_walks, truth


def _measured_walks(path, held_out, rng):
    import hashlib

    from gaitkit.sim.errors import InputError
    from gaitkit.sim.measurements import read_measurements

    from ..gaits import load_gait

    walks = read_measurements(path, load_gait)
    count = len(walks) // 4 if held_out is None else held_out
    if count >= len(walks):
        raise InputError("--held-out", None, f"must leave at least one of the {len(walks)} walks to fit, got {count}")
    held = set(rng.choice(len(walks), size=count, replace=False).tolist()) if count else set()
    truth = {"kind": "measurements", "file": str(path), "sha256": hashlib.sha256(Path(path).read_bytes()).hexdigest(),
             "held_out_rows": sorted(held)}
    click.echo(f"read {len(walks)} walks from {path}; {count} held out of the fit")
    return ([w for i, w in enumerate(walks) if i not in held], [w for i, w in enumerate(walks) if i in held], truth)


def _truth_line(truth):
    if truth["kind"] == "physics":
        return f"walks in the physics of {truth['robot']} ({truth['name']}, sha256 {truth['sha256'][:12]})"
    return f"walks measured in {truth['file']} (sha256 {truth['sha256'][:12]})"


_ROWS = (("distance", "mean_abs_distance_cm", "cm"), ("lateral", "mean_abs_lateral_cm", "cm"),
         ("heading", "mean_abs_heading_deg", "deg"))


def _cell(value):
    return f"{value:8.2f}" if value is not None else f"{'-':>8}"


def _echo(robot, truth, result, summaries, fitted_walks, held_walks, walked_s, fit_s):
    click.echo(f"model: {robot.source} ({robot.name}); truth: {_truth_line(truth)}")
    kind = "rates" if all(n.startswith("legs[") for n in result.space.names) else "rates and body"
    click.echo(f"fit: {len(result.space.names)} parameters ({kind}), CMA-ES seed {result.seed}, "
               f"{result.evaluations} distinct robots in {fit_s:.1f} s "
               f"(walks {walked_s:.1f} s); loss {result.loss_start:.1f} -> {result.loss:.1f} cm^2")
    header = "mean |model - measured|"
    columns = [f"{name.replace('_', '-')} ({len(fitted_walks if name == 'fitted' else held_walks)})"
               for name in summaries]
    click.echo(f"{header:<26}" + "".join(f"{c:>20}" for c in columns))
    click.echo(f"{'':<26}" + "".join(f"{'before':>10}{'after':>10}" for _ in columns))
    for label, key, unit in _ROWS:
        cells = "".join(f"  {_cell(before[key])}{_cell(after[key])}" for before, after in summaries.values())
        click.echo(f"{label + ' (' + unit + ')':<26}{cells}")
    if "held_out" not in summaries:
        click.echo("no walks held out: the errors above are in-sample only")
    changed = [(n, a, b) for n, a, b in result.changes() if a != b]
    click.echo(f"changed {len(changed)} of {len(result.space.names)} parameters:"
               + ("" if changed else " none"))
    for name, before, after in changed:
        share = f" ({(after - before) / before * 100:+.0f} %)" if before else ""
        click.echo(f"  {_pretty(name):<28} {before:>6} -> {after:<6}{share}")


def _pretty(name):
    from gaitkit.sim.activation import LEG_LABELS

    if name.startswith("legs["):
        leg = int(name[5:name.index("]")])
        return f"{LEG_LABELS[leg]} {name[name.index('.') + 1:]}"
    return name


def _comments(robot, truth, result, summaries, seed):
    from gaitkit import __version__

    lines = [f"Fitted by gaitkit {__version__} calibrate (docs/calibration.md); do not edit the numbers by hand.",
             f"Model started from: {robot.source} ({robot.name}, sha256 {robot.digest[:12]})",
             f"Truth: {_truth_line(truth)}",
             f"Fit: {len(result.space.names)} parameters, seed {seed} (CMA-ES {result.seed}), "
             f"{result.evaluations} robots, loss {result.loss_start:.1f} -> {result.loss:.1f} cm^2"]
    for name, (before, after) in summaries.items():
        lines.append(f"{name.replace('_', '-')} walks ({before['walks']}): mean |distance error| "
                     f"{before['mean_abs_distance_cm']:.2f} -> {after['mean_abs_distance_cm']:.2f} cm")
    return lines + [""]


def _report(robot, truth, result, summaries, fitted_walks, held_walks, seed):
    from gaitkit import __version__
    from gaitkit.sim.calibration import predict

    def walks_json(walks):
        before, after = predict(robot, walks), predict(result.robot, walks)
        return [{"label": w.label, "sequence": [f"0x{a:03X}" if a >= 0 else a for a in w.sequence.marked()],
                 "activations": w.activations, "measured": list(w.measured()),
                 "model_before": before[i].tolist(), "model_after": after[i].tolist()}
                for i, w in enumerate(walks)]

    return {"format": "gaitkit-calibration", "version": 1, "gaitkit": __version__, "seed": seed,
            "cma_seed": result.seed, "model": {"source": robot.source, "sha256": robot.digest},
            "truth": truth, "parameters": [{"name": n, "start": a, "fitted": b} for n, a, b in result.changes()],
            "loss_start": result.loss_start, "loss": result.loss, "evaluations": result.evaluations,
            "summaries": {k: {"before": b, "after": a} for k, (b, a) in summaries.items()},
            "fitted_walks": walks_json(fitted_walks), "held_out_walks": walks_json(held_walks)}
