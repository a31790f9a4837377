"""Many CGA generations in compiled code: the fast path of :func:`cga.evolution.step`, which is its reference.

:func:`advance` makes ``n`` generations exactly as ``n`` :func:`cga.evolution.step` calls would: statistics,
genomes, champions and Generator states alike (tests/cga/test_evolution.py checks it in several
configurations). It does so in one compiled call per stretch between restarts, instead of a hundred small
Python and numpy calls per generation; that took the paper experiment from about 20 s to a few.

The kernels run the operators' compiled cores (:func:`cga.selection.select`, :func:`cga.crossover.cross_pairs`,
:func:`cga.mutation.mutate_rows`, :func:`cga.population.repair_rows`, :func:`cga.gene_evaluation.pick_rows`,
:func:`cga.gene_evaluation.refine_rows`) on uniforms drawn in advance. A population's uniforms for one
generation are one block, the numbers :func:`cga.evolution.ask` draws one operator at a time; :class:`Draws`
names each operator's span of it. Genomes travel as tuples ``(activations, repetitions, coordinators,
inhibitors)``, and a :class:`Config` as :class:`Settings`, numbers numba can take.
"""

from dataclasses import dataclass
from typing import NamedTuple

import numba
import numpy as np
from gaitkit.sim.kernel import RUN_MEMO_BITS
from gaitkit.sim.model import DISTANCE_ACTIVATIONS, FITNESS_ACTIVATIONS

from . import crossover, gene_evaluation, mutation, selection
from .evolution import restart
from .fitness import evaluate, kernel_tables, new_memo, play_batch, play_rows
from .population import REPAIR_UNIFORMS, Genomes, repair_rows
from .state import State, crown
from .streams import Streams

__all__ = ["Draws", "History", "Settings", "advance", "run_memo"]


class Settings(NamedTuple):
    """What the kernels need of a :class:`cga.config.Config`, as numbers (numba takes no strings)."""

    count: int                  #: offspring per population: population - elite
    pairs: int                  #: parent pairs per population, (count + 1) // 2
    elite: int
    method: int                 #: the selection method's place in :data:`cga.selection.METHODS`
    sigma: bool                 #: sigma scaling (else window)
    sigma_factor: float
    tournament_size: int
    gene_crossover: float
    crossover_rate: float
    mutation_rate: float
    affecter_rate: float
    tail: int
    cycle: int
    max_repetitions: int
    gene_evaluation: bool
    guard: bool                 #: a refined individual replaces the original only if not less fit
    straight: bool              #: the straight-walking fitness

    @classmethod
    def of(cls, config):
        count = config.population - config.elite
        return cls(count, (count + 1) // 2, config.elite, selection.METHODS.index(config.selection),
                   config.scaling == "sigma", float(config.sigma_factor), config.tournament_size,
                   float(config.gene_crossover), float(config.crossover_rate), float(config.mutation_rate),
                   float(config.affecter_rate), config.tail_length, config.cycle_length, config.max_repetitions,
                   bool(config.gene_evaluation), bool(config.gene_evaluation_guard),
                   bool(config.straight))


class Draws(NamedTuple):
    """Where each operator's uniforms lie in a population's block for one generation: each field a
    ``(start, stop)`` span, in the order :func:`cga.evolution.ask` draws them. The widths come from the
    operators' own declarations, so the block holds exactly the numbers they would draw one call at a time."""

    selection: tuple            #: the parents (:func:`cga.selection.uniforms_needed`)
    kind: tuple                 #: per pair: recombined or copied, gene-by-gene or circular
    ring: tuple                 #: per pair: the circular crossover's points and affecter swaps
    genes: tuple                #: per pair and gene: the gene-by-gene crossover's choices
    affecters: tuple            #: per pair: the gene-by-gene crossover's affecter masks
    mutation: tuple             #: per child (:func:`cga.mutation.uniforms_per_chromosome`)
    repair: tuple               #: per child, needed or not (:data:`cga.population.REPAIR_UNIFORMS`)
    picks: tuple                #: the GBGE picks (:data:`cga.gene_evaluation.PICK_UNIFORMS`; none without GBGE)

    @classmethod
    def layout(cls, config, genes):
        """The spans for ``config``'s populations of ``genes``-gene chromosomes."""
        count = config.population - config.elite
        pairs = (count + 1) // 2
        widths = [selection.uniforms_needed(config.selection, 2 * pairs, config.tournament_size),
                  *(pairs * width for width in crossover.uniforms_per_pair(genes).values()),
                  count * mutation.uniforms_per_chromosome(genes), count * REPAIR_UNIFORMS,
                  gene_evaluation.PICK_UNIFORMS if config.gene_evaluation else 0]
        starts = np.cumsum([0, *widths]).tolist()
        return cls(*zip(starts[:-1], starts[1:], strict=True))

    @property
    def size(self):
        """Uniforms per population per generation."""
        return self[-1][1]


def _arrays(genomes):
    return genomes.activations, genomes.repetitions, genomes.coordinators, genomes.inhibitors


@numba.njit(cache=True, inline="always")
def _span(block, span):
    """One operator's uniforms in a population's block."""
    return block[span[0]:span[1]]


@numba.njit(cache=True)
def _offspring(k, genomes, fitness, block, draws, settings, children, picks, made):
    """:func:`cga.evolution.ask` for population ``k`` on its ``block`` of uniforms: its children into rows
    ``k * count ...`` of ``children``, its GBGE picks into ``picks[k]`` and ``made[k]``."""
    activations, repetitions, coordinators, inhibitors = genomes
    size, genes = fitness.shape[1], activations.shape[1]
    count, pairs, tail = settings.count, settings.pairs, settings.tail
    parents = np.empty(2 * pairs, dtype=np.int64)
    selection.select(fitness[k], _span(block, draws.selection), 2 * pairs, settings.method, settings.sigma,
                     settings.sigma_factor, settings.tournament_size, parents)
    # Copies of each pair's parents, which cross_pairs turns into its children: a_* child one, b_* child two.
    a_act, b_act = np.empty((pairs, genes), dtype=np.int64), np.empty((pairs, genes), dtype=np.int64)
    a_rep, b_rep = np.empty((pairs, genes), dtype=np.int64), np.empty((pairs, genes), dtype=np.int64)
    a_coord, b_coord = np.empty(pairs, dtype=np.int64), np.empty(pairs, dtype=np.int64)
    a_inhib, b_inhib = np.empty(pairs, dtype=np.int64), np.empty(pairs, dtype=np.int64)
    for p in range(pairs):
        a, b = k * size + parents[2 * p], k * size + parents[2 * p + 1]
        for g in range(genes):
            a_act[p, g], a_rep[p, g] = activations[a, g], repetitions[a, g]
            b_act[p, g], b_rep[p, g] = activations[b, g], repetitions[b, g]
        a_coord[p], a_inhib[p] = coordinators[a], inhibitors[a]
        b_coord[p], b_inhib[p] = coordinators[b], inhibitors[b]
    crossover.cross_pairs(a_act, a_rep, a_coord, a_inhib, b_act, b_rep, b_coord, b_inhib,
                          _span(block, draws.kind).reshape(pairs, -1), _span(block, draws.ring).reshape(pairs, -1),
                          _span(block, draws.genes).reshape(pairs, genes, -1),
                          _span(block, draws.affecters).reshape(pairs, -1), tail, settings.gene_crossover,
                          settings.crossover_rate)
    # The first children of the pairs, then the second ones, the first ``count``.
    c_act, c_rep, c_coord, c_inhib = children
    first = k * count
    for n in range(count):
        row, pair = first + n, n % pairs
        if n < pairs:
            for g in range(genes):
                c_act[row, g], c_rep[row, g] = a_act[pair, g], a_rep[pair, g]
            c_coord[row], c_inhib[row] = a_coord[pair], a_inhib[pair]
        else:
            for g in range(genes):
                c_act[row, g], c_rep[row, g] = b_act[pair, g], b_rep[pair, g]
            c_coord[row], c_inhib[row] = b_coord[pair], b_inhib[pair]
    last = first + count
    mutation.mutate_rows(c_act[first:last], c_rep[first:last], c_coord[first:last], c_inhib[first:last],
                         _span(block, draws.mutation).reshape(count, -1), settings.mutation_rate,
                         settings.affecter_rate, settings.max_repetitions)
    repair_rows(c_rep[first:last], _span(block, draws.repair).reshape(count, -1), tail, settings.cycle,
                settings.max_repetitions)
    if settings.gene_evaluation:
        gene_evaluation.pick_rows(_span(block, draws.picks).reshape(1, -1), count, picks[k:k + 1], made[k:k + 1])


@numba.njit(cache=True)
def _targets(picks, made, count):
    """The offspring rows GBGE examines (the picks made, population by population), and for each offspring
    row its place among them (-1: none), where the fitness run records its trace."""
    populations = picks.shape[0]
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
    return targets, rows


@numba.njit(cache=True)
def _elite(fitness, order):
    """Into ``order``: the places of the ``len(order)`` fittest of ``fitness``, fittest first, the first of equals
    first (a stable sort's first ones, as :func:`cga.evolution.tell` takes them), without compiling a sort."""
    taken = np.zeros(fitness.shape[0], dtype=np.bool_)
    for n in range(order.shape[0]):
        best = -1
        for i in range(fitness.shape[0]):
            if not taken[i] and (best < 0 or fitness[i] > fitness[best]):
                best = i
        order[n], taken[best] = best, True


@numba.njit(cache=True)
def _survivors(genomes, fitness, offspring, offspring_fitness, targets, refined, refined_fitness, elite, guard):
    """:func:`cga.evolution.tell` without the crowning: the next populations' genomes and (S, P) fitness,
    given the ``refined`` (activations, repetitions) of the ``targets``."""
    activations, repetitions, coordinators, inhibitors = genomes
    populations, size = fitness.shape
    count = size - elite
    offspring_activations, offspring_repetitions = offspring[0].copy(), offspring[1].copy()
    offspring_coordinators, offspring_inhibitors = offspring[2], offspring[3]
    offspring_fitness = offspring_fitness.copy()
    genes = activations.shape[1]
    # Rows are copied gene by gene throughout: an array assigned to a row would compile numba's shape-mismatch
    # error message (string formatting, about 5 s of the first compile) for a mismatch that cannot happen here.
    for n in range(targets.shape[0]):
        row = targets[n]
        # Gene-by-Gene Evaluation cleans up, so it may not make an individual worse.
        if refined_fitness[n] >= offspring_fitness[row] or not guard:
            for g in range(genes):
                offspring_activations[row, g], offspring_repetitions[row, g] = refined[0][n, g], refined[1][n, g]
            offspring_fitness[row] = refined_fitness[n]
    rows = populations * size
    act, rep = np.empty((rows, genes), dtype=np.int64), np.empty((rows, genes), dtype=np.int64)
    coord, inhib = np.empty(rows, dtype=np.int64), np.empty(rows, dtype=np.int64)
    next_fitness = np.empty((populations, size), dtype=np.int64)
    order = np.empty(elite, dtype=np.int64)
    for k in range(populations):
        _elite(fitness[k], order)
        for n in range(size):
            row = k * size + n
            if n < elite:
                source = k * size + order[n]
                for g in range(genes):
                    act[row, g], rep[row, g] = activations[source, g], repetitions[source, g]
                coord[row], inhib[row] = coordinators[source], inhibitors[source]
                next_fitness[k, n] = fitness[k, order[n]]
            else:
                source = k * count + n - elite
                for g in range(genes):
                    act[row, g], rep[row, g] = offspring_activations[source, g], offspring_repetitions[source, g]
                coord[row], inhib[row] = offspring_coordinators[source], offspring_inhibitors[source]
                next_fitness[k, n] = offspring_fitness[source]
    return (act, rep, coord, inhib), next_fitness


#: The crowning rule (:func:`cga.state.crown`) compiled as it is.
_crown = numba.njit(cache=True)(crown)


@numba.njit(cache=True)
def _conclude(tables, memo, genomes, fitness, offspring, offspring_fitness, targets, traces, settings, champions,
              champion_fitness, stalled):
    """Gene-by-Gene Evaluation of the ``targets`` (refined from their fitness runs' ``traces``, evaluated),
    then :func:`cga.evolution.tell`, in one call: the next genomes and fitness; the champions,
    ``champion_fitness`` and ``stalled`` are updated in place."""
    offspring_activations, offspring_repetitions, offspring_coordinators, offspring_inhibitors = offspring
    picked, genes = targets.shape[0], offspring_activations.shape[1]
    refined_activations = np.empty((picked, genes), dtype=np.int64)
    refined_repetitions = np.empty((picked, genes), dtype=np.int64)
    for n in range(picked):
        for g in range(genes):
            refined_activations[n, g] = offspring_activations[targets[n], g]
            refined_repetitions[n, g] = offspring_repetitions[targets[n], g]
    gene_evaluation.refine_rows(refined_activations, refined_repetitions, traces, settings.tail)
    refined_fitness = np.empty(picked, dtype=np.int64)
    play_rows(tables, memo, 0, refined_activations, refined_repetitions, offspring_coordinators[targets],
              offspring_inhibitors[targets], settings.tail, FITNESS_ACTIVATIONS, settings.straight, refined_fitness,
              np.full(picked, -1, dtype=np.int64), np.zeros((1, 0), dtype=np.int64), np.arange(picked), 0, picked)
    survivors, next_fitness = _survivors(genomes, fitness, offspring, offspring_fitness, targets,
                                         (refined_activations, refined_repetitions), refined_fitness, settings.elite,
                                         settings.guard)
    populations, size = next_fitness.shape
    crowned = np.empty(populations, dtype=np.int64)
    _crown(next_fitness, champion_fitness, stalled, crowned)
    act, rep, coord, inhib = survivors
    champion_activations, champion_repetitions, champion_coordinators, champion_inhibitors = champions
    for k in range(populations):
        if crowned[k] >= 0:
            row = k * size + crowned[k]
            for g in range(genes):
                champion_activations[k, g], champion_repetitions[k, g] = act[row, g], rep[row, g]
            champion_coordinators[k], champion_inhibitors[k] = coord[row], inhib[row]
    return survivors, next_fitness


@numba.njit(cache=True)
def _distance(tables, memo, genomes, tail, k, out):
    """Into ``out[k]``: row ``k``'s movement over the distance run's activations."""
    activations, repetitions, coordinators, inhibitors = genomes
    play_rows(tables, memo, 0, activations, repetitions, coordinators, inhibitors, tail, DISTANCE_ACTIVATIONS, False,
              out,
              np.full(activations.shape[0], -1, dtype=np.int64), np.zeros((1, 0), dtype=np.int64),
              np.array([k]), 0, 1)


@numba.njit(cache=True)
def _generations(tables, memo, genomes, fitness, champions, champion_fitness, stalled, distances, uniforms, draws,
                 settings, threads, history):
    """:func:`cga.evolution.step` less the restart (none may fall due) for each generation ``g`` on each
    population ``k``'s block ``uniforms[k, g]``. The champions, ``champion_fitness``, ``stalled`` and the
    champions' ``distances`` are updated in place, and each generation's statistics written to row ``g`` of
    the arrays in ``history`` (best, mean, least, distance). Returns the genomes and fitness after them."""
    best, mean, least, distance = history
    populations, size = fitness.shape
    count, genes = settings.count, genomes[0].shape[1]
    picks = np.zeros((populations, 2), dtype=np.int64)
    made = np.zeros((populations, 2), dtype=np.bool_)
    for generation in range(uniforms.shape[1]):
        offspring = (np.empty((populations * count, genes), dtype=np.int64),
                     np.empty((populations * count, genes), dtype=np.int64),
                     np.empty(populations * count, dtype=np.int64), np.empty(populations * count, dtype=np.int64))
        for k in range(populations):
            _offspring(k, genomes, fitness, uniforms[k, generation], draws, settings, offspring, picks, made)
        targets, rows = _targets(picks, made, count)
        offspring_fitness = np.empty(populations * count, dtype=np.int64)
        traces = np.zeros((max(targets.shape[0], 1), FITNESS_ACTIVATIONS), dtype=np.int64)
        play_batch(tables, memo, offspring[0], offspring[1], offspring[2], offspring[3], settings.tail,
                   FITNESS_ACTIVATIONS, settings.straight, offspring_fitness, rows, traces, threads)
        previous = champion_fitness.copy()
        genomes, fitness = _conclude(tables, memo, genomes, fitness, offspring, offspring_fitness, targets,
                                     traces[:targets.shape[0]], settings, champions, champion_fitness, stalled)
        for k in range(populations):
            if champion_fitness[k] != previous[k]:
                _distance(tables, memo, champions, settings.tail, k, distances)
            total = 0
            for i in range(size):
                total += fitness[k, i]
            best[generation, k], mean[generation, k] = champion_fitness[k], total / size
            least[generation, k], distance[generation, k] = fitness[k].min(), distances[k]
    return genomes, fitness


@dataclass(frozen=True)
class History:
    """What :func:`advance` reports per generation made (rows) and population (columns)."""

    best: np.ndarray        #: the champion's fitness
    mean: np.ndarray        #: the population's mean fitness (float)
    least: np.ndarray       #: the population's least fitness
    distance: np.ndarray    #: the champion's distance in 300 activations
    restarts: np.ndarray    #: restarts so far


def run_memo():
    """A memo for :func:`advance` calls on one robot (one lane per thread)."""
    return new_memo(numba.get_num_threads(), RUN_MEMO_BITS)


def advance(robot, config, state, generators, generations, champion_distances, memo=None):
    """``generations`` generations of ``state``, exactly as that many :func:`cga.evolution.step` calls with
    ``Streams(generators)``, each population's Generator left where they would leave it, given the champions'
    300-activation distances now (:func:`cga.evolution.distances`). Returns the state and its :class:`History`.
    ``memo`` (:func:`run_memo`), if given, must have been used only with ``robot``: a caller keeps one over
    the calls of a run.

    The generations run in compiled code, in stretches no restart can fall inside (a population's stall
    count rises by at most one a generation), on blocks of uniforms drawn in advance: each Generator draws
    the blocks of a whole stretch at once, which are the numbers ``step`` would draw generation after
    generation."""
    populations = state.populations
    draws = Draws.layout(config, state.genomes.activations.shape[1])
    settings = Settings.of(config)
    tables = kernel_tables(robot)
    # One memo of the model's plays for the whole call at least: later generations replay most of what earlier
    # ones played.
    memo = run_memo() if memo is None else memo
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
        drawn = np.empty((populations, made, draws.size))
        for row, generator in zip(drawn, generators, strict=True):
            generator.random(out=row)
        champions = tuple(a.copy() for a in _arrays(state.champions))
        champion_fitness, stalled = state.champion_fitness.copy(), state.stalled.copy()
        genomes, fitness = _generations(tables, memo, _arrays(state.genomes), state.fitness, champions,
                                        champion_fitness, stalled, distances_now, drawn, draws, settings,
                                        numba.get_num_threads(), tuple(r[done:done + made] for r in records))
        restarts[done:done + made] = state.restarts
        state = State(state.generation + made, Genomes(*genomes, config.tail_length), fitness,
                      Genomes(*champions, config.tail_length), champion_fitness, stalled, state.restarts)
        done += made
    return state, History(*records, restarts)
