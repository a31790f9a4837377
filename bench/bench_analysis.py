"""Gait analysis speed: full analyses (steady state, metrics, class, 300-activation distance) per second."""

import time

import numpy as np
from gaitkit.sim.analysis import analyse
from gaitkit.sim.robot import default_robot
from gaitkit.sim.sequence import ActivationSequence


def bench_analysis():
    robot = default_robot()
    rng = np.random.default_rng(0)
    # CGA-sized gaits: a one-activation tail and 12 genes of 1-4 repetitions.
    gaits = [ActivationSequence((int(rng.integers(4096)),),
                                tuple(int(a) for a in np.repeat(rng.integers(0, 4096, 12), rng.integers(1, 5, 12))))
             for _ in range(50)]
    start = time.perf_counter()
    for gait in gaits:
        analyse(robot, gait)
    elapsed = time.perf_counter() - start
    print(f"analysis/full  {len(gaits) / elapsed:12,.0f} analyses/s  (12-gene gaits, scalar model)")
