"""The evolve output directory: ``best.json``, ``snapshots/gen-NNNNNN.json``, ``stats.csv``, ``checkpoint.json``.

``best.json`` and every snapshot are one evolve-result document::

    {"format": "gaitkit-evolve-result", "version": 2, "chromosome": {...}, "expanded": [tail..., -1, cycle...],
     "fitness": subunits in 100 activations, "distance_cm": cm in 300 activations, "generation": g,
     "seed": s, "config": {...}, "robot": {"name", "source", "sha256"}, "gaitkit_version": "...",
     "stats_sha256": "sha256:..." (best.json only: of stats.csv's bytes), "digest": "sha256:..."}

``digest`` (since version 2) is :func:`sim.files.content_digest` of the rest: readers refuse a result whose
content does not match it, so a hand-edited fitness is not shown as the CGA's. Version 1 (no digest) is read.
"""

import contextlib
import dataclasses
import fcntl
import hashlib
import os
import re
import tempfile
from contextlib import contextmanager
from pathlib import Path

from gaitkit.sim.errors import InputError
from gaitkit.sim.files import content_digest, remove_stale_temporaries, write_atomic
from gaitkit.sim.model import subunits_to_cm
from gaitkit.sim.robot_writer import robot_data, robot_toml

from . import checkpoint
from .chromosome import dumps_json
from .expansion import expand

__all__ = [
    "ANYTIME_COLUMNS", "BEST_WALKED", "CHECKPOINT", "FITTED_ROBOT", "FORMAT", "NEXT_GAIT", "STATS_HEADER", "VERSION",
    "anytime_record", "best_walked_document", "claimed", "fitted_robot_toml", "holds_run", "remove_run",
    "remove_strays", "result_document", "stats_csv", "write_population",
]

FORMAT = "gaitkit-evolve-result"
VERSION = 2
CHECKPOINT = "checkpoint.json"
STATS_HEADER = "generation,best_fitness,mean_fitness,min_fitness,best_distance_cm,restarts"
#: The columns an anytime-learning run adds, filled at each round's generation and empty at the others: the
#: true robot's walks so far, the model's mean distance error on the round's walks before its refit (the
#: gaits were new to it) and after, and the farthest of them on the true robot (cm).
ANYTIME_COLUMNS = "true_walks,model_error_cm,refit_error_cm,best_true_cm"
#: An anytime-learning run's fitted model, as a robot file (``evolve --robot DIR/fitted-robot.toml`` goes on).
FITTED_ROBOT = "fitted-robot.toml"
#: The gait the true robot walked farthest in an anytime-learning run's tests, with what it measured.
BEST_WALKED = "best-walked.json"
#: The gait ``--anytime-robot ask`` asks a person to walk, as a gait file (``upload`` it, ``export`` it).
NEXT_GAIT = "walk-next.json"


def sealed(document):
    """``document`` with its ``digest`` added last (see the module)."""
    return {**document, "digest": content_digest(document)}


def result_document(snapshot, seed, config, robot, version, stats_text=None, anytime=None):
    """The evolve-result dict of one best individual, sealed; ``stats_text``: the run's stats.csv, whose digest
    it then records; ``anytime``: an anytime-learning run's record (:func:`anytime_record`)."""
    chromosome = snapshot.chromosome
    document = {
        "format": FORMAT,
        "version": VERSION,
        "chromosome": chromosome.to_json(),
        "expanded": expand(chromosome).marked(),
        "fitness": snapshot.fitness,
        "distance_cm": subunits_to_cm(snapshot.distance),
        "generation": snapshot.generation,
        "seed": seed,
        "config": config.to_json(),
        "robot": checkpoint.robot_identity(robot),
        "gaitkit_version": version,
    }
    if anytime is not None:
        document["anytime"] = anytime
    if stats_text is not None:
        document["stats_sha256"] = "sha256:" + hashlib.sha256(stats_text.encode("utf-8")).hexdigest()
    return sealed(document)


def stats_csv(stats, rounds=None):
    """The statistics table, one row per generation; with ``rounds`` (a learner's :meth:`summary`), the
    :data:`ANYTIME_COLUMNS` too."""
    lines = [STATS_HEADER if rounds is None else f"{STATS_HEADER},{ANYTIME_COLUMNS}"]
    by_generation = {r["generation"]: r for r in rounds or ()}
    for s in stats:
        line = (f"{s.generation},{s.best_fitness},{s.mean_fitness:.3f},{s.min_fitness},"
                f"{subunits_to_cm(s.best_distance):.4f},{s.restarts}")
        if rounds is not None:
            r = by_generation.get(s.generation)
            cells = ("", "", "", "") if r is None else (
                r["walks_so_far"], *(("" if r[k] is None else f"{r[k]:.4f}")
                                     for k in ("model_error_cm", "refit_error_cm", "best_true_cm")))
            line += "," + ",".join(map(str, cells))
        lines.append(line)
    return "\n".join(lines) + "\n"


def anytime_record(learner, rounds, generation):
    """best.json's record of an anytime-learning run: the true robot, the settings, the final fitted model
    (every field, as :data:`FITTED_ROBOT` holds it, and the parameters it changed), the model the best gait's
    fitness and distance were evaluated on (the one in force at ``generation``: the last round's refit comes
    after) and every round."""
    return {"truth": learner.truth, "every": learner.every, "tests": learner.tests,
            "model_robot": robot_data(learner.model_at(generation)),
            "evaluations": learner.evaluations, "window": learner.window, "prior": learner.prior,
            "activations": learner.activations,
            "walks": sum(len(r["walks"]) for r in rounds), "fitted_robot_file": FITTED_ROBOT,
            "fitted_robot": robot_data(learner.robot),
            "fitted_changes": [{"name": n, "start": a, "fitted": b} for n, a, b in learner.fitted_changes()],
            "rounds": rounds}


def best_walked_document(learner, version):
    """:data:`BEST_WALKED`'s content (a gait file: its sequence under ``expanded``), or None before any walk:
    the walk of the rounds that went farthest along its heading on the true robot (the first of equals)."""
    tested = [r for r in learner.rounds if r.walks]
    if not tested:
        return None
    # The first of equals: max keeps the first round's farthest, and Round.best_walk its first walk.
    farthest = max(tested, key=lambda r: r.best_walk().distance_cm)
    best, generation = farthest.best_walk(), farthest.generation
    return sealed({"format": "gaitkit-anytime-walk", "version": 1, "label": best.label, "generation": generation,
                   "activations": best.activations, "expanded": best.sequence.marked(),
                   "measured": {"distance_cm": best.distance_cm, "lateral_cm": best.lateral_cm,
                                "heading_deg": best.heading_deg},
                   "truth": learner.truth, "gaitkit_version": version})


def fitted_robot_toml(learner, version):
    """The text of :data:`FITTED_ROBOT`: the learner's model, with a comment block saying where it came from."""
    start, rounds = learner.start, learner.rounds
    walks = len(learner.walks())
    lines = [f"Fitted by gaitkit {version} evolve --anytime-robot (docs/calibration.md); do not edit the numbers.",
             f"Model started from: {start.source} ({start.name}, sha256 {start.digest[:12]})",
             f"Truth: {learner.truth.get('kind', '?')} {learner.truth.get('source', '')}".rstrip(),
             f"{len(rounds)} round{'s' * (len(rounds) != 1)}, {walks} walks of {learner.activations} activations; "
             f"last round at generation {rounds[-1].generation if rounds else 0}", ""]
    return robot_toml(dataclasses.replace(learner.robot, name=f"{start.name} [anytime]"), lines)


_dumps = dumps_json
_SNAPSHOT = re.compile(r"gen-[0-9]+\.json")


@contextmanager
def claimed(directory, create=True):
    """Hold ``directory`` for one run's writes: create it (with ``create``), check a file can be written in
    it, and hold an exclusive ``flock`` on the directory itself for the block. A second run on the same
    directory gets :class:`InputError`; the kernel drops the lock when its holder ends however it ends, so a
    killed run's lock is never stale, and no lock file is left among the results. Checked before any
    computing, so an unwritable directory is refused at once rather than at the first write."""
    directory = Path(directory)
    try:
        if create:
            directory.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=directory):    # unnamed where the OS allows: nothing to leave behind
            pass
        fd = os.open(directory, os.O_RDONLY | os.O_DIRECTORY)
    except OSError as exc:
        raise InputError(directory, None, f"cannot write there: {exc.strerror or exc}") from None
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise InputError(directory, None, "another gaitkit run is writing there: wait for it to end, "
                                              "or choose another directory") from None
        yield directory
    finally:
        os.close(fd)


#: What gaitkit writes into an output directory besides an evolve run's own files: an experiment's record, the
#: physics comparison (``physics-compare``) and, in ``report/``, the report (``gaitkit report``'s default).
DERIVED = ("experiment.json", "physics.json", "figure-4-physics.svg", "figure-5.svg", FITTED_ROBOT, NEXT_GAIT,
           BEST_WALKED)
_REPORT = re.compile(r"report\.html|[\w.-]+\.png")
_POPULATION = re.compile(r"population-\d+")


def holds_run(directory):
    """Whether ``directory`` holds (part of) an earlier gaitkit output: an evolve run (a checkpoint, a
    best.json, stats or snapshots), an experiment (its record, or a run in a ``population-N``), a physics
    comparison or a report."""
    directory = Path(directory)
    snapshots = directory / "snapshots"
    return (any((directory / name).exists() for name in (CHECKPOINT, "best.json", "stats.csv", *DERIVED))
            or (snapshots.is_dir() and any(_SNAPSHOT.fullmatch(p.name) for p in snapshots.iterdir()))
            or (directory / "report" / "report.html").exists()
            or any(holds_run(p) for p in _populations(directory)))


def _populations(directory):
    return sorted(p for p in directory.glob("population-*") if _POPULATION.fullmatch(p.name) and p.is_dir())


def remove_run(directory, keep=()):
    """Remove an earlier output's files from ``directory`` (for ``--overwrite``), so none of them can pass for
    the new one's: a run's checkpoint, best.json, stats.csv and every snapshot, an experiment's record and
    populations, a physics comparison and a report. Other files are left alone; folders left empty go, except
    those in ``keep`` (population folders the caller holds locked and is about to fill)."""
    directory = Path(directory)
    for population in _populations(directory):
        remove_run(population)
        if population not in keep:
            with contextlib.suppress(OSError):
                population.rmdir()
    for folder, pattern in ((directory / "snapshots", _SNAPSHOT), (directory / "report", _REPORT)):
        if folder.is_dir():
            for path in folder.iterdir():
                if pattern.fullmatch(path.name):
                    path.unlink(missing_ok=True)
            with contextlib.suppress(OSError):
                folder.rmdir()
    for name in (CHECKPOINT, "best.json", "stats.csv", *DERIVED):
        (directory / name).unlink(missing_ok=True)


def remove_strays(directory):
    """Remove the temporary files that a killed writer of this output directory left in it (and in its
    ``snapshots/``), so a resumed or rerun run ends with exactly the files of an uninterrupted one."""
    directory = Path(directory)
    return remove_stale_temporaries(directory, directory / "snapshots")


def write_population(directory, run, version, checkpoint_text):
    """Write the output directory of a one-population ``run`` (every file atomically, the checkpoint last)."""
    directory = Path(directory)
    population = run.populations[0]
    learner = run.learner
    # An anytime-learning run records the robot file it started from: its fitted models have no file but one.
    robot = run.robot if learner is None else learner.start
    for generation, snapshot in sorted(population.snapshots.items()):
        # A snapshot of an anytime-learning run names the model that scored it, the one in force at its generation.
        scored = None if learner is None else {"model_robot": robot_data(learner.model_at(generation))}
        document = result_document(snapshot, population.seed, run.config, robot, version, anytime=scored)
        write_atomic(directory / "snapshots" / f"gen-{generation:06d}.json", _dumps(document))
    rounds = None if learner is None else learner.summary()
    stats = stats_csv(population.stats, rounds)
    write_atomic(directory / "stats.csv", stats)
    record = None if learner is None else anytime_record(learner, rounds, run.generation)
    best = result_document(run.best(0), population.seed, run.config, robot, version, stats, record)
    if learner is not None:
        write_atomic(directory / FITTED_ROBOT, fitted_robot_toml(learner, version))
        walked = best_walked_document(learner, version)
        if walked is not None:
            write_atomic(directory / BEST_WALKED, _dumps(walked))
    write_atomic(directory / "best.json", _dumps(best))
    write_atomic(directory / CHECKPOINT, checkpoint_text)
