"""``gaitkit physics-compare``: the paper's model-versus-robot comparison on an experiment directory.

An experiment directory (``gaitkit experiment paper --out DIR``) holds ``DIR/population-K/snapshots/
gen-NNNNNN.json``, each with the population's best gait at that generation under ``"expanded"`` and its model
distance under ``"distance_cm"``, and ``DIR/experiment.json``. Every snapshot gait is also played in physics;
the physics distances and the Pearson correlation go to ``DIR/physics.json``.
"""

import json
import re
from pathlib import Path

import click

from ..options import load_robot_option, model_option, robot_option

__all__ = ["Snapshot", "command", "compare_snapshots", "echo_report", "load_snapshots", "physics_report",
           "physics_side", "write_figures"]

_POPULATION = re.compile(r"population-(\d+)$")
_GENERATION = re.compile(r"gen-(\d+)\.json$")
#: Snapshot distances may be rounded to 0.01 cm.
_ROUNDING_CM = 0.006


class Snapshot:
    """One population's best gait at one generation, as the experiment wrote it."""

    def __init__(self, path, population, generation, sequence, model_cm):
        self.path, self.population, self.generation = path, population, generation
        self.sequence, self.model_cm = sequence, model_cm


def load_snapshots(directory):
    """Every snapshot under ``directory``, ordered by population then generation."""
    from gaitkit.sim.errors import InputError
    from gaitkit.sim.sequence import ActivationSequence

    from ..gaits import read_json

    directory = Path(directory)
    if not directory.is_dir():
        raise InputError(directory, None, "not an experiment directory")
    snapshots = []
    for population_dir in sorted(directory.iterdir()):
        match = _POPULATION.match(population_dir.name)
        if not match or not population_dir.is_dir():
            continue
        for path in sorted((population_dir / "snapshots").glob("gen-*.json")):
            generation = _GENERATION.search(path.name)
            if not generation:
                continue
            data = read_json(path)
            if not isinstance(data, dict) or "expanded" not in data:
                raise InputError(path, "expanded", "missing field")
            sequence = ActivationSequence.from_marked(data["expanded"], str(path), "expanded")
            model_cm = data.get("distance_cm")
            if isinstance(model_cm, bool) or not isinstance(model_cm, int | float):
                raise InputError(path, "distance_cm", f"must be a number, got {model_cm!r}")
            snapshots.append(Snapshot(path, int(match.group(1)), int(generation.group(1)), sequence, float(model_cm)))
    if not snapshots:
        raise InputError(directory, None, "no population-K/snapshots/gen-NNNNNN.json files")
    return snapshots


def compare_snapshots(robot, snapshots, nthread=None, progress=None):
    """Run every snapshot in physics; checks that the model distances are this robot's."""
    from gaitkit.sim.errors import InputError
    from gaitkit.sim.physics.compare import model_distances_cm, run_comparison

    sequences = [s.sequence for s in snapshots]
    for snapshot, model_cm in zip(snapshots, model_distances_cm(robot, sequences), strict=True):
        if abs(snapshot.model_cm - model_cm) > _ROUNDING_CM:
            raise InputError(snapshot.path, "distance_cm",
                             f"{snapshot.model_cm} is not the model's {model_cm} on {robot.source} (another robot?)")
    return run_comparison(robot, sequences, nthread=nthread, progress=progress)


def _figure4_rows(snapshots, comparison):
    """Per generation: the mean model and physics distance over the populations (the paper's Figure 4)."""
    by_generation = {}
    for snapshot, physics_cm in zip(snapshots, comparison.physics_cm, strict=True):
        by_generation.setdefault(snapshot.generation, []).append((snapshot.model_cm, physics_cm))
    rows = []
    for generation in sorted(by_generation):
        pairs = by_generation[generation]
        rows.append({"generation": generation, "populations": len(pairs),
                     "model_cm": sum(p[0] for p in pairs) / len(pairs),
                     "physics_cm": sum(p[1] for p in pairs) / len(pairs)})
    return rows


def physics_report(robot, snapshots, comparison, versions):
    """The JSON-ready physics side of an experiment."""
    import dataclasses
    import math

    correlation = comparison.correlation if math.isfinite(comparison.correlation) else None
    return {
        "robot": {"name": robot.name, "source": robot.source, "sha256": robot.digest},
        "physics_parameters": dataclasses.asdict(robot.physics),
        "versions": versions,
        "activations": comparison.activations,
        "correlation": correlation,  # null when either side is constant
        "figure4": _figure4_rows(snapshots, comparison),
        "snapshots": [{"population": s.population, "generation": s.generation, "model_distance_cm": s.model_cm,
                       "physics_distance_cm": r.distance_cm, **{f"physics_{k}": v for k, v in r.as_dict().items()
                                                                if k != "distance_cm"}}
                      for s, r in zip(snapshots, comparison.results, strict=True)],
    }


def echo_report(report):
    """Figure 4 as a table, then the correlation (Figure 5's number)."""
    click.echo(f"{'generation':>10}  {'populations':>11}  {'model cm':>9}  {'physics cm':>10}")
    for row in report["figure4"]:
        click.echo(f"{row['generation']:>10}  {row['populations']:>11}  {row['model_cm']:>9.1f}  "
                   f"{row['physics_cm']:>10.1f}")
    r = report["correlation"]
    shown = "undefined (one side is constant)" if r is None else f"{r:.3f}"
    click.echo(f"correlation (Pearson r, model vs physics over {len(report['snapshots'])} gaits): {shown}"
               "  (the paper: 0.86)")


def write_figures(report, directory):
    """``figure-4-physics.svg`` (both curves over the generations) and ``figure-5.svg`` (the scatter)."""
    import io

    import matplotlib

    matplotlib.use("Agg")
    from matplotlib import pyplot as plt

    from gaitkit.sim.files import write_atomic

    rows = report["figure4"]
    snapshots = report["snapshots"]
    written = []
    for name, draw in (("figure-4-physics.svg", _draw_figure4), ("figure-5.svg", _draw_figure5)):
        figure, axes = plt.subplots(figsize=(6, 4.5))
        draw(axes, rows, snapshots, report)
        figure.tight_layout()
        buffer = io.StringIO()
        figure.savefig(buffer, format="svg", metadata={"Date": None})
        plt.close(figure)
        path = Path(directory) / name
        write_atomic(path, buffer.getvalue())
        written.append(path)
    return written


def _draw_figure4(axes, rows, snapshots, report):
    generations = [row["generation"] for row in rows]
    axes.plot(generations, [row["model_cm"] for row in rows], "o-", label="model")
    axes.plot(generations, [row["physics_cm"] for row in rows], "s--", label="physics (the robot's stand-in)")
    axes.set_xlabel("generations completed")
    axes.set_ylabel(f"cm moved in {report['activations']} activations")
    axes.set_title("Average performance of the populations (Figure 4)")
    axes.legend()
    axes.grid(alpha=0.3)


def _draw_figure5(axes, rows, snapshots, report):
    axes.scatter([s["model_distance_cm"] for s in snapshots], [s["physics_distance_cm"] for s in snapshots], s=14)
    axes.set_xlabel("model distance (cm)")
    axes.set_ylabel("physics distance (cm)")
    r = report["correlation"]
    axes.set_title(f"Model vs physics (Figure 5), r = {'undefined' if r is None else f'{r:.3f}'}")
    axes.grid(alpha=0.3)


def physics_side(robot, directory):
    """The whole physics side of an experiment directory: its report (JSON-ready) and the figures' paths."""
    from gaitkit.sim.model import DISTANCE_ACTIVATIONS

    from ..progress import Progress
    from .physics import versions

    snapshots = load_snapshots(directory)
    distinct = len({s.sequence for s in snapshots})
    progress = Progress(f"physics ({distinct} gaits)", DISTANCE_ACTIVATIONS, unit="activation", score=None, after=2.0)
    comparison = compare_snapshots(robot, snapshots, progress=lambda done, total: progress(done))
    report = physics_report(robot, snapshots, comparison, versions())
    return report, write_figures(report, directory)


@click.command("physics-compare")
@click.argument("directory", type=click.Path(file_okay=False), required=False)
@robot_option
@model_option
@click.option("--families", "families", default=None,
              help="Instead of an experiment: the held-out gait families (docs/physics.md), comma-separated, or "
                   "'all'.")
@click.option("--seed", type=click.IntRange(min=0, max=2**32 - 1), default=0, show_default=True,
              help="With --families: the families' seed (below 1000 held out; 1000 and above the tuning set).")
@click.option("--count", type=click.IntRange(min=1, max=10_000), default=12, show_default=True,
              help="With --families: gaits per family.")
@click.option("--robots", default="nominal", show_default=True,
              help="With --families: comma-separated robot variants of --robot (docs/physics.md).")
@click.option("-o", "--out", "out", type=click.Path(dir_okay=False), default=None,
              help="With --families: write the report and every gait's results to this JSON file.")
def command(directory, robot_path, model, families, seed, count, robots, out):
    """Play every snapshot gait of the experiment in DIRECTORY in physics and correlate with the model, or
    with --families the held-out gait families, and report per family.

    With DIRECTORY: writes DIRECTORY/physics.json, figure-4-physics.svg and figure-5.svg; prints the
    per-generation means (the paper's Figure 4) and the correlation (its Figure 5). These gaits are in-sample:
    the model was tuned on converged tripods like them.

    With --families: prints, per robot variant and family, Pearson r and Spearman rho of model against
    physics, the mean error and the physics' mean heading change, labelled held-out (SEED below 1000) or
    in-sample (the tuning seeds).
    """
    from gaitkit.sim.errors import InputError
    from gaitkit.sim.files import write_atomic

    robot = load_robot_option(robot_path, model)
    if families is not None:
        if directory is not None:
            raise InputError(None, "--families", "give either DIRECTORY or --families, not both")
        _families(robot, families, seed, count, robots, out)
        return
    if directory is None:
        raise InputError(None, "DIRECTORY", "missing: give an experiment directory, or --families")
    report, figures = physics_side(robot, directory)
    write_atomic(Path(directory) / "physics.json", json.dumps(report, indent=2) + "\n")
    echo_report(report)
    click.echo("set: the experiment's own snapshot gaits (in-sample; `--families` reports held-out ones)")
    click.echo("wrote " + ", ".join(str(p) for p in [Path(directory) / "physics.json", *figures]))


def _names(text, known, option):
    from gaitkit.sim.errors import InputError

    names = list(known) if text.strip() == "all" else [n.strip() for n in text.split(",") if n.strip()]
    for name in names:
        if name not in known:
            raise InputError(None, option, f"must name some of {', '.join(known)} (or all), got {name!r}")
    if not names:
        raise InputError(None, option, f"must name some of {', '.join(known)} (or all), got {text!r}")
    return names


def _cell(value, width):
    """A correlation, or "-" where it is undefined (a side constant, or fewer than two gaits)."""
    return f"{value:{width}.3f}" if value is not None else "-".rjust(width)


def _families(robot, families, seed, count, robots, out):
    """``physics-compare --families``: :func:`sim.physics.heldout.validate`, printed and optionally written."""
    from gaitkit.sim.files import write_atomic
    from gaitkit.sim.physics.families import FAMILIES, ROBOT_VARIANTS
    from gaitkit.sim.physics.heldout import validate

    family_names = _names(families, FAMILIES, "--families")
    robot_names = _names(robots, ROBOT_VARIANTS, "--robots")
    report = validate(robot, seed, count, robot_names, family_names)
    click.echo(f"robot: {robot.name} ({robot.source}), {robot.profile} model; seed {seed}: {report['set']} "
               f"(models are tuned on seeds {report['tuning_seed']} and above); {count} gaits per family, "
               f"{report['activations']} activations")
    for name in robot_names:
        click.echo(f"\nrobot variant {name}: {ROBOT_VARIANTS[name]}")
        click.echo(f"{'family':<12} {'n':>4} {'pearson':>8} {'spearman':>8} {'|err| cm':>9} {'|heading|':>9}"
                   f" {'model cm':>9} {'physics cm':>10}")
        summaries = report["summary"][name]
        for family, s in [*summaries["families"].items(), ("pooled", summaries["pooled"])]:
            click.echo(f"{family:<12} {s['n']:>4} {_cell(s['pearson'], 8)} {_cell(s['spearman'], 8)} "
                       f"{s['mean_abs_error_cm']:9.1f} {s['mean_abs_heading_deg']:9.1f} "
                       f"{s['mean_model_cm']:9.1f} {s['mean_physics_cm']:10.1f}")
    if out is not None:
        from .. import __version__

        report["gaitkit_version"] = __version__
        write_atomic(out, json.dumps(report, indent=1) + "\n")
        click.echo(f"wrote {out}")
