"""The paper's experiment: five independent populations of 64 evolved for 2000 generations.

:func:`run_paper_experiment` evolves them side by side (one kernel call for all populations' offspring per
generation) and reports, for each snapshot generation, the best individual's 300-activation distance
averaged over the populations (the model side of the paper's Figure 4), and for each final gait both tripod
verdicts of :mod:`sim.analysis`: whether it is a tripod in nature (the paper's question) and its gait class.
Population ``k`` (from 0) uses seed ``seed + k``, so ``gaitkit evolve --seed`` with that seed and
the same config reproduces it alone.
"""

from dataclasses import dataclass

from gaitkit.sim.analysis import analyse, tripod_in_nature
from gaitkit.sim.model import subunits_to_cm

from .config import Config
from .expansion import expand
from .run import Run

__all__ = ["FORMAT", "PAPER_POPULATIONS", "ExperimentResult", "experiment_document", "population_seeds",
           "run_paper_experiment"]

FORMAT = "gaitkit-experiment"
PAPER_POPULATIONS = 5


def population_seeds(seed, count=PAPER_POPULATIONS):
    """The seeds of the experiment's populations."""
    return [seed + k for k in range(count)]


@dataclass(frozen=True)
class ExperimentResult:
    """The finished :class:`cga.run.Run` and its Figure 4 summary."""

    run: Run
    seed: int

    @property
    def populations(self):
        """Each population (:class:`cga.run.Population`; ``.snapshots`` maps generation -> best individual)."""
        return self.run.populations

    @property
    def snapshot_generations(self):
        return self.run.config.snapshots

    def mean_distance_cm(self):
        """Snapshot generation -> the populations' mean 300-activation distance of their best, in cm."""
        return {g: sum(subunits_to_cm(p.snapshots[g].distance) for p in self.populations) / len(self.populations)
                for g in self.snapshot_generations}

    def final_gaits(self):
        """Each population's final best gait, expanded to its activation sequence."""
        return [expand(self.run.best(k).chromosome) for k in range(len(self.populations))]

    def tripods_in_nature(self):
        """For each population, whether its final best gait is a tripod in nature
        (:func:`sim.analysis.tripod_in_nature`: the two tripods alternately support the robot)."""
        return [tripod_in_nature(self.run.robot, gait) for gait in self.final_gaits()]

    def classes(self):
        """For each population, the gait class :func:`sim.analysis.analyse` gives its final best gait. Stricter
        than :meth:`tripods_in_nature` for a tripod: both tripods touch down and lift off half a stride apart,
        so a tripod whose two halves stand unequally long is "other" there."""
        return [analyse(self.run.robot, gait).classification for gait in self.final_gaits()]


def run_paper_experiment(robot, config=None, seed=0, populations=PAPER_POPULATIONS, progress=None):
    """Run the experiment; ``progress(run)`` is called after every generation."""
    config = Config() if config is None else config
    if not config.snapshots:
        raise ValueError("the experiment needs at least one snapshot generation, got none")
    if populations < 1:
        raise ValueError(f"populations must be at least 1, got {populations}")
    run = Run.start(robot, config, population_seeds(seed, populations))
    run.run(progress=progress)
    return ExperimentResult(run, seed)


def experiment_document(result, version):
    """``experiment.json``: the Figure 4 means and the per-population verdicts (version 2: the writer adds
    ``digest`` last, :func:`cga.results.sealed`, once everything else is in)."""
    from .checkpoint import robot_identity

    # "tripod" is the in-nature verdict: the key name is older than the gait class beside it.
    tripods = result.tripods_in_nature()
    classes = result.classes()
    return {
        "format": FORMAT,
        "version": 2,
        "snapshots": list(result.snapshot_generations),
        "mean_distance_cm": {str(g): d for g, d in result.mean_distance_cm().items()},
        "populations": [{"seed": p.seed, "final_distance_cm": subunits_to_cm(result.run.best(k).distance),
                         "tripod": t, "class": c, "restarts": p.stats[-1].restarts}
                        for k, (p, t, c) in enumerate(zip(result.populations, tripods, classes, strict=True))],
        "config": result.run.config.to_json(),
        "robot": robot_identity(result.run.robot),
        "seed": result.seed,
        "gaitkit_version": version,
    }
