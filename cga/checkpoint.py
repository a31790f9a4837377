"""Checkpoints: a :class:`cga.run.Run` as JSON, complete enough that a resumed run ends byte-identically.

A checkpoint holds the config, the robot's identity, and for each population its seed, its Generator's
bit-generator state, the current chromosomes and fitness, its champion, stall count and restarts, and the
statistics and snapshots so far.
"""

import json

import numpy as np

from . import evolution
from .chromosome import parse_chromosome
from .population import Genomes
from .run import Population, Run, Snapshot, Stats

__all__ = ["FORMAT", "VERSION", "dumps", "loads", "robot_identity"]

FORMAT = "gaitkit-evolve-checkpoint"
VERSION = 2


def robot_identity(robot):
    """The robot as output files record it."""
    return {"name": robot.name, "source": robot.source, "sha256": robot.digest}


def _snapshot_json(snapshot):
    return {"generation": snapshot.generation, "chromosome": snapshot.chromosome.to_json(),
            "fitness": snapshot.fitness, "distance": snapshot.distance}


def _genomes_json(genomes):
    return {"activations": genomes.activations.tolist(), "repetitions": genomes.repetitions.tolist(),
            "coordinators": genomes.coordinators.tolist(), "inhibitors": genomes.inhibitors.tolist()}


def _genomes(data, tail_length):
    return Genomes(np.array(data["activations"]), np.array(data["repetitions"]), np.array(data["coordinators"]),
                   np.array(data["inhibitors"]), tail_length)


def dumps(run, extra=None):
    """The checkpoint text of ``run``; ``extra`` (a dict) is stored alongside, e.g. the tool version."""
    state = run.state
    document = {
        "format": FORMAT, "version": VERSION, "generation": run.generation, "config": run.config.to_json(),
        "robot": robot_identity(run.robot), "extra": extra or {},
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
    return json.dumps(document) + "\n"


def loads(text, robot, source="<checkpoint>"):
    """A :class:`Run` (and the parsed document) from checkpoint text, on ``robot`` (whose digest the caller
    checks). Raises ``ValueError``, ``KeyError`` or ``TypeError`` on a malformed checkpoint."""
    document = json.loads(text)
    if document.get("format") != FORMAT or document.get("version") != VERSION:
        raise ValueError(f"not a version-{VERSION} {FORMAT} file")
    config = evolution.Config.from_json(document["config"])
    data = document["state"]
    counters = (np.array(data[name], dtype=np.int64) for name in ("champion_fitness", "stalled", "restarts"))
    state = evolution.State(int(document["generation"]), _genomes(data, config.tail_length),
                            np.array(data["fitness"], dtype=np.int64), _genomes(data["champions"], config.tail_length),
                            *counters)
    count = len(document["populations"])
    if state.fitness.shape != (count, config.population):
        raise ValueError(f"fitness of shape {state.fitness.shape} does not match the populations")
    for name in ("champion_fitness", "stalled", "restarts"):
        if getattr(state, name).shape != (count,) or len(state.champions) != count:
            raise ValueError(f"{name} does not match the {count} populations")
    populations = []
    for p in document["populations"]:
        stats = tuple(Stats(int(g), int(b), float(m), int(n), int(d), int(r)) for g, b, m, n, d, r in p["stats"])
        snapshots = {int(s["generation"]): Snapshot(int(s["generation"]), parse_chromosome(s["chromosome"], source),
                                                    int(s["fitness"]), int(s["distance"]))
                     for s in p["snapshots"]}
        populations.append(Population(int(p["seed"]), p["rng"], stats, snapshots))
    return Run(robot, config, state, populations), document
