"""The DEAP baseline of `make bench` (bench/bench_deap.py) is the same CGA: its expansion and Gene-by-Gene
Evaluation agree with gaitkit's, its crossovers keep the parents' material, and a short run is sane."""

import random

import numpy as np
import pytest
from gaitkit.cga.chromosome import Layout
from gaitkit.cga.config import Config
from gaitkit.cga.expansion import expand
from gaitkit.cga.gene_evaluation import refine as gaitkit_refine
from gaitkit.cga.population import Genomes
from gaitkit.sim.batch import movements, total_movement
from gaitkit.sim.robot import default_robot

from bench import bench_deap

LAYOUT = Layout()
ROBOT = default_robot()


def individuals(seed, count, layout=LAYOUT):
    random.seed(seed)
    toolbox = bench_deap.make_toolbox(ROBOT, Config(tail_length=layout.tail_length,
                                                    cycle_length=layout.cycle_length,
                                                    max_repetitions=layout.max_repetitions))
    return toolbox.population(n=count)


@pytest.mark.parametrize("layout", [LAYOUT, Layout(0, 5, 3), Layout(2, 4, 7)])
def test_activations_are_the_expansion(layout):
    population = individuals(1, 40, layout)
    expected = [expand(bench_deap.chromosome(ind, layout)).activations(100) for ind in population]
    assert bench_deap.activation_array(population, layout).tolist() == expected


def test_gene_by_gene_evaluation_is_gaitkits():
    population = individuals(2, 200)
    traces = movements(ROBOT, bench_deap.activation_array(population, LAYOUT))
    genomes = Genomes.from_chromosomes(bench_deap.chromosome(ind, LAYOUT) for ind in population)
    theirs = gaitkit_refine(genomes, traces)
    ours = [bench_deap.refine(list(ind), trace, LAYOUT) for ind, trace in zip(population, traces.tolist(), strict=True)]
    genes = LAYOUT.genes
    assert np.array([ind[:genes] for ind in ours]).tolist() == theirs.activations.tolist()
    assert np.array([ind[genes:2 * genes] for ind in ours]).tolist() == theirs.repetitions.tolist()
    assert sum(a != b for a, b in zip(ours, population, strict=True)) > 50      # it did refine


@pytest.mark.parametrize("cross", [bench_deap.cx_circular, bench_deap.cx_gene_by_gene])
def test_crossovers_keep_every_bit_of_the_parents(cross):
    population = individuals(3, 100)
    for first, second in zip(population[::2], population[1::2], strict=True):
        one, two = cross(list(first), list(second), LAYOUT)
        for a, b, c, d in zip(first, second, one, two, strict=True):
            assert (a ^ b) == (c ^ d) and (a & b) == (c & d) and (a | b) == (c | d)
        assert one != first or cross is bench_deap.cx_gene_by_gene


@pytest.mark.parametrize("restart_after", [0, 1])
def test_a_short_run_keeps_its_elite_and_its_chromosomes_valid(restart_after):
    config = Config(population=8, generations=12, snapshots=(12,), restart_after=restart_after)
    toolbox, results = bench_deap.run_deap_cga(ROBOT, config, seed=5, populations=3)
    for population in results:
        best = population.logbook.select("max")
        champion = population.champion
        assert len(best) == 13 and champion.fitness.values[0] == max(best)
        assert len(population.population) == config.population
        if restart_after:
            assert population.restarts >= 1        # a random start after each generation that found nothing better
        else:
            # The elite: the best never decreases, and the champion is still in the last generation.
            assert all(b >= a for a, b in zip(best, best[1:], strict=False))
            assert champion in population.population
        fitness = bench_deap.evaluate_batch(population.population, ROBOT, config.layout)
        assert fitness == [ind.fitness.values[0] for ind in population.population]
        sequence = expand(bench_deap.chromosome(champion, config.layout))    # raises if not a valid chromosome
        assert config.layout.fits(bench_deap.chromosome(champion, config.layout))
        assert total_movement(ROBOT, np.array([sequence.activations(100)]))[0] == champion.fitness.values[0]
        assert len(population.generation_seconds) == 12 and set(population.snapshots) == {12}
    assert bench_deap.distances_cm(toolbox, [r.champion for r in results])[0] > -1000
