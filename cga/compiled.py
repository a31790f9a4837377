"""Many CGA generations in compiled code: the fast path of :func:`cga.evolution.step`, which is its reference.

:func:`advance` makes ``n`` generations exactly as ``n`` :func:`cga.evolution.step` calls would, statistics,
genomes and Generator states alike (tests/cga/test_evolution.py checks it in several configurations), but in
one compiled call per stretch between restarts instead of a hundred small Python and numpy calls per
generation: the paper experiment takes seconds instead of half a minute. The kernels run the operators'
compiled cores (:func:`cga.selection.select`, :func:`cga.crossover.cross_pairs`, :func:`cga.mutation.mutate_rows`,
:func:`cga.population.repair_rows`, :func:`cga.gene_evaluation.pick_rows`, :func:`cga.gene_evaluation.refine_rows`)
on uniforms drawn in advance, the same numbers the readable operators draw one call at a time.
"""

from dataclasses import dataclass

import numba
import numpy as np
from gaitkit.sim.model import DISTANCE_ACTIVATIONS, FITNESS_ACTIVATIONS

from . import crossover, gene_evaluation, mutation, selection
from .evolution import restart
from .fitness import evaluate, kernel_tables, play_batch, play_rows
from .population import REPAIR_UNIFORMS, Genomes, repair_rows
from .state import State, crown
from .streams import Streams

__all__ = ["History", "advance"]


def _segments(config, genes):
    """The uniforms :func:`cga.evolution.ask` draws per population, in order: selection, recombination,
    mutation, repair, Gene-by-Gene Evaluation picks. The same as drawing them operator by operator, one call each."""
    count = config.population - config.elite
    pairs = (count + 1) // 2
    return np.array([selection.uniforms_needed(config.selection, 2 * pairs, config.tournament_size),
                     pairs * sum(crossover.uniforms_per_pair(genes).values()),
                     count * mutation.uniforms_per_chromosome(genes), count * REPAIR_UNIFORMS,
                     gene_evaluation.PICK_UNIFORMS if config.gene_evaluation else 0], dtype=np.int64)


@numba.njit(cache=True)
def _breed(activations, repetitions, coordinators, inhibitors, fitness, uniforms, segments, count, method, sigma,
           sigma_factor, tournament_size, tail, gene_crossover, crossover_rate, mutation_rate, affecter_rate,
           max_repetitions, picks, made):
    """:func:`cga.evolution.ask` on arrays: the (S * count) children of S populations, and into
    ``picks``/``made`` the GBGE picks (rows within each population's children)."""
    populations, size = fitness.shape
    genes = activations.shape[1]
    pairs = (count + 1) // 2
    starts = np.zeros(segments.shape[0] + 1, dtype=np.int64)
    for k in range(segments.shape[0]):
        starts[k + 1] = starts[k] + segments[k]
    rows = populations * pairs
    a_act, b_act = np.empty((rows, genes), dtype=np.int64), np.empty((rows, genes), dtype=np.int64)
    a_rep, b_rep = np.empty((rows, genes), dtype=np.int64), np.empty((rows, genes), dtype=np.int64)
    a_coord, b_coord = np.empty(rows, dtype=np.int64), np.empty(rows, dtype=np.int64)
    a_inhib, b_inhib = np.empty(rows, dtype=np.int64), np.empty(rows, dtype=np.int64)
    kind, ring = np.empty((rows, 2)), np.empty((rows, 5))
    per_gene, affecters = np.empty((rows, genes, 4)), np.empty((rows, 2))
    parents = np.empty(2 * pairs, dtype=np.int64)
    for k in range(populations):
        u = uniforms[k]
        selection.select(fitness[k], u[starts[0]:starts[1]], 2 * pairs, method, sigma, sigma_factor, tournament_size,
                         parents)
        for p in range(pairs):
            row, a, b = k * pairs + p, k * size + parents[2 * p], k * size + parents[2 * p + 1]
            for g in range(genes):
                a_act[row, g], a_rep[row, g] = activations[a, g], repetitions[a, g]
                b_act[row, g], b_rep[row, g] = activations[b, g], repetitions[b, g]
            a_coord[row], a_inhib[row] = coordinators[a], inhibitors[a]
            b_coord[row], b_inhib[row] = coordinators[b], inhibitors[b]
        # recombine()'s four draws, each (pairs, ...) in turn
        at = starts[1]
        for part in (kind.reshape(-1), ring.reshape(-1), per_gene.reshape(-1), affecters.reshape(-1)):
            width = part.shape[0] // populations
            part[k * width:(k + 1) * width] = u[at:at + width]
            at += width
    crossover.cross_pairs(a_act, a_rep, a_coord, a_inhib, b_act, b_rep, b_coord, b_inhib, kind, ring, per_gene,
                          affecters, tail, gene_crossover, crossover_rate)
    children = populations * count
    c_act, c_rep = np.empty((children, genes), dtype=np.int64), np.empty((children, genes), dtype=np.int64)
    c_coord, c_inhib = np.empty(children, dtype=np.int64), np.empty(children, dtype=np.int64)
    width = segments[2] // max(count, 1)
    draws = np.empty((children, width))
    repair_draws = np.empty((children, 2))
    for k in range(populations):
        # Each population's children: the first children of its pairs, then the second, the first ``count``.
        for n in range(count):
            row, pair = k * count + n, k * pairs + n % pairs
            if n < pairs:
                for g in range(genes):
                    c_act[row, g], c_rep[row, g] = a_act[pair, g], a_rep[pair, g]
                c_coord[row], c_inhib[row] = a_coord[pair], a_inhib[pair]
            else:
                for g in range(genes):
                    c_act[row, g], c_rep[row, g] = b_act[pair, g], b_rep[pair, g]
                c_coord[row], c_inhib[row] = b_coord[pair], b_inhib[pair]
        draws.reshape(-1)[k * count * width:(k + 1) * count * width] = uniforms[k, starts[2]:starts[3]]
        repair_draws.reshape(-1)[k * count * 2:(k + 1) * count * 2] = uniforms[k, starts[3]:starts[4]]
    mutation.mutate_rows(c_act, c_rep, c_coord, c_inhib, draws, mutation_rate, affecter_rate, max_repetitions)
    repair_rows(c_rep, repair_draws, tail, genes - tail, max_repetitions)
    if segments[4]:
        pick_draws = np.empty((populations, 3))
        for k in range(populations):
            pick_draws[k] = uniforms[k, starts[4]:starts[5]]
        gene_evaluation.pick_rows(pick_draws, count, picks, made)
    return c_act, c_rep, c_coord, c_inhib


@numba.njit(cache=True)
def _survivors(activations, repetitions, coordinators, inhibitors, fitness, offspring_activations,
               offspring_repetitions, offspring_coordinators, offspring_inhibitors, offspring_fitness, targets,
               refined_activations, refined_repetitions, refined_fitness, elite):
    """:func:`cga.evolution.tell` on arrays: the next populations' genomes and (S, P) fitness."""
    populations, size = fitness.shape
    count = size - elite
    offspring_fitness = offspring_fitness.copy()
    offspring_activations = offspring_activations.copy()
    offspring_repetitions = offspring_repetitions.copy()
    for n in range(targets.shape[0]):
        row = targets[n]
        if refined_fitness[n] >= offspring_fitness[row]:
            offspring_activations[row] = refined_activations[n]
            offspring_repetitions[row] = refined_repetitions[n]
            offspring_fitness[row] = refined_fitness[n]
    rows = populations * size
    genes = activations.shape[1]
    act, rep = np.empty((rows, genes), dtype=np.int64), np.empty((rows, genes), dtype=np.int64)
    coord, inhib = np.empty(rows, dtype=np.int64), np.empty(rows, dtype=np.int64)
    next_fitness = np.empty((populations, size), dtype=np.int64)
    for k in range(populations):
        order = np.argsort(-fitness[k], kind="mergesort")
        for n in range(size):
            row = k * size + n
            source = k * size + order[n] if n < elite else k * count + n - elite
            if n < elite:
                act[row], rep[row], coord[row], inhib[row] = (activations[source], repetitions[source],
                                                              coordinators[source], inhibitors[source])
                next_fitness[k, n] = fitness[k, order[n]]
            else:
                act[row], rep[row] = offspring_activations[source], offspring_repetitions[source]
                coord[row], inhib[row] = offspring_coordinators[source], offspring_inhibitors[source]
                next_fitness[k, n] = offspring_fitness[source]
    return act, rep, coord, inhib, next_fitness


#: The crowning rule (:func:`cga.state.crown`) compiled as it is, for the compiled generations.
_crown = numba.njit(cache=True)(crown)


@numba.njit(cache=True)
def _conclude(tables, activations, repetitions, coordinators, inhibitors, fitness, offspring_activations,
              offspring_repetitions, offspring_coordinators, offspring_inhibitors, offspring_fitness, targets, traces,
              tail, elite, count, champion_activations, champion_repetitions, champion_coordinators,
              champion_inhibitors, champion_fitness, stalled):
    """Gene-by-Gene Evaluation of the ``targets`` (refined from their ``traces``, evaluated over ``count``
    activations), then :func:`cga.evolution.tell`, in one call: the next genomes and fitness, and the
    champions (updated in place, as is ``stalled``)."""
    picked, genes = targets.shape[0], activations.shape[1]
    refined_activations = np.empty((picked, genes), dtype=np.int64)
    refined_repetitions = np.empty((picked, genes), dtype=np.int64)
    for n in range(picked):
        for g in range(genes):
            refined_activations[n, g] = offspring_activations[targets[n], g]
            refined_repetitions[n, g] = offspring_repetitions[targets[n], g]
    gene_evaluation.refine_rows(refined_activations, refined_repetitions, traces, tail)
    refined_fitness = np.empty(picked, dtype=np.int64)
    play_rows(tables, refined_activations, refined_repetitions, offspring_coordinators[targets],
              offspring_inhibitors[targets], tail, count, refined_fitness, np.full(picked, -1, dtype=np.int64),
              np.zeros((1, 0), dtype=np.int64), np.arange(picked), 0, picked)
    act, rep, coord, inhib, next_fitness = _survivors(
        activations, repetitions, coordinators, inhibitors, fitness, offspring_activations, offspring_repetitions,
        offspring_coordinators, offspring_inhibitors, offspring_fitness, targets, refined_activations,
        refined_repetitions, refined_fitness, elite)
    populations, size = next_fitness.shape
    crowned = np.empty(populations, dtype=np.int64)
    _crown(next_fitness, champion_fitness, stalled, crowned)
    for k in range(populations):
        if crowned[k] >= 0:
            row = k * size + crowned[k]
            for g in range(genes):
                champion_activations[k, g], champion_repetitions[k, g] = act[row, g], rep[row, g]
            champion_coordinators[k], champion_inhibitors[k] = coord[row], inhib[row]
    return act, rep, coord, inhib, next_fitness


@numba.njit(cache=True)
def _distance(tables, activations, repetitions, coordinators, inhibitors, tail, count, k, out):
    """Into ``out[k]``: row ``k``'s movement over ``count`` activations."""
    play_rows(tables, activations, repetitions, coordinators, inhibitors, tail, count, out,
              np.full(activations.shape[0], -1, dtype=np.int64), np.zeros((1, 0), dtype=np.int64),
              np.array([k]), 0, 1)


@numba.njit(cache=True)
def _generations(tables, activations, repetitions, coordinators, inhibitors, fitness, champion_activations,
                 champion_repetitions, champion_coordinators, champion_inhibitors, champion_fitness, stalled,
                 distances, uniforms, segments, count, method, sigma, sigma_factor, tournament_size, tail,
                 gene_crossover, crossover_rate, mutation_rate, affecter_rate, max_repetitions, elite, threads, best,
                 mean, least, distance):
    """:func:`cga.evolution.step` less the restart (none may fall due) for each generation g on each population's block
    ``uniforms[:, g]``; champions, ``stalled`` and ``distances`` are updated in place, each generation's
    statistics written to row g of ``best``, ``mean``, ``least``, ``distance``. Returns the populations after
    them."""
    populations, size = fitness.shape
    picks = np.zeros((populations, 2), dtype=np.int64)
    made = np.zeros((populations, 2), dtype=np.bool_)
    for generation in range(uniforms.shape[1]):
        c_act, c_rep, c_coord, c_inhib = _breed(
            activations, repetitions, coordinators, inhibitors, fitness, uniforms[:, generation], segments, count,
            method, sigma, sigma_factor, tournament_size, tail, gene_crossover, crossover_rate, mutation_rate,
            affecter_rate, max_repetitions, picks, made)
        picked = 0
        for k in range(populations):
            picked += made[k, 0] + made[k, 1]
        targets = np.empty(picked, dtype=np.int64)
        rows = np.full(populations * count, -1, dtype=np.int64)
        n = 0
        for k in range(populations):
            for i in range(2):
                if made[k, i]:
                    targets[n] = k * count + picks[k, i]
                    rows[targets[n]] = n
                    n += 1
        offspring_fitness = np.empty(populations * count, dtype=np.int64)
        traces = np.zeros((max(picked, 1), FITNESS_ACTIVATIONS), dtype=np.int64)
        play_batch(tables, c_act, c_rep, c_coord, c_inhib, tail, FITNESS_ACTIVATIONS, offspring_fitness, rows, traces,
                   threads)
        previous = champion_fitness.copy()
        activations, repetitions, coordinators, inhibitors, fitness = _conclude(
            tables, activations, repetitions, coordinators, inhibitors, fitness, c_act, c_rep, c_coord, c_inhib,
            offspring_fitness, targets, traces[:picked], tail, elite, FITNESS_ACTIVATIONS, champion_activations,
            champion_repetitions, champion_coordinators, champion_inhibitors, champion_fitness, stalled)
        for k in range(populations):
            if champion_fitness[k] != previous[k]:
                _distance(tables, champion_activations, champion_repetitions, champion_coordinators,
                          champion_inhibitors, tail, DISTANCE_ACTIVATIONS, k, distances)
            total = 0
            for i in range(size):
                total += fitness[k, i]
            best[generation, k], mean[generation, k] = champion_fitness[k], total / size
            least[generation, k], distance[generation, k] = fitness[k].min(), distances[k]
    return activations, repetitions, coordinators, inhibitors, fitness


@dataclass(frozen=True)
class History:
    """What :func:`advance` reports per generation made (rows) and population (columns)."""

    best: np.ndarray        #: the champion's fitness
    mean: np.ndarray        #: the population's mean fitness (float)
    least: np.ndarray       #: the population's least fitness
    distance: np.ndarray    #: the champion's distance in 300 activations
    restarts: np.ndarray    #: restarts so far


def advance(robot, config, state, generators, generations, champion_distances):
    """``generations`` generations of ``state``, exactly as that many :func:`cga.evolution.step` calls with
    ``Streams(generators)``, each population's Generator left where they would leave it, given the champions'
    300-activation distances now (:func:`cga.evolution.distances`). Returns the state and its :class:`History`.

    The generations run in compiled code, in stretches no restart can fall inside (a population's stall
    count rises by at most one a generation), on blocks of uniforms drawn in advance: each Generator draws
    the blocks of a whole stretch at once."""
    populations = state.populations
    genes = state.genomes.activations.shape[1]
    segments = _segments(config, genes)
    block = int(segments.sum())
    tables = kernel_tables(robot)
    count = state.size - config.elite
    distances_now = np.array(champion_distances, dtype=np.int64)
    records = [np.empty((generations, populations), dtype=dtype) for dtype in (np.int64, float, np.int64, np.int64)]
    restarts = np.empty((generations, populations), dtype=np.int64)
    done = 0
    while done < generations:
        restarted = restart(robot, config, state, Streams(generators))
        if restarted is not state:
            changed = np.flatnonzero(restarted.champion_fitness != state.champion_fitness)
            if len(changed):
                distances_now[changed] = evaluate(robot, restarted.champions.take(changed), DISTANCE_ACTIVATIONS)
            state = restarted
        made = generations - done
        if config.restart_after:
            made = min(made, config.restart_after - int(state.stalled.max()))
        drawn = np.empty((populations, made, block))
        for row, generator in zip(drawn, generators, strict=True):
            generator.random(out=row)
        genomes, champions = state.genomes, state.champions
        champion_arrays = [a.copy() for a in (champions.activations, champions.repetitions, champions.coordinators,
                                              champions.inhibitors)]
        champion_fitness, stalled = state.champion_fitness.copy(), state.stalled.copy()
        *arrays, fitness = _generations(
            tables, genomes.activations, genomes.repetitions, genomes.coordinators, genomes.inhibitors,
            state.fitness, *champion_arrays, champion_fitness, stalled, distances_now, drawn, segments, count,
            selection.METHODS.index(config.selection), config.scaling == "sigma", float(config.sigma_factor),
            config.tournament_size, genomes.tail_length, float(config.gene_crossover), float(config.crossover_rate),
            float(config.mutation_rate), float(config.affecter_rate), config.max_repetitions, config.elite,
            numba.get_num_threads(), *(r[done:done + made] for r in records))
        restarts[done:done + made] = state.restarts
        state = State(state.generation + made, Genomes(*arrays, genomes.tail_length), fitness,
                      Genomes(*champion_arrays, genomes.tail_length), champion_fitness, stalled, state.restarts)
        done += made
    return state, History(*records, restarts)
