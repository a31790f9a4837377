"""The paper's model-versus-robot comparison (its Figure 5), with the physics stand-in as the robot."""

from dataclasses import dataclass

from ..model import DISTANCE_ACTIVATIONS

__all__ = ["Comparison", "model_distances_cm", "pearson", "run_comparison"]


@dataclass(frozen=True)
class Comparison:
    """Per gait the model's and the physics' distance (cm), the physics details, and their correlation."""

    model_cm: tuple
    physics_cm: tuple
    results: tuple          #: :class:`~sim.physics.simulate.PhysicsResult` per gait
    correlation: float      #: Pearson r of model against physics (nan if either side is constant)
    activations: int


def pearson(xs, ys):
    """Pearson's correlation coefficient of two equally long sequences; nan if either is constant."""
    import numpy as np

    x, y = np.asarray(xs, dtype=float), np.asarray(ys, dtype=float)
    if x.shape != y.shape or x.ndim != 1:
        raise ValueError(f"need two equally long 1-D sequences, got shapes {x.shape} and {y.shape}")
    if len(x) < 2:
        return float("nan")
    dx, dy = x - x.mean(), y - y.mean()
    denominator = float(np.sqrt((dx * dx).sum() * (dy * dy).sum()))
    return float((dx * dy).sum() / denominator) if denominator > 0 else float("nan")


def model_distances_cm(robot, sequences, count=DISTANCE_ACTIVATIONS):
    """The leg-state model's distance (cm) of each sequence over ``count`` activations."""
    from ..batch import expand, total_movement
    from ..model import subunits_to_cm

    return tuple(subunits_to_cm(int(t)) for t in total_movement(robot, expand(list(sequences), count)))


def run_comparison(robot, sequences, count=DISTANCE_ACTIVATIONS, nthread=None, progress=None):
    """Play every sequence on the leg-state model and in physics for ``count`` activations (``progress``: see
    :meth:`sim.physics.simulate.PhysicsRobot.run`)."""
    from .simulate import simulate

    sequences = list(sequences)
    model_cm = model_distances_cm(robot, sequences, count)
    # Snapshots repeat once a population has converged; results are deterministic, so each gait runs once.
    unique = list(dict.fromkeys(sequences))
    played = dict(zip(unique, simulate(robot, unique, count, nthread, progress), strict=True))
    results = tuple(played[s] for s in sequences)
    physics_cm = tuple(r.distance_cm for r in results)
    return Comparison(model_cm, physics_cm, results, pearson(model_cm, physics_cm), count)
