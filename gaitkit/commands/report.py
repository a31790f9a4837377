"""``gaitkit report``: one self-contained HTML page (plus the PNGs) for an evolve or experiment output."""

from pathlib import Path

import click

__all__ = ["build_report", "command", "resolve_robot"]

#: Recorded and recomputed distances may differ by rounding in the recording; more than this is reported.
DISTANCE_SLACK_CM = 0.01


def resolve_robot(record, recorded_in, robot_path):
    """The robot a run was evolved on: ``--robot`` if given, else the bundled robot or the recorded source file
    whose sha256 matches the record. Returns (robot, note or None)."""
    from gaitkit.sim.errors import InputError
    from gaitkit.sim.robot import default_robot, load_robot

    if robot_path is not None:
        robot = load_robot(robot_path)
        if robot.digest != record["sha256"]:
            return robot, (f"analysed on {robot_path} (sha256 {robot.digest[:12]}), not on the recorded robot "
                           f"{record['name']!r} (sha256 {record['sha256'][:12]})")
        return robot, None
    default = default_robot()
    if default.digest == record["sha256"]:
        return default, None
    for candidate in (Path(record["source"]), Path(recorded_in).parent / record["source"]):
        if candidate.is_file():
            robot = load_robot(candidate)
            if robot.digest == record["sha256"]:
                return robot, None
    raise InputError(recorded_in, "robot.sha256", f"no robot file with this digest found for {record['name']!r} "
                                                  f"({record['source']}); pass --robot FILE")


def _runs(output):
    from ..runs import Experiment

    if isinstance(output, Experiment):
        return [(f"population-{i}", run) for i, run in enumerate(output.runs, start=1)]
    return [("run", output)]


def build_report(output, robot, note, version, physics=True):
    """(file name -> PNG bytes, HTML text, warning lines) of the report for an :class:`~gaitkit.runs.Experiment` or
    :class:`~gaitkit.runs.EvolveRun`, the gaits analysed on ``robot``; with ``physics``, the best gait is also
    walked in physics and drawn from above."""
    from gaitkit.sim.activation import LEG_LABELS
    from gaitkit.sim.model import subunits_to_cm

    from ..render import html, verdicts
    from ..render.plots import anytime_chart, fitness_chart, gait_chart, generations_chart, scatter_chart
    from ..runs import Experiment
    from .show import steady_analysis

    runs = _runs(output)
    experiment = isinstance(output, Experiment)
    images = {}
    images["fitness.png"] = fitness_chart([(label, run.stats["generation"], run.stats["best_fitness"],
                                            run.stats["mean_fitness"]) for label, run in runs])
    if experiment:
        snapshots = list(output.snapshots)
        mean = [output.mean_distance_cm[g] for g in snapshots]
        physics = None if output.physics_distance_cm is None else [output.physics_distance_cm[g] for g in snapshots]
    else:
        snapshots = sorted(output.snapshots)
        mean = [output.snapshots[g].distance_cm for g in snapshots]
        physics = None
    per_run = [(label, [run.snapshots[g].distance_cm if g in run.snapshots else None for g in snapshots])
               for label, run in runs]
    if snapshots:
        images["figure4.png"] = generations_chart(snapshots, mean, per_run, physics)

    blocks = [html.paragraph(f"Output directory: {output.path}"),
              html.paragraph(f"Robot: {robot.name} ({robot.source}, sha256 {robot.digest}); "
                             f"report by gaitkit {version}.")]
    summary_at = len(blocks)        # the pipeline's summary goes here once the physics walk is known
    if note:
        blocks.append(html.paragraph(note, "warning"))
    rows, gait_blocks, warnings = [], [], []
    recorded = output.populations if experiment else [None]
    for (label, run), entry in zip(runs, recorded, strict=True):
        analysis = steady_analysis(robot, run.best.sequence, run.best.path)
        title = verdicts.chart_title(label, analysis)
        name = f"gait-{label}.png"
        images[name] = gait_chart(analysis, title)
        gait_blocks += [html.heading(f"{label}: best gait (generation {run.best.generation})", 3),
                        html.image(images[name], title), *_gait_tables(analysis)]
        if abs(analysis.distance_cm - run.best.distance_cm) > DISTANCE_SLACK_CM:
            warnings.append(f"{label}: recorded distance {run.best.distance_cm:.2f} cm, the model gives "
                            f"{analysis.distance_cm:.2f} cm on this robot")
        # Recorded verdicts are checked against the same verdict recomputed, never one against the other.
        if entry is not None and entry["tripod"] != analysis.tripod_in_nature:
            warnings.append(f"{label}: recorded {verdicts.IN_NATURE} {verdicts.yes_no(entry['tripod'])}, the model "
                            f"gives {verdicts.yes_no(analysis.tripod_in_nature)}")
        if entry is not None and entry.get("class", analysis.classification) != analysis.classification:
            warnings.append(f"{label}: recorded {verdicts.GAIT_CLASS} {entry['class']}, the model gives "
                            f"{analysis.classification}")
        margin = "-" if analysis.min_margin_mm is None else round(analysis.min_margin_mm, 1)
        stride = "-" if analysis.stride_period is None else f"{analysis.stride_period:g}"
        rows.append([label, run.best.seed, run.best.generation, round(subunits_to_cm(run.best.fitness), 2),
                     round(run.best.distance_cm, 2),
                     round(analysis.distance_cm, 2), verdicts.yes_no(analysis.tripod_in_nature),
                     analysis.classification, stride,
                     *(round(d, 2) for d in analysis.duty), analysis.min_legs_in_stance, margin])

    blocks.append(html.heading("Summary"))
    blocks.append(html.table(["run", "seed", "generation", "fitness (cm in 100 activations)",
                              "distance cm (recorded)", "distance cm (model)",
                              verdicts.IN_NATURE, verdicts.GAIT_CLASS, "stride", *(f"duty {x}" for x in LEG_LABELS),
                              "min stance", "min margin mm"], rows))
    blocks.append(html.paragraph(verdicts.LEGEND))
    blocks += [html.paragraph(w, "warning") for w in warnings]
    blocks.append(html.heading("Fitness over generations"))
    blocks.append(html.image(images["fitness.png"], "best and mean fitness per population"))
    blocks.append(html.heading("Distance at the snapshot generations (Figure 4)"))
    if snapshots:
        blocks.append(html.image(images["figure4.png"], "distance in 300 activations at the snapshot generations"))
        header = ["generation", "mean cm", *(label for label, _ in per_run)] + (["physics cm"] if physics else [])
        table_rows = []
        for i, generation in enumerate(snapshots):
            cells = [generation, round(mean[i], 2), *("-" if v[i] is None else round(v[i], 2) for _, v in per_run)]
            table_rows.append(cells + ([round(physics[i], 2)] if physics else []))
        blocks.append(html.table(header, table_rows))
        if physics is None:
            blocks.append(html.paragraph("No physics distances recorded: gaitkit physics-compare DIR (or experiment "
                                         "--physics) walks the snapshot gaits in physics."))
    else:
        blocks.append(html.paragraph("No snapshots recorded."))
    pairs = [(label, result.distance_cm, result.physics_distance_cm) for label, run in runs
             for result in {run.best.generation: run.best, **run.snapshots}.values()
             if result.physics_distance_cm is not None]
    if pairs:
        correlation = _correlation([m for _, m, _ in pairs], [p for _, _, p in pairs])
        images["figure5.png"] = scatter_chart(pairs, correlation)
        blocks.append(html.heading("Model vs physics (Figure 5)"))
        blocks.append(html.image(images["figure5.png"], "model against physics distance"))
        blocks.append(html.paragraph(f"{len(pairs)} gaits with a recorded physics distance; correlation "
                                     + ("undefined" if correlation is None else f"{correlation:.3f}") + "."))
    for label, run in runs:
        if run.best.anytime is not None:
            blocks += _anytime_blocks(label, run.best.anytime, images, anytime_chart)
    walked = None
    if physics:
        path_blocks, walked = _physics_path(robot, runs, images)
        blocks += path_blocks
    blocks[summary_at:summary_at] = _pipeline_summary(output, robot, runs, walked)
    blocks.append(html.heading("Best gaits"))
    blocks += gait_blocks
    kind = "experiment" if experiment else "evolve run"
    return images, html.page(f"gaitkit report: {kind} in {output.path}", blocks), warnings


def _anytime_blocks(label, record, images, chart):
    """The anytime-learning section of a run: the model's error over the run and every tested gait."""
    from ..render import html

    rounds = record["rounds"]
    truth = record.get("truth", {})
    blocks = [html.heading(f"Anytime learning ({label})"),
              html.paragraph(f"True robot: {truth.get('kind', '?')} {truth.get('source', '')}; a test every "
                             f"{record.get('every')} generations, up to {record.get('tests')} gaits each, "
                             f"{record.get('walks')} walks in all. The refitted model is "
                             f"{record.get('fitted_robot_file')}; it changed {len(record.get('fitted_changes', []))} "
                             "of the rates.")]
    walked = [w for r in rounds for w in r["walks"]]
    if walked:
        farthest = max(walked, key=lambda w: w["measured"][0])
        blocks.append(html.paragraph(f"Farthest on the true robot: {farthest['label']}, "
                                     f"{farthest['measured'][0]:.1f} cm (best-walked.json); the best gait below is "
                                     "the refitted model's champion."))
    if any(r["walks"] for r in rounds):
        name = f"anytime-{label}.png"
        images[name] = chart(rounds, activations=record.get("activations", 100))
        blocks.append(html.image(images[name], "the model's error per test, and each tested gait"))

    def cell(value):
        return "-" if value is None else round(value, 2)

    rows = [[r["generation"], len(r["walks"]), cell(r["model_error_cm"]), cell(r["refit_error_cm"]),
             cell(r["best_true_cm"])] for r in rounds]
    blocks.append(html.table(["generation", "gaits walked", "model error cm (before refit)",
                              "model error cm (after)", "farthest on the true robot cm"], rows))
    walks = [[r["generation"], w["label"], " ".join(f"0x{a:03X}" if a >= 0 else str(a) for a in w["sequence"]),
              cell(w["measured"][0]), cell(w["predicted"][0])] for r in rounds for w in r["walks"]]
    if walks:
        blocks.append(html.heading("Every tested gait", 3))
        blocks.append(html.table(["generation", "gait", "activations",
                                  f"true robot cm ({record.get('activations', 100)} activations)",
                                  "model cm, before the refit"], walks))
    return blocks


def _physics_path(robot, runs, images):
    """The best gait of the fittest run walked in physics for 300 activations: its top view (path.png)."""
    from gaitkit.sim.model import DISTANCE_ACTIVATIONS
    from gaitkit.sim.physics.simulate import PhysicsRobot
    from gaitkit.sim.physics.track import track

    from ..render import html
    from ..render.track import track_chart

    label, run = _fittest(runs)
    walked = track(PhysicsRobot(robot, nthread=1), run.best.sequence.activations(DISTANCE_ACTIVATIONS))
    images["path.png"] = track_chart(walked, f"{label}: best gait in physics")
    x, y = walked.body_cm[-1]
    return [html.heading("The best gait in physics, from above"),
            html.image(images["path.png"], "top view of the body's path and the feet's footprints in physics"),
            html.paragraph(f"{label}'s best gait, {DISTANCE_ACTIVATIONS} activations in the MuJoCo stand-in: "
                           f"{x:.1f} cm along the starting heading (the model: {run.best.distance_cm:.1f} cm), "
                           f"{y:+.1f} cm to the left, turned {walked.heading_deg[-1]:+.1f} degrees. Footprints "
                           "are where each foot stood; arrows mark the heading every 10 activations.")], walked


def _pipeline_summary(output, robot, runs, walked):
    """The summary at the top: the best gait from the model to the board, as far as the pipeline went.

    Besides the run itself it reads, in the output directory and its parent (the layout ``make run`` writes),
    ``verify.json`` (``gaitkit verify -o``) and every ``bitstream-*/report.json`` (``gaitkit build``)."""
    import hashlib
    import os

    from gaitkit.gait_compiler import compile_sequence
    from gaitkit.sim.model import subunits_to_cm

    from ..render import html, verdicts
    from .show import steady_analysis

    label, run = _fittest(runs)
    best = run.best
    analysis = steady_analysis(robot, best.sequence, best.path)
    image = compile_sequence(best.sequence, source=str(best.path))
    gait_sha = hashlib.sha256(best.path.read_bytes()).hexdigest()
    words = ", ".join(f"0x{a:03X}" if a >= 0 else str(a) for a in best.sequence.marked())
    rows = [["robot", f"{robot.name} ({robot.source})"],
            ["best gait", f"{label}, generation {best.generation}: [{words}]"],
            ["model", f"fitness {subunits_to_cm(best.fitness):.2f} cm in 100 activations; distance "
                      f"{best.distance_cm:.2f} cm in 300"],
            ["verdicts", verdicts.both(analysis.tripod_in_nature, analysis.classification)],
            ["ROM image", f"{image.used} words of {image.depth} ({len(best.sequence.tail)} tail, "
                          f"{len(best.sequence.cycle)} cycle activations)"]]
    if walked is None:
        rows.append(["physics", "not walked (--no-physics)"])
    else:
        x, y = walked.body_cm[-1]
        rows.append(["physics", f"{x:.2f} cm along the heading in 300 activations, {y:+.2f} cm to the left, "
                                f"turned {walked.heading_deg[-1]:+.1f} deg"])
    folders = [output.path, output.path.parent]
    verified = next((f / "verify.json" for f in folders if (f / "verify.json").is_file()), None)
    if verified is not None:
        def verify_row(record):
            same = "" if record.get("gait_sha256") == gait_sha else " (NOT this run's best gait)"
            if record.get("match") is not True:
                return f"{verified}: does not record a passed verification (match: {record.get('match')!r})"
            return (f"{int(record['frames'])} frames x 12 servos equal the model at "
                    f"{float(record['clock_hz']) / 1e6:g} MHz in CXXRTL ({verified}){same}")
        rows.append(["HDL at full rate", _described(verified, verify_row)])
    else:
        rows.append(["HDL at full rate", "not verified here (gaitkit verify GAIT -o DIR/verify.json)"])
    reports = sorted({p for f in folders for p in f.glob("bitstream-*/report.json")})
    for path in reports:
        def build_row(record):
            r = record["resources"]
            same = "" if record.get("gait", {}).get("sha256") == gait_sha else " (NOT this run's best gait)"
            return (f"{record['board_title']}: {int(r['logic_cells'])} of {int(r['logic_cells_available'])} logic "
                    f"cells, {int(r['block_rams'])} block RAMs, Fmax {float(r['fmax_mhz']):.1f} MHz for the "
                    f"{float(r['clock_mhz']):g} MHz clock{same}")
        rows.append(["bitstream", _described(path, build_row)])
    if not reports:
        rows.append(["bitstream", "not built here (gaitkit build GAIT --board icestick -o DIR/bitstream-icestick)"])
    blocks = [html.heading("The pipeline at a glance"), html.table(["step", "result"], rows)]
    animation = next((f / "walk.gif" for f in folders if (f / "walk.gif").is_file()), None)
    if animation is not None:
        # Linked, not embedded: a walk's GIF is a megabyte or more. The report sits in DIR/report/.
        blocks.append(html.link(os.path.relpath(animation, output.path / "report"), "the walk, animated (GIF)",
                                "In physics, seen from above: "))
    return blocks


def _gait_tables(analysis):
    """A gait's metrics as tables (its stance diagram is the chart above them): the cycle, stride, stance,
    margin, distance and both verdicts with the class's evidence; then duty and phase per leg."""
    from gaitkit.sim.activation import LEG_COUNT, LEG_LABELS

    from ..render import html, verdicts

    a = analysis
    stride = (f"{a.stride_period:g} activations ({a.strides} per cycle)" if a.strides else
              "none (no leg changes between stance and swing)")
    if a.min_margin_mm is None:
        margin = "undefined (the body lies on its belly throughout)"
    else:
        margin = (f"min {a.min_margin_mm:.1f} mm at activation {a.min_margin_at} of the cycle "
                  f"({'inside' if a.min_margin_mm >= 0 else 'OUTSIDE'} the support polygon); belly down in "
                  f"{a.belly_down} activation(s)")
    rows = [["steady-state cycle", f"activations {a.start}..{a.start + a.period - 1} of the played sequence "
                                   f"({a.period}, periodic after {a.settle_cycles} repetition(s))"],
            ["stride period", stride], ["fewest legs in stance", a.min_legs_in_stance],
            ["static stability margin", margin],
            ["distance", f"{a.distance_cm:.2f} cm in 300 activations ({a.cycle_distance_cm:.2f} cm per cycle)"],
            [verdicts.IN_NATURE, verdicts.yes_no(a.tripod_in_nature)],
            [verdicts.GAIT_CLASS, "; ".join([a.classification, *a.evidence])]]
    legs = [[f"{leg} {LEG_LABELS[leg]}", round(a.duty[leg], 2), "-" if a.phase[leg] is None else round(a.phase[leg], 2)]
            for leg in range(LEG_COUNT)]
    return [html.table(["metric", "value"], rows), html.table(["leg", "duty", "phase (of leg 0's)"], legs)]


def _fittest(runs):
    """The (label, run) whose best gait is fittest: the run the summary and the physics walk show."""
    return max(runs, key=lambda entry: entry[1].best.fitness)


def _described(path, describe):
    """``describe(record)`` of the JSON file at ``path``, or what is wrong with the file: a record another tool
    wrote is shown, never trusted to be well-formed."""
    import json

    try:
        return describe(json.loads(path.read_text(encoding="utf-8")))
    except (OSError, ValueError, KeyError, TypeError, AttributeError, ArithmeticError, RecursionError) as exc:
        return f"{path}: unreadable ({type(exc).__name__}: {exc})"


def _correlation(xs, ys):
    """Pearson's r, or None when either side does not vary."""
    import numpy as np

    if len(xs) < 2 or np.std(xs) == 0 or np.std(ys) == 0:
        return None
    return float(np.corrcoef(xs, ys)[0, 1])


@click.command("report")
@click.argument("directory", type=click.Path(file_okay=True))
@click.option("--robot", "robot_path", type=click.Path(dir_okay=False), default=None,
              show_default="the recorded robot, found by its sha256", help="Analyse on this robot TOML.")
@click.option("-o", "--out", "out_dir", type=click.Path(file_okay=False), default=None,
              show_default="DIRECTORY/report", help="Where to write report.html and the PNGs.")
@click.option("--trust-unsealed", is_flag=True,
              help="Accept results of an older gaitkit, which carry no digest (their numbers are then taken on "
                   "trust).")
@click.option("--no-physics", "no_physics", is_flag=True,
              help="Leave out the best gait's walk in physics (its top view; about a second).")
def command(directory, robot_path, out_dir, trust_unsealed, no_physics):
    """Write DIRECTORY/report/report.html (self-contained, images embedded) and its PNGs for an evolve,
    experiment or sweep output directory, and print the page's path."""
    from gaitkit.sim.files import write_atomic

    from .. import __version__
    from ..runs import Experiment, load_output

    if (Path(directory) / "sweep.json").is_file():       # a gaitkit sweep directory
        from ..sweep_report import write_sweep_report

        click.echo(str(write_sweep_report(Path(directory), out_dir, __version__)))
        return
    output = load_output(directory, trust_unsealed)
    record_file = output.path / ("experiment.json" if isinstance(output, Experiment) else "best.json")
    record = output.robot if isinstance(output, Experiment) else output.best.robot
    robot, note = resolve_robot(record, record_file, robot_path)
    anytime = None if isinstance(output, Experiment) else output.best.anytime
    if anytime is not None and robot_path is None and isinstance(anytime.get("model_robot"), dict):
        from gaitkit.sim.robot import parse_robot

        # An anytime-learning run's best gait was scored on the refitted model in force at its end.
        robot = parse_robot(anytime["model_robot"], f"{record_file}: anytime.model_robot")
        note = f"analysed on the model the run ended on (refitted by anytime learning from {record['source']})"
    images, page, warnings = build_report(output, robot, note, __version__, physics=not no_physics)
    target = Path(out_dir) if out_dir else output.path / "report"
    for name, data in images.items():
        write_atomic(target / name, data)
    write_atomic(target / "report.html", page)  # last: a report.html on disk means a complete report
    for line in ([note] if note else []) + warnings:
        click.echo(f"warning: {line}", err=True)
    click.echo(str(target / "report.html"))
