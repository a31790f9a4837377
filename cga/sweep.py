"""Grids of evolve runs on Dask distributed: an embedded ``LocalCluster`` (one worker process per core) or a
real cluster by its scheduler's address, the same code on both.

Each grid point is one task, :func:`evolve_point`: :func:`cga.rundir.evolve_into` writes the run straight into
its directory (which must be on a filesystem every worker sees, at the same path; :func:`check_workers`
proves it before anything runs) and returns what the sweep measures. Nothing a task computes depends on the
worker that runs it, so a task retried elsewhere after its worker died (the scheduler does that by itself, up
to ``distributed.scheduler.allowed-failures`` times) resumes from the run's checkpoint and ends byte for byte
as if never interrupted.

:func:`run_sweep` runs a :class:`cga.sweep_spec.Spec` into ``DIR/runs/<name>/`` and keeps ``DIR/sweep.json`` and
``DIR/summary.csv`` (:mod:`cga.sweep_record`) up to date as runs finish; :func:`experiment_on_dask` runs the
paper experiment's populations as such tasks.
"""

import os
import time
from contextlib import contextmanager
from pathlib import Path

from gaitkit.sim.errors import InputError

from .rundir import evolve_into

__all__ = ["StackedRuns", "check_workers", "connect", "evolve_point", "experiment_on_dask", "map_runs",
           "run_sweep", "versions"]


def versions():
    """The versions a run's bytes may depend on, and the engine's."""
    import importlib.metadata
    import platform

    found = {"python": platform.python_version()}
    for package in ("gaitkit", "numpy", "numba", "distributed"):
        try:
            found[package] = importlib.metadata.version(package)
        except importlib.metadata.PackageNotFoundError:
            found[package] = None
    return found


#: Versions that must agree between the client and every worker: each is in, or shapes, a run's files.
MUST_AGREE = ("gaitkit", "numpy", "numba")


@contextmanager
def connect(scheduler=None, workers=None):
    """A ``distributed.Client``: on the scheduler at ``scheduler`` (``tcp://host:8786``), or on an embedded
    ``LocalCluster`` of ``workers`` processes (default: one per core), one thread each (a run's kernel then
    has its core; parallelism is across runs). ``OSError``/``TimeoutError`` when the scheduler cannot be
    reached."""
    import logging

    import dask
    from distributed import Client, LocalCluster

    if scheduler is not None:
        with Client(scheduler, timeout="10s") as client:
            yield client
        return
    # No dashboard: its fixed port (8787) would clash with another sweep's on the same machine. No
    # MALLOC_TRIM_THRESHOLD_ for the workers: see _heap_for_the_kernel.
    with dask.config.set({"distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None}), \
            LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1, processes=True,
                         dashboard_address=None, silence_logs=logging.ERROR) as cluster, Client(cluster) as client:
        yield client


_heap_set = []


def _heap_for_the_kernel():
    """Undo, in this worker process, what ``MALLOC_TRIM_THRESHOLD_`` (which Dask's nanny sets for its workers,
    to hand freed memory back to the OS) does to the CGA: with it, glibc fixes its mmap threshold at 128 KiB,
    so the run's arrays of a few hundred KiB are mapped and unmapped every generation. Measured on 64 x 300
    generations: 0.87 s of CPU without it, 1.32 s with it, 1.00 s with it and the thresholds raised again
    here (glibc's ``mallopt``; elsewhere nothing to undo)."""
    if _heap_set or "MALLOC_TRIM_THRESHOLD_" not in os.environ:
        return
    _heap_set.append(True)
    import ctypes
    import ctypes.util

    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c"))
        mallopt = libc.mallopt
    except (OSError, AttributeError, TypeError):
        return
    m_trim_threshold, m_mmap_threshold = -1, -3         # glibc's malloc.h
    mallopt(m_mmap_threshold, 32 * 1024 * 1024)         # glibc's own upper bound for its dynamic threshold
    mallopt(m_trim_threshold, 64 * 1024 * 1024)


def _worker_view(directory, probe):
    """On a worker: its versions, and whether it sees the probe file the client wrote into ``directory``."""
    return {"versions": versions(), "sees": (Path(directory) / probe).is_file(), "host": os.uname().nodename}


def check_workers(client, directory):
    """Refuse to start unless every worker sees ``directory`` (shared, at the same path) and runs the same
    versions of :data:`MUST_AGREE` as this process; returns {worker address: its view}."""
    import secrets

    directory = Path(directory)
    probe = f".gaitkit-sweep-probe-{secrets.token_hex(8)}"
    (directory / probe).write_bytes(b"")
    try:
        views = client.run(_worker_view, str(directory), probe)
    finally:
        (directory / probe).unlink(missing_ok=True)
    if not views:
        raise InputError(directory, None, "the scheduler has no workers: start some with dask worker ADDRESS")
    mine = versions()
    for address, view in sorted(views.items()):
        if not view["sees"]:
            raise InputError(directory, None, f"worker {address} ({view['host']}) does not see this directory: "
                                              "DIR must be on a filesystem every worker mounts at the same path")
        for package in MUST_AGREE:
            if view["versions"][package] != mine[package]:
                raise InputError(directory, None, f"worker {address} ({view['host']}) has {package} "
                                                  f"{view['versions'][package]}, this machine {mine[package]}: "
                                                  "runs would differ by worker; install the same versions")
    return views


def evolve_point(directory, robot, config, seed, version, checkpoint_every, physics=False, lock=True):
    """The task of one grid point, on a worker: evolve (or resume, or find finished) the run in ``directory``
    and measure its best gait. Returns a dict: ``status``, ``resumed_from``, ``fitness``, ``distance_cm``,
    ``generation``, ``restarts``, ``tripod_in_nature``, ``class``, ``physics_distance_cm`` (with ``physics``),
    ``seconds`` and ``cpu_seconds``; or ``{"error": one line}`` for bad input."""
    import numba
    from gaitkit.sim.analysis import analyse
    from gaitkit.sim.model import subunits_to_cm

    from .expansion import expand

    started, cpu = time.monotonic(), time.thread_time()
    # One kernel thread: the worker has one core to itself, and two threads on one core wait on each other.
    numba.set_num_threads(1)
    _heap_for_the_kernel()
    try:
        outcome = evolve_into(directory, robot, config, seed, version, checkpoint_every, lock=lock)
    except InputError as exc:
        return {"error": exc.line()}
    run = outcome.run
    best = run.best(0)
    sequence = expand(best.chromosome)
    analysis = analyse(robot, sequence)
    result = {"status": outcome.status, "resumed_from": outcome.resumed_from, "fitness": best.fitness,
              "distance_cm": subunits_to_cm(best.distance), "generation": best.generation,
              "restarts": run.populations[0].stats[-1].restarts, "tripod_in_nature": analysis.tripod_in_nature,
              "class": analysis.classification}
    if physics:
        from gaitkit.sim.physics.compare import run_comparison

        result["physics_distance_cm"] = run_comparison(robot, [sequence], nthread=1).physics_cm[0]
    result["seconds"] = time.monotonic() - started
    result["cpu_seconds"] = time.thread_time() - cpu    # below ``seconds`` when the core was not the task's
    return result


def map_runs(client, jobs, on_result):
    """Submit ``jobs`` ({name: keyword arguments of :func:`evolve_point`}) and call ``on_result(name, result)``
    as each ends, in the order they end. A task that failed on the worker (a bug, or its workers died
    ``allowed-failures`` times) gives ``{"error": ...}`` too: the others still finish."""
    from distributed import KilledWorker, as_completed

    futures = {}
    for name, kwargs in jobs.items():
        # pure=False: a task is an act on disk, not a value Dask may share between equal calls.
        future = client.submit(evolve_point, **kwargs, key=f"gaitkit-run-{name}-{os.urandom(4).hex()}", pure=False)
        futures[future] = name
    try:
        for future in as_completed(list(futures)):
            name = futures[future]
            try:
                result = future.result()
            except KilledWorker:
                result = {"error": f"{name}: every worker that ran it died (distributed.scheduler.allowed-failures); "
                                   "its checkpoint is kept: run the sweep again to continue it"}
            except Exception as exc:  # one point's failure must not stop the others
                result = {"error": f"{name}: {type(exc).__name__}: {exc}"}
            on_result(name, result)
    finally:
        # Interrupted (Ctrl-C): release what has not run. A task already running ends on its own; its run's
        # directory stays locked until then, and the next attempt waits for it (cga.rundir).
        client.cancel(list(futures))


def run_sweep(spec, directory, client, version, progress=None, scheduler=None):
    """Run ``spec``'s grid into ``directory`` (held locked, :func:`cga.results.claimed`, by the caller) on
    ``client``; ``progress(done, total, skipped, failed)`` after each run ends. Returns the records
    (:func:`cga.sweep_record.write` keeps them on disk as runs end)."""
    from . import sweep_record

    directory = Path(directory).resolve()
    runs = directory / "runs"
    runs.mkdir(parents=True, exist_ok=True)
    views = check_workers(client, directory)
    records = {point.name: sweep_record.pending(point) for point in spec.points}
    jobs = {}
    for point in spec.points:
        if point.error is not None:
            records[point.name].update(status="failed", error=point.error)
            continue
        jobs[point.name] = {"directory": str(runs / point.name), "robot": point.robot, "config": point.config,
                            "seed": point.seed, "version": version, "checkpoint_every": spec.checkpoint_every,
                            "physics": spec.physics}
    engine = {"scheduler": scheduler or "local", "workers": len(views), "versions": versions()}
    sweep_record.write(directory, spec, records, engine)
    counts = {"done": len(spec.points) - len(jobs), "skipped": 0, "failed": len(spec.points) - len(jobs)}

    def ended(name, result):
        record = records[name]
        if "error" in result:
            record.update(status="failed", error=result["error"])
            counts["failed"] += 1
        else:
            record.update(sweep_record.measured(result))
            counts["skipped"] += result["status"] == "finished earlier"
        counts["done"] += 1
        sweep_record.write(directory, spec, records, engine)
        if progress is not None:
            progress(counts["done"], len(spec.points), counts["skipped"], counts["failed"])

    if progress is not None:
        progress(counts["done"], len(spec.points), 0, counts["failed"])
    map_runs(client, jobs, ended)
    return records


class StackedRuns:
    """One-population runs side by side, read as the one run of several populations that
    :class:`cga.experiment.ExperimentResult` summarises (its ``populations``, ``best(k)``, ``config``,
    ``robot`` and ``population_run(k)``)."""

    def __init__(self, runs):
        self.runs = list(runs)
        self.robot = self.runs[0].robot
        self.config = self.runs[0].config
        self.populations = tuple(run.populations[0] for run in self.runs)

    @property
    def generation(self):
        return self.runs[0].generation

    def best(self, k=0):
        return self.runs[k].best(0)

    def population_run(self, k):
        return self.runs[k]


def experiment_on_dask(client, robot, config, seed, populations, directory, version, progress=None):
    """The paper experiment with each population a task (:func:`evolve_point` into ``DIR/population-k``, which
    the caller holds locked): an :class:`cga.experiment.ExperimentResult` equal to
    :func:`cga.experiment.run_paper_experiment`'s. ``progress(done, total)`` after each population."""
    from .experiment import ExperimentResult, population_seeds
    from .rundir import evolve_into

    directory = Path(directory).resolve()
    check_workers(client, directory)
    seeds = population_seeds(seed, populations)
    jobs = {f"population-{k + 1}": {"directory": str(directory / f"population-{k + 1}"), "robot": robot,
                                    "config": config, "seed": s, "version": version,
                                    "checkpoint_every": 100, "lock": False}
            for k, s in enumerate(seeds)}
    errors, done = [], []

    def ended(name, result):
        if "error" in result:
            errors.append(result["error"])
        done.append(name)
        if progress is not None:
            progress(len(done), populations)

    map_runs(client, jobs, ended)
    if errors:
        raise InputError(directory, None, f"{len(errors)} of {populations} populations failed: {errors[0]}")
    # Read back from the files the workers wrote (each is checked again on loading): this process then holds
    # exactly what is on disk. The caller holds the folders' locks, so lock=False; each run is finished.
    runs = [evolve_into(job["directory"], robot, config, job["seed"], version, lock=False).run
            for job in jobs.values()]
    return ExperimentResult(StackedRuns(runs), seed)
