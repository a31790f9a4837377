"""Evolve and experiment output directories in the CGA's format, made by a tiny real evolution on the model.

Every number in them is computed (fitness, distances, statistics), none typed in: a truncation-selection
search with bit-flip mutation over ``[tail, -1, cycle]`` sequences, evaluated by :mod:`sim.batch`.
"""

import csv
import hashlib
import io
import json

import numpy as np
from gaitkit.sim.analysis import analyse, tripod_in_nature
from gaitkit.sim.batch import expand, total_movement
from gaitkit.sim.files import content_digest
from gaitkit.sim.model import DISTANCE_ACTIVATIONS, FITNESS_ACTIVATIONS, subunits_to_cm
from gaitkit.sim.sequence import ActivationSequence

__all__ = ["sealed", "write_evolve_dir", "write_experiment_dir"]

STATS_HEADER = ["generation", "best_fitness", "mean_fitness", "min_fitness", "best_distance_cm", "restarts"]


def sealed(document):
    """``document`` with its digest, as gaitkit.cga.results seals results (version 2); tests that edit a
    fixture file on purpose re-seal it to reach the check they are about."""
    return {**{k: v for k, v in document.items() if k != "digest"}, "digest": content_digest(document)}


def _robot_record(robot):
    return {"name": robot.name, "source": robot.source, "sha256": robot.digest}


def _result(robot, sequence, fitness, generation, seed, config):
    distance = int(total_movement(robot, expand([sequence], DISTANCE_ACTIVATIONS))[0])
    return {
        "format": "gaitkit-evolve-result", "version": 2,
        "chromosome": {"tail": list(sequence.tail), "genes": [[a, 1] for a in sequence.cycle]},
        "expanded": sequence.marked(), "fitness": int(fitness), "distance_cm": subunits_to_cm(distance),
        "generation": generation, "seed": seed, "config": config, "robot": _robot_record(robot),
        "gaitkit_version": "test",
    }


def _unpenalised_cm(robot, sequence):
    import dataclasses

    lenient = dataclasses.replace(robot, balance_penalty=0)
    return subunits_to_cm(int(total_movement(lenient, expand([sequence], DISTANCE_ACTIVATIONS))[0]))


def write_evolve_dir(path, robot, seed, generations=30, snapshots=(5, 10, 30), size=16, cycle=6, physics=False):
    """Evolve for ``generations`` and write ``best.json``, ``snapshots/`` and ``stats.csv`` into ``path``.

    With ``physics``, the results carry a ``physics_distance_cm``: a stand-in computed from the model (its
    distance with every balance penalty removed), so that the report's physics hooks are exercised."""
    rng = np.random.default_rng(seed)
    config = {"population": size, "generations": generations, "cycle": cycle}
    population = rng.integers(0, 4096, size=(size, 1 + cycle))
    table = io.StringIO()
    writer = csv.writer(table, lineterminator="\n")
    writer.writerow(STATS_HEADER)
    (path / "snapshots").mkdir(parents=True)
    for generation in range(1, generations + 1):
        sequences = [ActivationSequence((int(row[0]),), tuple(int(a) for a in row[1:])) for row in population]
        fitness = total_movement(robot, expand(sequences, FITNESS_ACTIVATIONS))
        order = np.argsort(-fitness, kind="stable")
        best = sequences[order[0]]
        result = _result(robot, best, fitness[order[0]], generation, seed, config)
        if physics:
            result["physics_distance_cm"] = _unpenalised_cm(robot, best)
        writer.writerow([generation, int(fitness.max()), float(fitness.mean()), int(fitness.min()),
                         result["distance_cm"], 0])
        if generation in snapshots:
            (path / "snapshots" / f"gen-{generation:06d}.json").write_text(json.dumps(sealed(result)))
        parents = population[order[: size // 2]]
        children = parents.copy()
        flips = rng.random((*children.shape, 12)) < 0.04
        children ^= (flips * (1 << np.arange(12))).sum(axis=-1)
        population = np.concatenate([parents, children])
    result["stats_sha256"] = "sha256:" + hashlib.sha256(table.getvalue().encode()).hexdigest()
    result = sealed(result)
    (path / "best.json").write_text(json.dumps(result))
    (path / "stats.csv").write_text(table.getvalue())
    return result


def write_experiment_dir(path, robot, seeds=(1, 2, 3), generations=30, snapshots=(5, 10, 30), physics=False):
    """Evolve one population per seed into ``population-N/`` and write ``experiment.json``."""
    populations, distances, physical = [], {g: [] for g in snapshots}, {g: [] for g in snapshots}
    for index, seed in enumerate(seeds, start=1):
        folder = path / f"population-{index}"
        best = write_evolve_dir(folder, robot, seed, generations, snapshots, physics=physics)
        for g in snapshots:
            snapshot = json.loads((folder / "snapshots" / f"gen-{g:06d}.json").read_text())
            distances[g].append(snapshot["distance_cm"])
            physical[g].append(snapshot.get("physics_distance_cm"))
        sequence = ActivationSequence.from_marked(best["expanded"])
        # The verdicts as cga.experiment.experiment_document records them; this search never restarts.
        populations.append({"seed": seed, "final_distance_cm": best["distance_cm"],
                            "tripod": tripod_in_nature(robot, sequence),
                            "class": analyse(robot, sequence).classification, "restarts": 0})
    data = {"format": "gaitkit-experiment", "version": 2, "snapshots": list(snapshots),
            "mean_distance_cm": {str(g): float(np.mean(v)) for g, v in distances.items()},
            "populations": populations, "robot": _robot_record(robot)}
    if physics:
        data["physics"] = _physics_side(path, robot, snapshots, physical)
    (path / "experiment.json").write_text(json.dumps(sealed(data)))
    return data


def _physics_side(path, robot, generations, physical):
    """The ``physics`` object ``experiment --physics`` writes (by its own function), with the lenient model's
    distances standing in for the physics'."""
    from gaitkit.sim.physics.compare import Comparison, pearson
    from gaitkit.sim.physics.simulate import PhysicsResult

    from gaitkit.commands.physics_compare import Snapshot, physics_report

    snapshots, physics_cm = [], []
    for index in range(1, len(physical[generations[0]]) + 1):
        for g in generations:
            data = json.loads((path / f"population-{index}" / "snapshots" / f"gen-{g:06d}.json").read_text())
            snapshots.append(Snapshot(None, index, g, ActivationSequence.from_marked(data["expanded"]),
                                      data["distance_cm"]))
            physics_cm.append(physical[g][index - 1])
    model_cm = [s.model_cm for s in snapshots]
    results = [PhysicsResult(p, 0.0, 0.0, True, 1.0, p) for p in physics_cm]
    comparison = Comparison(tuple(model_cm), tuple(physics_cm), tuple(results), pearson(model_cm, physics_cm),
                            DISTANCE_ACTIVATIONS)
    return physics_report(robot, snapshots, comparison, {"gaitkit": "test"})
