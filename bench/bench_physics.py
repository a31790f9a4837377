"""Physics evaluations (300 activations each) per second with MuJoCo's batched rollout; target >= 2/s."""

import os
import time

import numpy as np
from gaitkit.sim.physics.simulate import PhysicsRobot
from gaitkit.sim.robot import default_robot

TARGET_PER_S = 2.0


def bench_physics(batch=8, activations=300):
    robot = default_robot()
    rows = np.random.default_rng(0).integers(0, 4096, size=(batch, activations)).tolist()
    rates = {}
    for threads in sorted({1, os.cpu_count() or 1}):
        physics = PhysicsRobot(robot, nthread=threads)
        start = time.perf_counter()
        physics.run(rows)
        rates[threads] = batch / (time.perf_counter() - start)
        print(f"physics/{threads}-thread {rates[threads]:10.2f} evaluations/s  ({activations} activations, "
              f"{physics.steps_per_activation * activations} steps each, batch of {batch})")
    best = max(rates.values())
    print(f"physics/target  {best / TARGET_PER_S:10.2f} x  of {TARGET_PER_S:g} evaluations/s "
          f"({'met' if best >= TARGET_PER_S else 'MISSED'}; pessimistic while other jobs share the cores)")


if __name__ == "__main__":
    bench_physics()
