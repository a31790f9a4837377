"""A run: several independent populations evolved side by side, with per-generation statistics and snapshots.

:class:`Run` drives the pure :func:`cga.evolution.step`; it owns each population's Generator (seeded from
the population's seed) and records, for every generation from 0 (the random start) on, the champion's fitness
(the best so far), the mean and least fitness of the population now, the champion's distance in 300
activations and the restarts so far, and at each snapshot generation the champion.
"""

from dataclasses import dataclass, field

import numpy as np

from sim.model import DISTANCE_ACTIVATIONS

from . import evolution
from .fitness import evaluate
from .streams import Streams

__all__ = ["Population", "Run", "Snapshot", "Stats"]


@dataclass(frozen=True)
class Stats:
    """One generation of one population."""

    generation: int
    best_fitness: int       #: the champion's: the best so far, over restarts
    mean_fitness: float     #: of the population now
    min_fitness: int        #: of the population now
    best_distance: int      #: the champion's, subunits in 300 activations
    restarts: int           #: restarts of the population so far


@dataclass(frozen=True)
class Snapshot:
    """The champion (best individual so far) of a population at one generation."""

    generation: int
    chromosome: object      #: :class:`cga.chromosome.Chromosome`
    fitness: int            #: subunits in 100 activations
    distance: int           #: subunits in 300 activations


@dataclass(frozen=True)
class Population:
    """One population's records: its seed, its Generator's state as of the run's current generation, and
    its statistics and snapshots so far (never mutated)."""

    seed: int
    rng_state: dict             #: ``bit_generator.state`` of the population's Generator
    stats: tuple = ()           #: :class:`Stats` for generations 0, 1, ...
    snapshots: dict = field(default_factory=dict)   #: generation -> :class:`Snapshot`


class Run:
    """Populations evolving under one config on one robot; :meth:`advance` runs one generation of all.

    ``state`` is the stacked :class:`cga.evolution.State`, ``populations`` the per-population records. Both
    are replaced together in one assignment per generation, so an interrupted run is the run as of its last
    completed generation (the Generators are reset from the recorded states before each generation).
    """

    def __init__(self, robot, config, state, populations):
        self.robot = robot
        self.config = config
        self._committed = (state, tuple(populations))
        self._generators = []
        for population in self.populations:
            generator = np.random.Generator(np.random.PCG64())
            generator.bit_generator.state = population.rng_state
            self._generators.append(generator)

    @property
    def state(self):
        return self._committed[0]

    @property
    def populations(self):
        return self._committed[1]

    @classmethod
    def start(cls, robot, config, seeds):
        """Generation 0 of one population per seed (each with ``numpy.random.default_rng(seed)``)."""
        generators = [np.random.default_rng(seed) for seed in seeds]
        state = evolution.init(robot, config, Streams(generators))
        populations = [Population(int(seed), g.bit_generator.state) for seed, g in zip(seeds, generators, strict=True)]
        run = cls(robot, config, state, populations)
        run._committed = (state, run._recorded(state, run.populations))
        return run

    def population_run(self, k):
        """Population ``k`` alone, as a one-population run (for its own output directory)."""
        return Run(self.robot, self.config, self.state.population(k), [self.populations[k]])

    @property
    def generation(self):
        """Generations completed."""
        return self.state.generation

    @property
    def done(self):
        return self.generation >= self.config.generations

    def best(self, k=0):
        """The champion of population ``k`` as of the current generation, as a :class:`Snapshot`."""
        return Snapshot(self.generation, self.state.champions.chromosome(k), int(self.state.champion_fitness[k]),
                        self.populations[k].stats[-1].best_distance)

    def advance(self):
        """One generation of every population."""
        for generator, population in zip(self._generators, self.populations, strict=True):
            generator.bit_generator.state = population.rng_state
        state = evolution.step(self.robot, self.config, self.state, Streams(self._generators))
        populations = [Population(p.seed, g.bit_generator.state, p.stats, p.snapshots)
                       for p, g in zip(self.populations, self._generators, strict=True)]
        self._committed = (state, self._recorded(state, populations, self.state))

    def _recorded(self, state, populations, previous=None):
        """``populations`` with ``state``'s statistics (and snapshots) added."""
        champions = state.champions
        distances = [None] * len(populations)
        if previous is not None:
            # A champion is only ever replaced by a fitter one, so an unchanged fitness is an unchanged
            # champion, which keeps its distance.
            for k in np.flatnonzero(state.champion_fitness == previous.champion_fitness):
                distances[k] = populations[k].stats[-1].best_distance
        fresh = [k for k, d in enumerate(distances) if d is None]
        if fresh:
            for k, d in zip(fresh, evaluate(self.robot, champions.take(fresh), DISTANCE_ACTIVATIONS).tolist(),
                            strict=True):
                distances[k] = d
        recorded = []
        maxima, means, minima = (state.champion_fitness.tolist(), state.fitness.mean(axis=1).tolist(),
                                 state.fitness.min(axis=1).tolist())
        restarts = state.restarts.tolist()
        for k, population in enumerate(populations):
            stats = Stats(state.generation, maxima[k], means[k], minima[k], distances[k], restarts[k])
            snapshots = population.snapshots
            if state.generation in self.config.snapshots:
                snapshot = Snapshot(state.generation, champions.chromosome(k), stats.best_fitness, distances[k])
                snapshots = {**snapshots, state.generation: snapshot}
            # Population(...) rather than dataclasses.replace: this runs for every population every generation.
            recorded.append(Population(population.seed, population.rng_state, (*population.stats, stats), snapshots))
        return tuple(recorded)

    def run(self, progress=None, every=None, on_checkpoint=None):
        """Advance to the configured generation count.

        ``progress(run)`` is called after each generation; ``on_checkpoint(run)`` every ``every`` generations.
        """
        while not self.done:
            self.advance()
            if progress is not None:
                progress(self)
            if on_checkpoint is not None and every and self.generation % every == 0:
                on_checkpoint(self)
        return self
