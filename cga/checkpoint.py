"""Checkpoints: a :class:`cga.run.Run` as JSON, complete enough that a resumed run ends byte-identically.

A checkpoint holds the config, the robot's identity, and for each population its seed, its Generator's
bit-generator state, the current chromosomes and fitness, its champion, stall count and restarts, and the
statistics and snapshots so far.

Since version 3 a checkpoint carries ``digest``, the SHA-256 of the rest of its content (canonical JSON), and
:func:`loads` trusts nothing it has not checked: the digest, every field's type and range, the statistics and
snapshots against the generation, and the fitness and distance of every champion and snapshot, evaluated
again on the robot. The digest catches a damaged or hand-edited file; the evaluation catches a forged fitness
even where the digest was recomputed. Versions 1 and 2 (no digest) are still read, with the other checks.

Version 4 adds ``anytime``, the rounds of an anytime-learning run (:mod:`cga.anytime`): the true robot's walks
and each refitted model. The state is then checked on the model in force at its generation, and each snapshot
on the one in force at its own; ``robot`` stays the robot file the run started from.
"""

import dataclasses
import json

import numpy as np
from gaitkit.sim import model
from gaitkit.sim.activation import ACTIVATION_MASK
from gaitkit.sim.files import content_digest

from .anytime import AnytimeError, Learner
from .chromosome import COORDINATOR_MASK, INHIBITOR_MASK, parse_chromosome
from .config import Config
from .expansion import expand
from .fitness import evaluate
from .population import Genomes
from .run import Population, Run, Snapshot, Stats
from .state import State

__all__ = ["FORMAT", "VERSION", "CheckpointError", "digest", "dumps", "loads", "robot_identity"]

FORMAT = "gaitkit-evolve-checkpoint"
VERSION = 4


class CheckpointError(ValueError):
    """A checkpoint that cannot be trusted: ``field`` names the part (or None), ``problem`` says why."""

    def __init__(self, field, problem):
        super().__init__(f"{field}: {problem}" if field else problem)
        self.field = field
        self.problem = problem


#: ``sha256:HEX`` of a checkpoint document without its ``digest`` key (one rule for every gaitkit file).
digest = content_digest


def _reject_constant(name):
    raise CheckpointError(None, f"not a finite number: {name}")


def _integer(value, field, low=None, high=None):
    if isinstance(value, bool) or not isinstance(value, int):
        raise CheckpointError(field, f"must be an integer, got {value!r}")
    if (low is not None and value < low) or (high is not None and value > high):
        raise CheckpointError(field, f"must lie in {low}..{high}, got {value}")
    return value


def robot_identity(robot):
    """The robot as output files record it: its file, and the model profile the run used (a ``--model``
    override leaves the file, and so its digest, as it is)."""
    return {"name": robot.name, "source": robot.source, "sha256": robot.digest, "model": robot.profile}


def _snapshot_json(snapshot):
    return {"generation": snapshot.generation, "chromosome": snapshot.chromosome.to_json(),
            "fitness": snapshot.fitness, "distance": snapshot.distance}


def _genomes_json(genomes):
    return {"activations": genomes.activations.tolist(), "repetitions": genomes.repetitions.tolist(),
            "coordinators": genomes.coordinators.tolist(), "inhibitors": genomes.inhibitors.tolist()}


def _genomes(data, layout, name):
    genomes = Genomes(np.array(data["activations"]), np.array(data["repetitions"]), np.array(data["coordinators"]),
                      np.array(data["inhibitors"]), layout.tail_length)
    if genomes.activations.shape[1] != layout.genes:
        raise ValueError(f"{name}: {genomes.activations.shape[1]} genes, the config's layout has {layout.genes}")
    for field, values, high in (("activations", genomes.activations, ACTIVATION_MASK),
                                ("repetitions", genomes.repetitions, layout.max_repetitions),
                                ("coordinators", genomes.coordinators, COORDINATOR_MASK),
                                ("inhibitors", genomes.inhibitors, INHIBITOR_MASK)):
        if values.size and not (values.min() >= 0 and values.max() <= high):
            raise ValueError(f"{name}.{field}: values must lie in 0..{high}")
    if len(genomes) and (genomes.cycle_repetitions.sum(axis=1) == 0).any():
        raise ValueError(f"{name}: a chromosome's cycle expands to no activation")
    return genomes


def _stalled(best_fitness):
    """Generations since the best fitness last rose, from the per-generation bests."""
    last = 0
    for generation in range(1, len(best_fitness)):
        if best_fitness[generation] > best_fitness[generation - 1]:
            last = generation
    return len(best_fitness) - 1 - last


def dumps(run, extra=None):
    """The checkpoint text of ``run``; ``extra`` (a dict) is stored alongside, e.g. the tool version."""
    state = run.state
    learner = run.learner
    document = {
        "format": FORMAT, "version": VERSION, "generation": run.generation, "config": run.config.to_json(),
        "robot": robot_identity(run.robot if learner is None else learner.start), "extra": extra or {},
        "state": {**_genomes_json(state.genomes), "fitness": state.fitness.tolist(),
                  "champions": _genomes_json(state.champions), "champion_fitness": state.champion_fitness.tolist(),
                  "stalled": state.stalled.tolist(), "restarts": state.restarts.tolist()},
        "populations": [{
            "seed": p.seed,
            "rng": p.rng_state,
            "stats": [[s.generation, s.best_fitness, s.mean_fitness, s.min_fitness, s.best_distance, s.restarts]
                      for s in p.stats],
            "snapshots": [_snapshot_json(s) for s in p.snapshots.values()],
        } for p in run.populations],
    }
    if learner is not None:
        document["anytime"] = learner.to_json()
    document["digest"] = digest(document)
    return json.dumps(document) + "\n"


def sealed_document(text, unsealed=False):
    """The JSON document of checkpoint text after the checks that need nothing else: its format, its version and
    its digest (so nothing in it is believed before the digest is). Raises :class:`CheckpointError`, or
    ``ValueError`` for text that is not JSON; a version without a digest only if ``unsealed`` (see :func:`loads`)."""
    document = json.loads(text, parse_constant=_reject_constant)
    if not isinstance(document, dict):
        raise CheckpointError(None, "expected a JSON object")
    version = document.get("version")
    if document.get("format") != FORMAT or version not in (1, 2, 3, VERSION):
        raise CheckpointError(None, f"not a version-1 to version-{VERSION} {FORMAT} file")
    if version < 3 and not unsealed:
        raise CheckpointError("version", f"{version} has no digest, so its content cannot be checked; resume it "
                                         "with --trust-unsealed if you trust the file")
    if version >= 3 and document.get("digest") != digest(document):
        raise CheckpointError("digest", "does not match the content: the checkpoint was edited or damaged")
    return document


def loads(text, robot, source="<checkpoint>", unsealed=False, walker=None):
    """A :class:`Run` (and the parsed document) from checkpoint text, on ``robot`` (whose digest the caller
    checks); an anytime-learning run's learner walks on ``walker`` (the true robot), which it then needs.
    Raises :class:`CheckpointError` for content that fails a check, and ``ValueError``, ``KeyError``, ``TypeError``
    (or another of :data:`MALFORMED`) for a malformed checkpoint. A checkpoint of version 1 or 2 carries no
    digest: its settings and statistics cannot be checked (any file can claim those versions), so it is refused
    unless ``unsealed`` says the caller trusts it."""
    document = sealed_document(text, unsealed)
    version = document["version"]
    data = document["state"]
    if version == 1:
        # Before restarts: the run goes on without them, as it began, and its champions are the populations'
        # best now (with elitism, the best so far).
        config = Config.from_json({**document["config"], "restart_after": 0})
    else:
        config = Config.from_json(document["config"])
    generation = _integer(document["generation"], "generation", 0, config.generations)
    learner = None
    if "anytime" in document:
        if walker is None:
            raise CheckpointError("anytime", "is an anytime-learning run: it needs its true robot to go on")
        if len(document["populations"]) != 1:
            raise CheckpointError("anytime", "anytime learning runs one population")
        try:
            learner = Learner.from_json(document["anytime"], robot, walker, int(document["populations"][0]["seed"]),
                                        generation)
        except AnytimeError as exc:
            raise CheckpointError(exc.field, exc.problem) from None
    genomes = _genomes(data, config.layout, "state")
    fitness = np.array(data["fitness"], dtype=np.int64)
    count = len(document["populations"])
    if fitness.shape != (count, config.population) or len(genomes) != count * config.population:
        raise ValueError(f"fitness of shape {fitness.shape} does not match the populations")
    if version == 1:
        stalled = [_stalled([row[1] for row in p["stats"]]) for p in document["populations"]]
        state = dataclasses.replace(State.crowned(generation, genomes, fitness),
                                    stalled=np.array(stalled, dtype=np.int64))
    else:
        counters = (np.array(data[name], dtype=np.int64) for name in ("champion_fitness", "stalled", "restarts"))
        state = State(generation, genomes, fitness,
                      _genomes(data["champions"], config.layout, "state.champions"), *counters)
        for name in ("champion_fitness", "stalled", "restarts"):
            if getattr(state, name).shape != (count,) or len(state.champions) != count:
                raise ValueError(f"{name} does not match the {count} populations")
    populations = []
    for p in document["populations"]:
        rows = [row if version > 1 else [*row, 0] for row in p["stats"]]
        stats = tuple(Stats(int(g), int(b), float(m), int(n), int(d), int(r)) for g, b, m, n, d, r in rows)
        snapshots = {int(s["generation"]): Snapshot(int(s["generation"]), parse_chromosome(s["chromosome"], source),
                                                    int(s["fitness"]), int(s["distance"]))
                     for s in p["snapshots"]}
        populations.append(Population(int(p["seed"]), p["rng"], stats, snapshots))
    if learner is not None:
        try:
            learner.check(generation, config.generations)
        except AnytimeError as exc:
            raise CheckpointError(exc.field, exc.problem) from None
    model_at = (lambda g: robot) if learner is None else learner.model_at
    _check_records(model_at, config, state, populations)
    run = Run(model_at(generation), config, state, populations)
    if learner is not None:
        run.learner = learner
        try:
            learner.resume(run)
        except AnytimeError as exc:
            raise CheckpointError(exc.field, exc.problem) from None
    return run, document


MALFORMED = (ValueError, KeyError, TypeError, AttributeError, IndexError, OverflowError)


def _check_records(model_at, config, state, populations):
    """The statistics and snapshots agree with the generation, and the population's, the champions' and the
    snapshots' fitness and distance with the robot in force at their generation, ``model_at(generation)``
    (evaluated again: a recorded number is a claim, not a fact)."""
    generation = state.generation
    robot = model_at(generation)
    snapshot_generations = [g for g in config.snapshots if g <= generation]
    # The population's fitness too: selection and the next champion are made from it.
    evaluated = evaluate(robot, state.genomes, straight=config.straight).reshape(state.fitness.shape)
    if not (evaluated == state.fitness).all():
        k, i = (int(n) for n in np.argwhere(evaluated != state.fitness)[0])
        raise CheckpointError(f"state.fitness[{k}][{i}]", f"recorded {int(state.fitness[k, i])}, the individual's "
                                                          f"is {int(evaluated[k, i])}")
    champion_fitness = evaluate(robot, state.champions, straight=config.straight)
    champion_distance = evaluate(robot, state.champions, model.DISTANCE_ACTIVATIONS)
    for k, population in enumerate(populations):
        name = f"populations[{k}]"
        if [s.generation for s in population.stats] != list(range(generation + 1)):
            raise CheckpointError(f"{name}.stats", f"must have one row for each generation 0..{generation}")
        last = population.stats[-1]
        if not (last.best_fitness == state.champion_fitness[k] == champion_fitness[k]
                and last.best_distance == champion_distance[k]):
            raise CheckpointError(f"state.champion_fitness[{k}]",
                                  f"recorded {int(state.champion_fitness[k])} (distance {last.best_distance}), "
                                  f"the champion's is {int(champion_fitness[k])} (distance "
                                  f"{int(champion_distance[k])})")
        if sorted(population.snapshots) != snapshot_generations:
            raise CheckpointError(f"{name}.snapshots", f"expected generations {snapshot_generations}")
        for g, snapshot in population.snapshots.items():
            sequence = expand(snapshot.chromosome)
            on = model_at(g)
            evaluated = (model.fitness(on, sequence, straight=config.straight), model.distance(on, sequence))
            if (snapshot.fitness, snapshot.distance) != evaluated:
                raise CheckpointError(f"{name}.snapshots[{g}]", "fitness or distance is not the chromosome's")
