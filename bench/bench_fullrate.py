"""``make bench``: `gaitkit verify --full-rate` on the tripod, proven from a repeated state against simulating every
cycle: 300 activations (30 s of robot time) and 36,000 (one hour), each timed as the whole command, simulator
taken from a warm cache (the first run below fills it, untimed)."""

import json
import os
import subprocess
import sys
import tempfile
import time

from bench_files import ROOT, TRIPOD

#: The issue's targets (seconds for the whole command, from a warm cache).
TARGETS = {300: 8.0, 36_000: 15.0}


def _verify(activations, *extra, env):
    """The whole ``gaitkit verify --full-rate`` command in a fresh process: (wall seconds, its JSON report)."""
    start = time.perf_counter()
    result = subprocess.run([sys.executable, "-m", "gaitkit", "verify", str(TRIPOD), "--full-rate", "--activations",
                             str(activations), "--json", *extra], capture_output=True, text=True, env=env, cwd=ROOT,
                            check=True)
    return time.perf_counter() - start, json.loads(result.stdout)


def bench_fullrate():
    with tempfile.TemporaryDirectory(prefix="gaitkit-bench-cache-") as cache:
        env = {**os.environ, "GAITKIT_CACHE_DIR": cache}
        _verify(1, env=env)                                          # compiles the simulator into the cache
        figures = {}
        for activations in (300, 36_000):
            seconds, report = _verify(activations, env=env)
            figures[activations] = seconds
            target = TARGETS[activations]
            repeat = report["repeat"] or {"frame": None, "repeats_frame": None}
            print(f"fullrate/skip  {seconds:8.2f} s  {activations:6,} activations ({report['cycles'] / 12e6:,.0f} s "
                  f"of robot time): {report['simulated_frames']} frames simulated in "
                  f"{report['simulation_seconds']:.2f} s, {report['proven_frames']:,} proven (repeat at frame "
                  f"{repeat['frame']} of {repeat['repeats_frame']}); cached simulator {report['simulator_cached']}; "
                  f"target <= {target:g} s: {'ok' if seconds <= target else 'MISSED'}")
        seconds, report = _verify(300, "--no-skip", env=env)
        print(f"fullrate/full  {seconds:8.2f} s  {300:6,} activations simulated every cycle (--no-skip, "
              f"{report['cycles_per_second'] / 1e6:.1f} M cycles/s)")
        print(f"fullrate/ratio {seconds / figures[300]:8.1f} x  --no-skip over proven, 300 activations; one hour of "
              f"robot time proven in {figures[36_000]:.1f} s")


if __name__ == "__main__":
    bench_fullrate()
