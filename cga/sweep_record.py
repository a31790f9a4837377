"""A sweep's aggregate files: ``DIR/sweep.json`` (format ``gaitkit-sweep``) and ``DIR/summary.csv``.

Both are rewritten, atomically, each time a run ends, so a killed sweep leaves them as of its last finished
run. ``sweep.json`` records what reproduces every run (the spec's digest and text, each robot's digest, the
seeds, each run's full CGA config and its ``gaitkit evolve`` line, the versions of every package a run's
bytes depend on, on the client and on the workers) and the results; it is sealed with a ``digest``
(:func:`cga.results.sealed`). docs/sweep.md lists the fields.
"""

import csv
import io
from pathlib import Path

from gaitkit.sim.files import write_atomic

from .chromosome import dumps_json
from .results import sealed

__all__ = ["FORMAT", "SUMMARY_HEADER", "VERSION", "measured", "pending", "summary_csv", "sweep_document", "write"]

FORMAT = "gaitkit-sweep"
VERSION = 1
#: What a run's task measures, in summary.csv's order after the grid coordinates.
MEASURES = ("fitness", "distance_cm", "generation", "restarts", "tripod_in_nature", "class", "physics_distance_cm")
SUMMARY_HEADER = ("name", "robot", "profile", "setting", "seed", "status", *MEASURES, "error")


def pending(point):
    """The record of a grid point before its run ends."""
    return {"name": point.name, "robot": point.robot_entry,
            "profile": point.robot.profile if point.robot is not None else point.profile,
            "setting": point.setting, "seed": point.seed, "command": point.evolve_command(), "status": "pending"}


def measured(result):
    """The record fields of a task's result (:func:`cga.sweep.evolve_point`); its time is left out: the
    records say what was found, not how fast."""
    fields = {key: result[key] for key in MEASURES if key in result}
    fields["status"] = result["status"]
    if result["status"] == "resumed":
        fields["resumed_from"] = result["resumed_from"]
    return fields


def _totals(records):
    """Per setting (and overall): runs finished, tripods in nature, mean distance."""
    groups = {}
    for record in records:
        for key in ("all", record["setting"]):
            groups.setdefault(key, []).append(record)
    totals = {}
    for key, group in groups.items():
        finished = [r for r in group if "distance_cm" in r]
        totals[key] = {"runs": len(group), "finished": len(finished),
                       "failed": sum(r["status"] == "failed" for r in group),
                       "tripods_in_nature": sum(r["tripod_in_nature"] for r in finished),
                       "mean_distance_cm": (sum(r["distance_cm"] for r in finished) / len(finished)
                                            if finished else None)}
    return totals


def sweep_document(spec, records, engine):
    """``sweep.json``'s content, sealed."""
    settings = {}
    for point in spec.points:
        settings.setdefault(point.setting, point.config.to_json())
    document = {
        "format": FORMAT, "version": VERSION,
        "spec": {"path": str(spec.path), "sha256": spec.sha256, "content": spec.document},
        "robots": [{"entry": entry, **(identity or {}), **({"error": error} if error else {})}
                   for entry, identity, error in spec.robots],
        "seeds": sorted({point.seed for point in spec.points}),
        "settings": settings,
        "checkpoint_every": spec.checkpoint_every,
        "measure": {"model": True, "tripod_verdicts": True, "physics": spec.physics},
        "engine": engine,
        "totals": _totals(records.values()),
        "runs": list(records.values()),
    }
    return sealed(document)


def summary_csv(records):
    """One row per grid point, in grid order (booleans as true/false, missing values empty)."""
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(SUMMARY_HEADER)
    for record in records.values():
        row = []
        for key in SUMMARY_HEADER:
            value = record.get(key)
            row.append("" if value is None else str(value).lower() if isinstance(value, bool) else value)
        writer.writerow(row)
    return out.getvalue()


def write(directory, spec, records, engine):
    """Write ``DIR/summary.csv`` and then ``DIR/sweep.json`` (the record of the two), each atomically."""
    directory = Path(directory)
    write_atomic(directory / "summary.csv", summary_csv(records))
    write_atomic(directory / "sweep.json", dumps_json(sweep_document(spec, records, engine)))
