"""``make bench``: speed figures and ratios. Targets live here, not in timed tests."""

import time

import numpy as np
from bench_analysis import bench_analysis
from bench_cga import bench_cga
from bench_compiler import bench_compiler
from bench_deap import bench_deap
from bench_fpga import bench_fpga
from bench_fullrate import bench_fullrate
from bench_hdl import bench_hdl
from bench_physics import bench_physics
from bench_simboard import bench_simboard
from bench_sweep import bench_sweep
from gaitkit.sim.batch import total_movement
from gaitkit.sim.model import simulate
from gaitkit.sim.robot import default_robot


def timed(function, repeat=3):
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        function()
        best = min(best, time.perf_counter() - start)
    return best


def bench_model():
    robot = default_robot()
    rng = np.random.default_rng(0)
    acts = rng.integers(0, 4096, size=(320, 100))
    scalar_rows = 20
    scalar = timed(lambda: [simulate(robot, row) for row in acts[:scalar_rows].tolist()], repeat=1)
    scalar_rate = scalar_rows * 100 / scalar
    batch = timed(lambda: total_movement(robot, acts))
    batch_rate = acts.size / batch
    print(f"model/scalar   {scalar_rate:12,.0f} activation-steps/s")
    print(f"model/batch    {batch_rate:12,.0f} activation-steps/s  (batch of 320 x 100)")
    print(f"model/ratio    {batch_rate / scalar_rate:12.1f} x  batch over scalar")


if __name__ == "__main__":
    bench_model()
    bench_analysis()
    bench_compiler()
    bench_hdl()
    bench_fpga()
    bench_fullrate()
    bench_simboard()
    bench_cga()
    bench_deap()
    bench_physics()
    bench_sweep()
