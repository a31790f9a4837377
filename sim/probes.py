"""Probe gaits for a calibration: the walks that tell most about each leg's rates.

When gaitkit may choose what the robot walks (``gaitkit calibrate --physics-robot``), it picks the probes from a
pool of candidates (:data:`PROBE_FAMILIES` generated from :data:`PROBE_SEED`, a seed no validation uses) by
what the model says each would reveal. For every fitted rate, the model is played with that rate halved; a
candidate's *sensitivity* is how its distance, drift and turn move (cm, cm, and degrees weighted as the fit's
loss weighs them). The probes are chosen greedily for a D-optimal design: each next probe is the candidate that
most increases ``log det(sum J_i^T J_i + I)``, so that together they separate every rate from the others, not
only the rates most gaits depend on. A rate no candidate is sensitive to is left to the fit's prior.
"""

import numpy as np

from .calibration import HEADING_WEIGHT_CM, RATE_FIELDS, predict
from .measurements import Walk
from .physics.families import generate

__all__ = ["PROBE_FAMILIES", "PROBE_SEED", "candidates", "choose", "probe_gaits", "sensitivities"]

#: The probes' families: gaits whose outcome depends on when each leg lands and how far it pushes.
PROBE_FAMILIES = ("tripod-like", "wave-ripple", "turning", "drag", "backward", "belly", "random")
#: The families' seed for probes: apart from the held-out seeds (below 1000) and the model's tuning seeds.
PROBE_SEED = 2000
#: Candidates per family.
PER_FAMILY = 24


def candidates(seed=PROBE_SEED, per_family=PER_FAMILY):
    """``(label, sequence)`` of every candidate probe."""
    return [(f"{family} #{k}", sequence) for family in PROBE_FAMILIES
            for k, sequence in enumerate(generate(family, seed, per_family))]


def sensitivities(robot, sequences, activations):
    """(n, 3, P) change of each sequence's (distance, lateral, weighted heading) when each of the P rates of
    :data:`RATE_FIELDS` (leg by leg) is halved."""
    walks = [Walk(sequence, activations, 0.0) for sequence in sequences]
    weights = np.array([1.0, 1.0, HEADING_WEIGHT_CM])
    base = predict(robot, walks) * weights
    columns = []
    for leg in range(len(robot.legs)):
        for field in RATE_FIELDS:
            slow = robot.with_leg(leg, **{field: max(1, getattr(robot.legs[leg], field) // 2)})
            columns.append(predict(slow, walks) * weights - base)
    return np.stack(columns, axis=2)


def choose(jacobians, count):
    """Indices of ``count`` rows of ``jacobians`` (n, outputs, P), greedily D-optimal (see the module)."""
    n, _, parameters = jacobians.shape
    information = np.eye(parameters)
    chosen = []
    for _ in range(min(count, n)):
        best, best_gain = None, -np.inf
        _, current = np.linalg.slogdet(information)
        for index in range(n):
            if index in chosen:
                continue
            j = jacobians[index]
            gain = np.linalg.slogdet(information + j.T @ j)[1] - current
            if gain > best_gain + 1e-12:
                best, best_gain = index, gain
        chosen.append(best)
        information += jacobians[best].T @ jacobians[best]
    return chosen


def probe_gaits(robot, count, activations, seed=PROBE_SEED):
    """``(label, sequence)`` of ``count`` probes chosen for ``robot`` (the model the fit starts from)."""
    pool = candidates(seed)
    picked = choose(sensitivities(robot, [s for _, s in pool], activations), count)
    return [pool[i] for i in picked]
