"""``gaitkit report DIR`` for a sweep directory (``gaitkit sweep``): ``DIR/sweep.json`` read and checked, then
one page of the tripod rate per setting, the distance distributions, the physics agreement and every run."""

import math

from gaitkit.sim.errors import InputError, shown

from .gaits import read_json
from .render.verdicts import yes_no
from .runs import check_sealed

__all__ = ["FORMAT", "build_sweep_report", "load_sweep", "write_sweep_report"]

FORMAT = "gaitkit-sweep"
#: The grid coordinates a group of runs can be told apart by, in the order their labels show them.
_COORDINATES = ("robot", "profile", "setting")


def _number(record, key, file, field):
    value = record.get(key)
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise InputError(file, f"{field}.{key}", f"must be a number, got {shown(value)}")
    return value


def load_sweep(directory):
    """The checked ``sweep.json`` of ``directory`` (a dict, its ``runs`` validated field by field)."""
    file = directory / "sweep.json"
    data = read_json(file)
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        got = data.get("format") if isinstance(data, dict) else data
        raise InputError(file, "format", f"expected {FORMAT!r}, got {shown(got)}")
    check_sealed(data, file, (0, 1))         # version 0 never existed: every sweep.json is sealed
    runs = data.get("runs")
    if not isinstance(runs, list):
        raise InputError(file, "runs", "must be a list")
    for index, record in enumerate(runs):
        field = f"runs[{index}]"
        if not isinstance(record, dict):
            raise InputError(file, field, "expected an object")
        for key in ("name", "status", "robot", "setting"):
            if not isinstance(record.get(key), str):
                raise InputError(file, f"{field}.{key}", f"must be a string, got {shown(record.get(key))}")
        if "distance_cm" in record:
            _number(record, "distance_cm", file, field)
            if not isinstance(record.get("tripod_in_nature"), bool):
                raise InputError(file, f"{field}.tripod_in_nature", "must be true or false")
        if "physics_distance_cm" in record:
            _number(record, "physics_distance_cm", file, field)
    return data


def _label(record, varying):
    return " / ".join(str(record.get(key)) for key in varying) or "all"


def build_sweep_report(directory, data, version):
    """(file name -> PNG bytes, HTML text) of the sweep's report page."""
    from gaitkit.sim.physics.compare import pearson

    from .render import html, verdicts
    from .render.plots import scatter_chart
    from .render.sweep_plots import distance_chart, tripod_chart

    runs = data["runs"]
    # Group by the coordinates that vary (the setting at least): a group is one cell of the grid over seeds.
    varying = [key for key in _COORDINATES if len({r.get(key) for r in runs}) > 1] or ["setting"]
    groups = {}
    for record in runs:
        groups.setdefault(_label(record, varying), []).append(record)
    images, rows = {}, []
    for label, group in groups.items():
        finished = [r for r in group if "distance_cm" in r]
        distances = [r["distance_cm"] for r in finished]
        tripods = sum(r["tripod_in_nature"] for r in finished)
        rows.append([label, len(group), len(finished), len(group) - len(finished),
                     f"{tripods}/{len(finished)}" if finished else "-",
                     *((round(sum(distances) / len(distances), 2), round(min(distances), 2),
                        round(max(distances), 2)) if distances else ("-", "-", "-"))])
    finished_groups = [(label, [r for r in group if "distance_cm" in r]) for label, group in groups.items()]
    images["tripod-rate.png"] = tripod_chart([(label, sum(r["tripod_in_nature"] for r in f), len(f))
                                              for label, f in finished_groups])
    images["distances.png"] = distance_chart([(label, [r["distance_cm"] for r in f]) for label, f in finished_groups])
    engine = data.get("engine", {})
    spec = data.get("spec", {})
    blocks = [html.paragraph(f"Sweep directory: {directory}; spec {spec.get('path')} (sha256 {spec.get('sha256')})"),
              html.paragraph(f"{len(runs)} runs on {engine.get('workers')} worker(s) of {engine.get('scheduler')}; "
                             f"versions {engine.get('versions')}; report by gaitkit {version}."),
              html.heading("Per setting"),
              html.table([" / ".join(varying), "runs", "finished", "failed", verdicts.IN_NATURE, "mean cm", "min cm",
                          "max cm"], rows),
              html.image(images["tripod-rate.png"], "tripod rate per setting"),
              html.image(images["distances.png"], "distance distributions per setting")]
    pairs = [(_label(r, varying), r["distance_cm"], r["physics_distance_cm"]) for r in runs
             if "physics_distance_cm" in r]
    blocks.append(html.heading("Model vs physics"))
    if pairs:
        r = pearson([m for _, m, _ in pairs], [p for _, _, p in pairs])
        correlation = None if math.isnan(r) else r
        images["physics.png"] = scatter_chart(pairs, correlation)
        blocks += [html.image(images["physics.png"], "model against physics distance of each run's best gait"),
                   html.paragraph(f"{len(pairs)} best gaits played in physics; Pearson r "
                                  + ("undefined (one side does not vary)" if correlation is None
                                     else f"{correlation:.3f}") + ".")]
    else:
        blocks.append(html.paragraph("Not measured (the spec's [measure] physics = true plays each best gait in "
                                     "physics)."))
    failed = [r for r in runs if r["status"] == "failed"]
    if failed:
        blocks += [html.heading("Failed runs"), html.table(["run", "error"], [[r["name"], r.get("error", "")]
                                                                              for r in failed])]
    blocks.append(html.heading("Every run"))
    columns = ("name", "robot", "profile", "setting", "seed", "status", "fitness", "distance_cm", "restarts",
               "tripod_in_nature", "class", "physics_distance_cm")
    blocks.append(html.table(list(columns), [[_cell(r.get(key)) for key in columns] for r in runs]))
    blocks.append(html.paragraph(verdicts.LEGEND))
    return images, html.page(f"gaitkit report: sweep {directory.name}", blocks)


def _cell(value):
    if value is None:
        return "-"
    if isinstance(value, bool):
        return yes_no(value)
    if isinstance(value, float):
        return round(value, 2)
    return value


def write_sweep_report(directory, out_dir=None, version=""):
    """Write the report of the sweep in ``directory`` (into ``out_dir``, default ``DIRECTORY/report``) and
    return the page's path; report.html is written last, so one on disk is a complete report."""
    from pathlib import Path

    from gaitkit.sim.files import write_atomic

    images, page = build_sweep_report(directory, load_sweep(directory), version)
    target = Path(out_dir) if out_dir else directory / "report"
    for name, data in images.items():
        write_atomic(target / name, data)
    write_atomic(target / "report.html", page)
    return target / "report.html"
