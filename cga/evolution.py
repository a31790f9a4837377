"""One CGA generation as the public operators composed, on immutable states: the readable reference.

After evosax's init / ask / tell, and meant to read like DEAP's ``eaSimple`` loop, but with no global random
state: ``rng`` is a ``numpy.random.Generator`` for one population or a :class:`cga.streams.Streams` of one per
population, and every random choice of a population comes from its own Generator, so it evolves identically
alone or among others. A :class:`cga.state.State` holds ``S`` populations stacked (``S = 1`` for one), which
each operator handles in one call.

* :func:`init`: random populations, evaluated, each one's best crowned its champion;
* :func:`restart`: a population stalled for ``restart_after`` generations starts again from random individuals;
* :func:`ask`: select parents, recombine, mutate, repair, pick the individuals for Gene-by-Gene Evaluation;
* :func:`tell`: keep each refined individual that is not worse, then elite + offspring, and crown;
* :func:`step`: restart, ask, evaluate, Gene-by-Gene Evaluation, tell.

Runs do not call :func:`step`: :func:`cga.compiled.advance` makes the same generations in compiled code,
tested to give exactly what step after step gives. A change to a generation is made here first, and the
compiled path must follow it.
"""

from dataclasses import dataclass, replace

import numpy as np
from gaitkit.sim.model import DISTANCE_ACTIVATIONS

from . import crossover, gene_evaluation, mutation, selection
from .config import Config
from .fitness import evaluate
from .population import Genomes, random_genomes, repair
from .state import State
from .streams import Streams

__all__ = ["Config", "Proposal", "State", "ask", "distances", "init", "rescored", "restart", "step", "tell"]


@dataclass(frozen=True)
class Proposal:
    """What :func:`ask` proposes: the offspring (S * (P - elite) rows, population by population) and the
    offspring rows that Gene-by-Gene Evaluation examines."""

    offspring: Genomes
    targets: np.ndarray


def _count(rng):
    return len(rng) if isinstance(rng, Streams) else 1


def init(robot, config, rng):
    """Generation 0: random populations (every field uniform in its range), evaluated."""
    populations = _count(rng)
    genomes = random_genomes(config.layout, populations * config.population, rng)
    return State.crowned(0, genomes, evaluate(robot, genomes, straight=config.straight).reshape(populations,
                                                                                             config.population))


def restart(robot, config, state, rng):
    """``state`` with every population stalled for ``config.restart_after`` generations replaced by random
    individuals (evaluated; its champion kept unless one of them is fitter, its stall count reset). Only the
    restarted populations draw."""
    if not config.restart_after:
        return state
    due = np.flatnonzero(state.stalled >= config.restart_after)
    if not len(due):
        return state
    streams = rng.subset(due) if isinstance(rng, Streams) else rng
    fresh = random_genomes(config.layout, len(due) * state.size, streams)
    fresh_fitness = evaluate(robot, fresh, straight=config.straight).reshape(len(due), state.size)
    parts = [state.population(k) for k in range(state.populations)]
    for i, k in enumerate(due):
        old = parts[k]
        crowned = State.crowned(old.generation, fresh.take(np.arange(i * state.size, (i + 1) * state.size)),
                                fresh_fitness[i:i + 1], old)
        parts[k] = replace(crowned, stalled=old.stalled * 0, restarts=old.restarts + 1)
    return State.stack(parts)


def _parents(fitness, count, config, rng):
    """``count`` parents per population, as indices into each population (S, count)."""
    if config.selection == "tournament":
        return selection.tournament(fitness, count, rng, config.tournament_size)
    spin = selection.universal if config.selection == "universal" else selection.proportional
    return spin(fitness, count, rng, config.scaling, config.sigma_factor)


def ask(state, config, rng):
    """Select parents in pairs, recombine each pair, mutate each child, repair empty cycles, and pick the
    children for Gene-by-Gene Evaluation: ``population - elite`` children per population.

    The operators draw from ``rng`` in this order, each population from its own Generator; the compiled
    generations take the same numbers from one block, each operator's span named in :class:`cga.compiled.Draws`.
    """
    populations, size = state.fitness.shape
    count = size - config.elite
    pairs = (count + 1) // 2                    # an odd count drops the last pair's second child
    offset = np.arange(populations)[:, None]
    parents = _parents(state.fitness, 2 * pairs, config, rng) + offset * size
    first, second = crossover.recombine(state.genomes.take(parents[:, 0::2].ravel()),
                                        state.genomes.take(parents[:, 1::2].ravel()), rng, config.gene_crossover,
                                        config.crossover_rate)
    # Each population's children: the first children of its pairs, then the second ones, the first ``count``.
    n = np.arange(count)
    rows = (n >= pairs) * populations * pairs + offset * pairs + n % pairs
    children = Genomes.concatenate([first, second]).take(rows.ravel())
    children = mutation.mutate(children, config.layout, config.mutation_rate, rng, config.affecter_rate)
    children = repair(children, config.layout, rng)
    if not config.gene_evaluation:
        return Proposal(children, np.zeros(0, dtype=np.int64))
    picks, made = gene_evaluation.pick(populations, count, rng)
    return Proposal(children, (picks + offset * count)[made])


def tell(state, config, proposal, fitness, refined=None, refined_fitness=None):
    """The next populations: each one's elite from ``state`` (its fittest, the first of equals first), then its
    offspring of ``fitness``, each refined target (``refined``, of ``refined_fitness``, one per
    ``proposal.targets``) in place of its original unless it is worse; the champions crowned."""
    populations, size = state.fitness.shape
    count = size - config.elite
    offspring, fitness = proposal.offspring, np.array(fitness, dtype=np.int64)
    if refined is not None:
        # Gene-by-Gene Evaluation cleans up, so with the guard (ours) it may not make an individual worse.
        refined_fitness = np.asarray(refined_fitness, dtype=np.int64)
        kept = refined_fitness >= fitness[proposal.targets]
        if not config.gene_evaluation_guard:
            kept = np.ones_like(kept)
        rows = proposal.targets[kept]
        activations, repetitions = offspring.activations.copy(), offspring.repetitions.copy()
        activations[rows], repetitions[rows] = refined.activations[kept], refined.repetitions[kept]
        offspring = Genomes(activations, repetitions, offspring.coordinators, offspring.inhibitors,
                            offspring.tail_length)
        fitness[rows] = refined_fitness[kept]
    elite = np.argsort(-state.fitness, axis=1, kind="stable")[:, :config.elite]
    # Rows of [state's genomes; offspring]: each population's elite, then its offspring.
    rows = np.concatenate([elite + np.arange(populations)[:, None] * size,
                           populations * size + np.arange(populations * count).reshape(populations, count)], axis=1)
    genomes = Genomes.concatenate([state.genomes, offspring]).take(rows.ravel())
    next_fitness = np.concatenate([np.take_along_axis(state.fitness, elite, axis=1),
                                   fitness.reshape(populations, count)], axis=1)
    return State.crowned(state.generation + 1, genomes, next_fitness, state)


def step(robot, config, state, rng):
    """One generation of every population in ``state``: restart the stalled ones, ask, evaluate the offspring,
    Gene-by-Gene Evaluation of the targets (refined from their fitness runs' per-activation movement, then
    evaluated), tell."""
    state = restart(robot, config, state, rng)
    proposal = ask(state, config, rng)
    fitness, traces = evaluate(robot, proposal.offspring, trace=proposal.targets, straight=config.straight)
    refined = gene_evaluation.refine(proposal.offspring.take(proposal.targets), traces)
    return tell(state, config, proposal, fitness, refined, evaluate(robot, refined, straight=config.straight))


def rescored(robot, config, state):
    """``state`` on another model of the robot (anytime learning refits it): every individual's and champion's
    fitness evaluated on ``robot``, each population's champion replaced where its population now holds a fitter
    individual, and no population stalled (a stall counts generations without progress on one model)."""
    fitness = evaluate(robot, state.genomes, straight=config.straight).reshape(state.fitness.shape)
    champions = replace(state, champion_fitness=evaluate(robot, state.champions, straight=config.straight))
    crowned = State.crowned(state.generation, state.genomes, fitness, champions)
    return replace(crowned, stalled=crowned.stalled * 0)


def distances(robot, state):
    """Each population's champion's distance in 300 activations (subunits)."""
    return evaluate(robot, state.champions, DISTANCE_ACTIVATIONS)
