"""Reading the output directories of ``gaitkit evolve`` and ``gaitkit experiment``, validated field by field.

An evolve directory holds ``best.json`` (format ``gaitkit-evolve-result``), ``snapshots/gen-NNNNNN.json`` in the
same format, and ``stats.csv``. An experiment directory holds ``experiment.json`` (format ``gaitkit-experiment``)
and one evolve directory per population, ``population-1/`` ... ``docs/analysis.md`` lists the fields read.
"""

import csv
import hashlib
import io
import math
import re
from dataclasses import dataclass, replace
from pathlib import Path

from gaitkit.sim.analysis import CLASSES
from gaitkit.sim.errors import InputError, shown
from gaitkit.sim.files import content_digest, read_bytes
from gaitkit.sim.sequence import ActivationSequence

from .gaits import read_json

__all__ = [
    "EVOLVE_FORMAT", "EXPERIMENT_FORMAT", "STATS_HEADER", "EvolveRun", "Experiment", "Result", "check_sealed",
    "load_output",
]

EVOLVE_FORMAT = "gaitkit-evolve-result"
EXPERIMENT_FORMAT = "gaitkit-experiment"
# Written out rather than read from cga.results, whose import (numba) would slow every command's start;
# tests/gaitkit/test_report.py checks they agree. Directories from before restarts lack the last column.
STATS_HEADER = ("generation", "best_fitness", "mean_fitness", "min_fitness", "best_distance_cm", "restarts")
#: An anytime-learning run's columns (cga.results.ANYTIME_COLUMNS): empty at generations without a round.
ANYTIME_COLUMNS = ("true_walks", "model_error_cm", "refit_error_cm", "best_true_cm")
_STATS_HEADERS = (STATS_HEADER, STATS_HEADER[:-1], STATS_HEADER + ANYTIME_COLUMNS)
#: Generation and restart counts beyond this are not a real run's (and would not fit the model's integers).
_MAX_COUNT = 10 ** 9
_SNAPSHOT_NAME = re.compile(r"gen-(\d+)\.json")


def check_sealed(data, file, versions, unsealed=False):
    """Refuse a result document whose version is not in ``versions`` (the first one without a digest, the
    others sealed with one) or whose content does not match its ``digest`` (cga.results). A file of the first
    version cannot be checked (any file can claim that version), so it is refused unless ``unsealed``."""
    version = data.get("version")
    if type(version) is not int or version not in versions:        # not True, not 1.0
        expected = " or ".join(str(v) for v in versions)
        raise InputError(file, "version", f"unsupported version, expected {expected}, got {shown(version)}")
    if version == versions[0]:
        if not unsealed:
            raise InputError(file, "version", f"{version} has no digest, so its numbers cannot be checked; pass "
                                              "--trust-unsealed if you trust the file")
        return
    if not isinstance(data.get("digest"), str):
        raise InputError(file, "digest", f"missing: a version {version} result is sealed with one")
    try:
        recomputed = content_digest(data)
    except ValueError:              # NaN or Infinity: never written by gaitkit
        raise InputError(file, "digest", "does not match the content: it holds NaN or Infinity") from None
    if data["digest"] != recomputed:
        raise InputError(file, "digest", "does not match the content: the file was edited or damaged")


@dataclass(frozen=True)
class Result:
    """One ``best.json`` or snapshot: a gait the CGA found and what it recorded about it."""

    path: Path
    sequence: ActivationSequence
    fitness: int
    distance_cm: float
    generation: int
    seed: int
    robot: dict         #: {"name", "source", "sha256"} of the robot it was evolved on
    physics_distance_cm: float = None  #: the physics stand-in's distance, when recorded (optional key)
    stats_sha256: str = None    #: best.json's record of stats.csv (since version 2)
    anytime: dict = None        #: an anytime-learning run's record (cga.results.anytime_record), if any


@dataclass(frozen=True)
class EvolveRun:
    """One population's evolution: the best gait, the snapshot gaits and the per-generation statistics."""

    path: Path
    best: Result
    snapshots: dict     #: generation -> :class:`Result`
    stats: dict         #: column of ``stats.csv`` -> list of values, in generation order


@dataclass(frozen=True)
class Experiment:
    """Several populations evolved on one robot, with the distances at the snapshot generations."""

    path: Path
    snapshots: tuple            #: snapshot generations
    mean_distance_cm: dict      #: generation -> mean over the populations (as recorded)
    physics_distance_cm: dict   #: generation -> mean physics distance, or None when not recorded
    populations: tuple          #: dicts as recorded: seed, final_distance_cm, tripod (the in-nature verdict),
                                #: and since restarts class (the gait class) and restarts
    runs: tuple                 #: :class:`EvolveRun` per population
    robot: dict


def load_output(path, unsealed=False):
    """An :class:`Experiment` from an experiment directory, or an :class:`EvolveRun` from an evolve directory
    (also ``make run``'s output folder, whose evolve run is ``evolve/``)."""
    path = Path(path)
    if not path.exists():
        raise InputError(path, None, "no such directory")
    if not path.is_dir():
        raise InputError(path, None, "not a directory (expected an evolve or experiment output directory)")
    if (path / "experiment.json").is_file():
        return _load_experiment(path, unsealed)
    if (path / "best.json").is_file():
        return load_evolve(path, unsealed)
    if (path / "evolve" / "best.json").is_file():
        return load_evolve(path / "evolve", unsealed)
    raise InputError(path, None, "not an evolve or experiment output directory: no best.json or experiment.json")


def load_evolve(path, unsealed=False):
    """An :class:`EvolveRun` from an evolve directory."""
    path = Path(path)
    best = _load_result(path / "best.json", unsealed)
    snapshots = {}
    folder = path / "snapshots"
    if folder.is_dir():
        for file in sorted(folder.iterdir()):
            match = _SNAPSHOT_NAME.fullmatch(file.name)
            if match:
                result = _load_result(file, unsealed)
                if result.generation != int(match.group(1)):
                    raise InputError(file, "generation", f"does not match the file name, got {result.generation}")
                snapshots[result.generation] = result
    stats = _load_stats(path / "stats.csv")
    if best.stats_sha256 is not None:
        written = "sha256:" + hashlib.sha256(read_bytes(path / "stats.csv")).hexdigest()
        if written != best.stats_sha256:
            raise InputError(path / "stats.csv", None, f"does not match the digest {path / 'best.json'} records "
                                                       "for it: the file was edited or damaged")
    return EvolveRun(path, best, snapshots, stats)


def _load_result(file, unsealed=False):
    data = read_json(file)
    if not isinstance(data, dict):
        raise InputError(file, None, "expected a JSON object")
    if data.get("format") != EVOLVE_FORMAT:
        raise InputError(file, "format", f"expected {EVOLVE_FORMAT!r}, got {shown(data.get('format'))}")
    if "expanded" not in data:
        raise InputError(file, "expanded", "missing field")
    sequence = ActivationSequence.from_marked(data["expanded"], str(file), "expanded")
    physics = _number(data, "physics_distance_cm", file) if "physics_distance_cm" in data else None
    stats_sha256 = data.get("stats_sha256")
    if stats_sha256 is not None and not isinstance(stats_sha256, str):
        raise InputError(file, "stats_sha256", f"must be a string, got {stats_sha256!r}")
    anytime = _anytime(data.get("anytime"), file)
    result = Result(file, sequence, _integer(data, "fitness", file), _number(data, "distance_cm", file),
                    _integer(data, "generation", file), _integer(data, "seed", file), _robot(data, file), physics,
                    stats_sha256, anytime)
    check_sealed(data, file, (1, 2), unsealed)      # last: a malformed field is named as such first
    return result


def _anytime(record, file):
    """An anytime-learning record (``cga.results.anytime_record``; a snapshot's names only ``model_robot``),
    checked as far as readers use it; None for none."""
    if record is None:
        return None
    if not isinstance(record, dict) or not isinstance(record.get("model_robot"), dict):
        raise InputError(file, "anytime", "must be an object with a model_robot table")
    rounds = record.get("rounds", [])
    if not isinstance(rounds, list):
        raise InputError(file, "anytime.rounds", "must be a list")
    for k, r in enumerate(rounds):
        field = f"anytime.rounds[{k}]"
        if not isinstance(r, dict) or not _is_int(r.get("generation")) or not isinstance(r.get("walks"), list):
            raise InputError(file, field, "must be an object with an integer generation and a list of walks")
        for name in ("model_error_cm", "refit_error_cm", "best_true_cm"):
            if r.get(name) is not None and not _is_finite(r[name]):
                raise InputError(file, f"{field}.{name}", f"must be a number, got {shown(r[name])}")
        for j, w in enumerate(r["walks"]):
            where = f"{field}.walks[{j}]"
            if not isinstance(w, dict) or not isinstance(w.get("label"), str):
                raise InputError(file, where, "must be an object with a label")
            ActivationSequence.from_marked(w.get("sequence"), str(file), f"{where}.sequence")
            for name in ("measured", "predicted"):
                values = w.get(name)
                if not (isinstance(values, list) and len(values) == 3 and _is_finite(values[0])
                        and all(v is None or _is_finite(v) for v in values[1:])):
                    raise InputError(file, f"{where}.{name}", "must be a list of 3 numbers (drift, turn: or null)")
    return record


def _is_finite(value):
    return not isinstance(value, bool) and isinstance(value, (int, float)) and math.isfinite(value)


def _load_stats(file):
    try:
        rows = list(csv.reader(io.StringIO(read_bytes(file).decode("utf-8"), newline="")))
    except (UnicodeDecodeError, csv.Error) as exc:
        raise InputError(file, None, f"not CSV text: {shown(str(exc))}") from None
    if not rows or tuple(rows[0]) not in _STATS_HEADERS:
        raise InputError(file, "header", f"expected {','.join(STATS_HEADER)}, got {','.join(rows[0]) if rows else ''}")
    header = tuple(rows[0])
    columns = {name: [] for name in header}
    for number, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            raise InputError(file, f"line {number}", f"expected {len(header)} values, got {len(row)}")
        for name, text in zip(header, row, strict=True):
            if name in ANYTIME_COLUMNS and text == "":
                columns[name].append(None)
                continue
            try:
                value = int(text) if name in ("generation", "restarts", "true_walks") else float(text)
            except ValueError:
                raise InputError(file, f"line {number}: {name}", f"not a number: {shown(text)}") from None
            if isinstance(value, int) and not 0 <= value <= _MAX_COUNT:
                raise InputError(file, f"line {number}: {name}", f"must lie in 0..{_MAX_COUNT}, got {shown(value)}")
            if not math.isfinite(value):
                raise InputError(file, f"line {number}: {name}", f"not a finite number: {shown(text)}")
            columns[name].append(value)
    if not columns["generation"]:
        raise InputError(file, None, "no generations recorded")
    if columns["generation"] != sorted(set(columns["generation"])):
        raise InputError(file, "generation", "generations must increase")
    return columns


def _load_experiment(path, unsealed=False):
    file = path / "experiment.json"
    data = read_json(file)
    if not isinstance(data, dict):
        raise InputError(file, None, "expected a JSON object")
    if data.get("format") != EXPERIMENT_FORMAT:
        raise InputError(file, "format", f"expected {EXPERIMENT_FORMAT!r}, got {shown(data.get('format'))}")
    snapshots = data.get("snapshots")
    if not isinstance(snapshots, list) or not snapshots or not all(_is_int(g) and g >= 0 for g in snapshots):
        raise InputError(file, "snapshots", "must be a non-empty list of generation numbers")
    mean = _per_snapshot(data, "mean_distance_cm", snapshots, file, required=True)
    physics = _per_snapshot(data, "physics_distance_cm", snapshots, file, required=False)
    by_snapshot = {}
    if physics is None and "physics" in data:      # `experiment --physics` / `physics-compare` write this
        physics, by_snapshot = _physics_side(data["physics"], snapshots, file)
    populations = data.get("populations")
    if not isinstance(populations, list) or not populations:
        raise InputError(file, "populations", "must be a non-empty list")
    for index, entry in enumerate(populations):
        field = f"populations[{index}]"
        if not isinstance(entry, dict):
            raise InputError(file, field, "expected an object")
        _integer(entry, "seed", file, field)
        _number(entry, "final_distance_cm", file, field)
        if not isinstance(entry.get("tripod"), bool):
            raise InputError(file, f"{field}.tripod", f"must be true or false, got {shown(entry.get('tripod'))}")
        if "class" in entry and entry["class"] not in CLASSES:
            raise InputError(file, f"{field}.class",
                             f"must be one of {', '.join(CLASSES)}, got {shown(entry['class'])}")
    runs = []
    for index in range(1, len(populations) + 1):
        folder = path / f"population-{index}"
        if not (folder / "best.json").is_file():
            raise InputError(folder, None, "missing population directory (no best.json)")
        run = load_evolve(folder, unsealed)
        if by_snapshot:
            run = _with_physics(run, index, by_snapshot)
        runs.append(run)
    check_sealed(data, file, (1, 2), unsealed)
    return Experiment(path, tuple(snapshots), mean, physics, tuple(populations), tuple(runs), _robot(data, file))


def _physics_side(side, snapshots, file):
    """From an experiment's ``physics`` object: generation -> mean physics distance (its ``figure4``), and
    (population, generation) -> the snapshot's physics distance (its ``snapshots``)."""
    if not isinstance(side, dict):
        raise InputError(file, "physics", "must be an object")
    rows, entries = side.get("figure4"), side.get("snapshots")
    if not isinstance(rows, list) or not all(isinstance(r, dict) for r in rows):
        raise InputError(file, "physics.figure4", "must be a list of objects")
    if not isinstance(entries, list) or not all(isinstance(e, dict) for e in entries):
        raise InputError(file, "physics.snapshots", "must be a list of objects")
    mean = {}
    for index, row in enumerate(rows):
        field = f"physics.figure4[{index}]"
        mean[_integer(row, "generation", file, field)] = float(_number(row, "physics_cm", file, field))
    missing = [g for g in snapshots if g not in mean]
    if missing:
        raise InputError(file, "physics.figure4", f"has no row for snapshot generation {missing[0]}")
    by_snapshot = {}
    for index, entry in enumerate(entries):
        field = f"physics.snapshots[{index}]"
        key = (_integer(entry, "population", file, field), _integer(entry, "generation", file, field))
        by_snapshot[key] = float(_number(entry, "physics_distance_cm", file, field))
    return {g: mean[g] for g in snapshots}, by_snapshot


def _with_physics(run, population, by_snapshot):
    """``run`` (population ``population``, counted from 1) with each snapshot's (and so the best's, when it is
    one) physics distance from the experiment's record."""
    def given(result):
        physics = by_snapshot.get((population, result.generation))
        return result if physics is None or result.physics_distance_cm is not None else \
            replace(result, physics_distance_cm=physics)

    return replace(run, best=given(run.best), snapshots={g: given(r) for g, r in run.snapshots.items()})


def _per_snapshot(data, key, snapshots, file, required):
    if key not in data:
        if required:
            raise InputError(file, key, "missing field")
        return None
    table = data[key]
    if not isinstance(table, dict):
        raise InputError(file, key, "must be an object keyed by generation")
    values = {}
    for generation in snapshots:
        value = table.get(str(generation))
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise InputError(file, f"{key}.{generation}", f"must be a number, got {shown(value)}")
        values[generation] = float(value)
    return values


def _robot(data, file):
    robot = data.get("robot")
    if not isinstance(robot, dict) or not all(isinstance(robot.get(k), str) for k in ("name", "source", "sha256")):
        raise InputError(file, "robot", "must be an object with string fields name, source and sha256")
    return robot


def _is_int(value):
    return isinstance(value, int) and not isinstance(value, bool)


def _integer(data, key, file, prefix=None):
    value = data.get(key)
    if not _is_int(value):
        raise InputError(file, f"{prefix}.{key}" if prefix else key, f"must be an integer, got {shown(value)}")
    return value


def _number(data, key, file, prefix=None):
    value = data.get(key)
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise InputError(file, f"{prefix}.{key}" if prefix else key, f"must be a number, got {shown(value)}")
    return float(value)
