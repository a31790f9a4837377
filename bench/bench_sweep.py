"""Sweep speed (issue 19): a 40-run grid on an embedded LocalCluster of 2 worker processes against the same 40
runs one after another in this process, as ``gaitkit evolve`` runs them (its kernel on both cores), and the
engine's overhead per task. Every sweep run is checked byte for byte against its sequential twin."""

import os
import shutil
import tempfile
import time
from pathlib import Path

import numba
from gaitkit.cga.config import Config
from gaitkit.cga.run import warm_up
from gaitkit.cga.rundir import evolve_into
from gaitkit.cga.sweep import connect, map_runs
from gaitkit.sim.robot import default_robot

from gaitkit import __version__

__all__ = ["bench_sweep"]

RUNS = 40
WORKERS = 2
#: 64 individuals (the paper's) for 300 generations: about half a second a run on one core here.
CONFIG = Config(population=64, generations=300)


def _files(directory):
    return {p.relative_to(directory): p.read_bytes() for p in sorted(directory.rglob("*")) if p.is_file()}


def bench_sweep(runs=RUNS, workers=WORKERS, config=CONFIG):
    robot = default_robot()
    warm_up()
    root = Path(tempfile.mkdtemp(prefix="gaitkit-bench-sweep-"))
    try:
        start, cpu = time.perf_counter(), time.process_time()
        for seed in range(runs):
            evolve_into(root / "sequential" / f"s{seed}", robot, config, seed, __version__)
        sequential = time.perf_counter() - start
        sequential_cores = (time.process_time() - cpu) / sequential
        # The same on one core: what each worker's task does, so the ratio to the sweep is the engine's alone.
        threads = numba.get_num_threads()
        numba.set_num_threads(1)
        start = time.perf_counter()
        for seed in range(runs):
            evolve_into(root / "one-core" / f"s{seed}", robot, config, seed, __version__)
        one_core = time.perf_counter() - start
        numba.set_num_threads(threads)

        jobs = {f"s{seed}": {"directory": str(root / "sweep" / f"s{seed}"), "robot": robot, "config": config,
                             "seed": seed, "version": __version__, "checkpoint_every": 100} for seed in range(runs)}
        started = time.perf_counter()
        with connect(None, workers) as client:
            client.run(warm_up)         # each worker loads the kernels once, as it would on its first run
            ready = time.perf_counter()
            seconds, cpu_seconds = [], []
            map_runs(client, jobs, lambda name, result: (seconds.append(result["seconds"]),
                                                          cpu_seconds.append(result["cpu_seconds"])))
            swept = time.perf_counter() - ready
        total = time.perf_counter() - started
        same = all(_files(root / "sweep" / name) == _files(root / "sequential" / name) for name in jobs)
    finally:
        shutil.rmtree(root, ignore_errors=True)
    # A task's own time is measured inside it (evolve and measure); the rest of the workers' wall time is
    # the engine's: scheduling, transfer, result handling, idle workers at the end.
    overhead = (swept * workers - sum(seconds)) / runs
    label = f"{runs} x {config.population} x {config.generations} generations"
    print(f"sweep/sequential {sequential:10.2f} s   {label}, one after another in-process (kernel on all cores)")
    print(f"sweep/dask       {swept:10.2f} s   the same on a LocalCluster of {workers} worker processes "
          f"({total:.2f} s with the cluster's start and kernel loading)")
    print(f"sweep/speed-up   {sequential / swept:10.2f} x  sequential over sweep ({sequential / total:.2f} x with the "
          "start); every run byte-identical: " + ("yes" if same else "NO"))
    print(f"sweep/one-core   {one_core:10.2f} s   the same one after another on one core ({one_core / swept:.2f} x "
          f"over the sweep; ideal {workers})")
    print(f"sweep/task       {sum(seconds) / runs * 1000:10.0f} ms  a task's own time on its worker (one core)")
    print(f"sweep/overhead   {overhead * 1000:10.0f} ms  per task (workers x wall - task time, over the tasks)")
    # On a machine shared with other jobs, a sweep can only be as fast as the cores it is given: these say
    # how many it got (CPU time over wall time), against the sequential runs'.
    print(f"sweep/cores      {sum(cpu_seconds) / swept:10.2f}     cores the sweep's tasks got on average, of "
          f"{os.cpu_count()} (sequential: {sequential_cores:.2f})")


if __name__ == "__main__":
    bench_sweep()
