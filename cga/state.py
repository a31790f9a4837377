"""S populations evolved side by side, as one immutable :class:`State`, and the one rule that crowns a champion.

A population's champion is the fittest individual it has had so far. It lives outside the population, so it
outlives restarts and, with no elite, a generation that loses it. :func:`crown` is the rule, written as plain
integer loops over arrays: :meth:`State.crowned` runs it as Python, and the compiled generations
(:mod:`cga.compiled`) compile it as it is, so the two cannot drift apart.
"""

from dataclasses import dataclass

import numpy as np

from .population import Genomes

__all__ = ["State", "crown"]


def crown(fitness, champion_fitness, stalled, crowned):
    """In place, for each population ``k`` of (S, P) ``fitness``: if its best individual now (the first of
    equals) is fitter than its champion, ``champion_fitness[k]`` becomes that fitness, ``stalled[k]`` 0, and
    ``crowned[k]`` the individual's index; otherwise ``stalled[k]`` rises by one and ``crowned[k]`` is -1.

    Strictly fitter: an equal newcomer does not dethrone the champion, so the champion is the first of
    equals to appear, and ``stalled`` counts the generations that found nothing better.
    """
    for k in range(fitness.shape[0]):
        best = 0
        for i in range(1, fitness.shape[1]):
            if fitness[k, i] > fitness[k, best]:
                best = i
        if fitness[k, best] > champion_fitness[k]:
            champion_fitness[k] = fitness[k, best]
            stalled[k] = 0
            crowned[k] = best
        else:
            stalled[k] += 1
            crowned[k] = -1


@dataclass(frozen=True)
class State:
    """``S`` populations of ``P`` after ``generation`` generations: genomes (S * P rows, population by
    population) and fitness (S, P); per population its champion (the best individual so far, the first of
    equals to appear), the champion's fitness, the generations since the champion last changed, and the
    restarts so far (each (S,) or S rows)."""

    generation: int
    genomes: Genomes
    fitness: np.ndarray
    champions: Genomes
    champion_fitness: np.ndarray
    stalled: np.ndarray
    restarts: np.ndarray

    @classmethod
    def crowned(cls, generation, genomes, fitness, previous=None):
        """A state of ``genomes`` and ``fitness`` whose champions are ``previous``'s, each replaced where its
        population now holds a fitter individual (:func:`crown`). ``previous`` None: each population's best
        now is its champion, nothing stalled or restarted."""
        populations, size = fitness.shape
        if previous is None:
            # No champion yet: one below every fitness (a movement in subunits never reaches the int64
            # minimum), so each population crowns its best now and starts unstalled.
            champions = genomes.take(np.arange(populations) * size)
            champion_fitness = np.full(populations, np.iinfo(np.int64).min)
            stalled, restarts = np.zeros(populations, dtype=np.int64), np.zeros(populations, dtype=np.int64)
        else:
            champions, restarts = previous.champions, previous.restarts
            champion_fitness, stalled = previous.champion_fitness.copy(), previous.stalled.copy()
        crowned = np.empty(populations, dtype=np.int64)
        crown(fitness, champion_fitness, stalled, crowned)
        won = np.flatnonzero(crowned >= 0)
        if len(won):
            # Rows of [champions; genomes]: each population's own champion, or the individual it crowned.
            rows = np.arange(populations)
            rows[won] = populations + won * size + crowned[won]
            champions = Genomes.concatenate([champions, genomes]).take(rows)
        return cls(generation, genomes, fitness, champions, champion_fitness, stalled, restarts)

    @property
    def populations(self):
        return self.fitness.shape[0]

    @property
    def size(self):
        return self.fitness.shape[1]

    def best(self):
        """Row of each population's fittest individual now (the first of equals), shape (S,)."""
        return np.arange(self.populations) * self.size + np.argmax(self.fitness, axis=1)

    def population(self, k):
        """Population ``k`` alone."""
        return State(self.generation, self.genomes.take(np.arange(k * self.size, (k + 1) * self.size)),
                     self.fitness[k:k + 1], self.champions.take([k]), self.champion_fitness[k:k + 1],
                     self.stalled[k:k + 1], self.restarts[k:k + 1])

    @staticmethod
    def stack(states):
        """Populations of several states (of one generation and size) as one state."""
        return State(states[0].generation, Genomes.concatenate([s.genomes for s in states]),
                     np.concatenate([s.fitness for s in states]), Genomes.concatenate([s.champions for s in states]),
                     *(np.concatenate([getattr(s, name) for s in states])
                       for name in ("champion_fitness", "stalled", "restarts")))
