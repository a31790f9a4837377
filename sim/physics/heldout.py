"""Validation that cannot be tuned to: the model against the physics per gait family and robot variant.

The families (:mod:`sim.physics.families`) are generators: a seed gives a fresh set of gaits of each kind. The
project's convention (docs/physics.md) is that model changes are tuned on seeds ``>= TUNING_SEED`` only, so a
report on a seed below it is **held out**: gaits no model change has seen. :func:`validate` plays every gait
of the chosen families on each chosen robot variant in physics and on the model, and summarises per family
and pooled: Pearson r and Spearman rho of the model's distance against the physics', mean absolute error, and
the physics' mean absolute heading change.
"""

import math

import numpy as np

from ..model import DISTANCE_ACTIVATIONS
from .compare import model_distances_cm, pearson
from .families import FAMILIES, ROBOT_VARIANTS, generate, robot_variants

__all__ = ["TUNING_SEED", "ranks", "spearman", "summary", "validate", "validation_set"]

#: Seeds at and above this are the tuning set; seeds below it are held out.
TUNING_SEED = 1000


def validation_set(seed):
    """What a report on ``seed`` is: ``"held-out"`` or ``"in-sample"`` (a tuning seed)."""
    return "held-out" if seed < TUNING_SEED else "in-sample"


def ranks(values):
    """Ranks 1..n, ties given the mean of the ranks they span."""
    values = np.asarray(values, dtype=float)
    order = np.argsort(values, kind="stable")
    result = np.empty(len(values))
    start = 0
    while start < len(values):
        end = start
        while end + 1 < len(values) and values[order[end + 1]] == values[order[start]]:
            end += 1
        result[order[start:end + 1]] = (start + end) / 2 + 1
        start = end + 1
    return result


def spearman(xs, ys):
    """Spearman's rank correlation (Pearson's r of the tie-averaged ranks); nan if either side is constant."""
    return pearson(ranks(xs), ranks(ys))


def _finite(value):
    return None if isinstance(value, float) and not math.isfinite(value) else value


def summary(rows):
    """The figures of ``rows`` (each with ``model_cm`` and ``physics``): n, pearson, spearman (None where a
    side is constant or there are fewer than 2), mean |model - physics| cm, the physics' mean |heading| deg,
    and both means."""
    model = [r["model_cm"] for r in rows]
    physics = [r["physics"]["distance_cm"] for r in rows]
    if not rows:
        return {"n": 0}
    return {
        "n": len(rows), "pearson": _finite(pearson(model, physics)), "spearman": _finite(spearman(model, physics)),
        "mean_abs_error_cm": float(np.mean(np.abs(np.subtract(model, physics)))),
        "mean_abs_heading_deg": float(np.mean([abs(r["physics"]["heading_deg"]) for r in rows])),
        "mean_model_cm": float(np.mean(model)), "mean_physics_cm": float(np.mean(physics)),
    }


def validate(base, seed, count, robots=("nominal",), families=None, activations=DISTANCE_ACTIVATIONS,
             progress=None):
    """The report of ``count`` gaits of each of ``families`` (default all) from ``seed``, on each of the
    ``robots`` variants of ``base`` (:func:`sim.physics.families.robot_variants`): a JSON-ready dict with the
    per-robot summaries (``summary[robot]["families"][family]`` and ``["pooled"]``) and every gait's row.
    ``progress(done, total)`` is called after each robot."""
    from .simulate import simulate

    families = tuple(FAMILIES) if families is None else tuple(families)
    for name in families:
        if name not in FAMILIES:
            raise ValueError(f"unknown family, got {name!r}")
    for name in robots:
        if name not in ROBOT_VARIANTS:
            raise ValueError(f"unknown robot variant, got {name!r}")
    variants = robot_variants(base)
    gaits = [(family, index, sequence) for family in families
             for index, sequence in enumerate(generate(family, seed, count))]
    sequences = [sequence for _, _, sequence in gaits]
    report, rows = {}, []
    for done, name in enumerate(robots, 1):
        robot = variants[name]
        physics = simulate(robot, sequences, activations)
        model = model_distances_cm(robot, sequences, activations)
        robot_rows = [{"family": family, "index": index, "robot": name,
                       "tail": [f"0x{w:03X}" for w in sequence.tail],
                       "cycle": [f"0x{w:03X}" for w in sequence.cycle],
                       "physics": result.as_dict(), "model_cm": model_cm}
                      for (family, index, sequence), result, model_cm in zip(gaits, physics, model, strict=True)]
        report[name] = {"families": {f: summary([r for r in robot_rows if r["family"] == f]) for f in families},
                        "pooled": summary(robot_rows)}
        rows.extend(robot_rows)
        if progress is not None:
            progress(done, len(robots))
    return {
        "seed": seed, "set": validation_set(seed), "tuning_seed": TUNING_SEED, "count": count,
        "activations": activations, "model": base.profile,
        "robot": {"name": base.name, "source": base.source, "sha256": base.digest},
        "families": {name: FAMILIES[name][0] for name in families},
        "robots": {name: ROBOT_VARIANTS[name] for name in robots},
        "summary": report, "gaits": rows,
    }
