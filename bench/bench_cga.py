"""CGA speed: the paper experiment's wall time, fitness evaluations per second, and the ratio to the scalar model."""

import time

import numpy as np
from gaitkit.cga.chromosome import Layout
from gaitkit.cga.config import Config
from gaitkit.cga.experiment import run_paper_experiment
from gaitkit.cga.fitness import evaluate
from gaitkit.cga.population import random_genomes
from gaitkit.sim.model import FITNESS_ACTIVATIONS, fitness
from gaitkit.sim.robot import default_robot

__all__ = ["bench_cga"]

#: Issue 13: the paper experiment within 3 s wall on this 2-core machine.
TARGET_SECONDS = 3.0


def bench_cga():
    robot = default_robot()
    config = Config()
    run_paper_experiment(robot, Config(generations=3, snapshots=(3,)))   # load the compiled kernels
    start, cpu = time.perf_counter(), time.process_time()
    result = run_paper_experiment(robot, config)
    wall = time.perf_counter() - start
    cores = (time.process_time() - cpu) / wall
    populations = len(result.populations)
    # Every offspring is evaluated once per generation, plus the random start (GBGE and the per-generation
    # 300-activation distance of the best add about 2 %).
    evaluations = populations * ((config.population - config.elite) * config.generations + config.population)

    rng = np.random.default_rng(0)
    genomes = random_genomes(Layout(), 320, rng)
    evaluate(robot, genomes)
    repeat = 20
    start = time.perf_counter()
    for _ in range(repeat):
        evaluate(robot, genomes)
    kernel_rate = repeat * len(genomes) / (time.perf_counter() - start)
    from gaitkit.cga.expansion import expand

    sequences = [expand(genomes.chromosome(i)) for i in range(20)]
    start = time.perf_counter()
    for sequence in sequences:
        fitness(robot, sequence)
    scalar_rate = len(sequences) / (time.perf_counter() - start)

    verdict = "meets" if wall <= TARGET_SECONDS else "MISSES"
    print(f"cga/paper      {wall:12.2f} s   5 x 64 x 2000 generations ({verdict} the {TARGET_SECONDS:.0f} s target), "
          f"{sum(result.tripods_in_nature())}/{populations} tripods in nature")
    print(f"cga/paper-rate {evaluations / wall:12,.0f} evaluations/s of {FITNESS_ACTIVATIONS} activations "
          f"(about {evaluations:,} in all)")
    # CPU time over wall time: how much the kernel's second thread actually ran (2.0 at best on 2 cores).
    print(f"cga/cores      {cores:12.2f}     cores busy on average in the experiment (process CPU time / wall time)")
    print(f"cga/restarts   {sum(p.stats[-1].restarts for p in result.populations):12d}     restarts over the "
          f"{populations} populations (restart_after = {config.restart_after})")
    print(f"cga/kernel     {kernel_rate:12,.0f} evaluations/s  (random chromosomes, batch of 320, all cores)")
    print(f"cga/scalar     {scalar_rate:12,.0f} evaluations/s  (sim.model.fitness)")
    print(f"cga/ratio      {kernel_rate / scalar_rate:12.0f} x  kernel over scalar; "
          f"{evaluations / wall / scalar_rate:.0f} x for the whole experiment")
