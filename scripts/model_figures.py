"""The model against the archived physics of the gait families: the figures issue 13 is judged on, in seconds.

Reads ``tests/data/families/*.json`` (written by ``scripts/archive_families.py``) and plays every gait on the
current model. Prints Pearson r / Spearman rho of distance in 300 activations for the **tuning** set (seeds
>= 1000: choose rules here) and the **held-out** set (seeds below: report, never choose), pooled on the
nominal robot, per family, and per robot variant; with ``--baseline`` also the change of each against a
saved run, with a 95 % paired bootstrap interval over gaits (2000 resamples, its own seeded stream).

    .venv/bin/python scripts/model_figures.py [--save PRED.json] [--baseline PRED.json] [--scalar]

A prototype rule can be judged without compiling it: import this module and call
``report(predict)`` with ``predict(robot, sequences) -> [cm, ...]`` (``--scalar`` is the scalar reference,
``sim.model.distance``, which a monkeypatched ``sim.model._half_step`` changes).
"""

import argparse
import json
import sys
from pathlib import Path

import numpy as np
from gaitkit.sim.model import distance, subunits_to_cm
from gaitkit.sim.physics.archive import read_archive
from gaitkit.sim.physics.compare import model_distances_cm, pearson
from gaitkit.sim.physics.families import robot_variants
from gaitkit.sim.physics.heldout import TUNING_SEED, spearman
from gaitkit.sim.robot import default_robot

ARCHIVE = Path(__file__).resolve().parent.parent / "tests" / "data" / "families"
BOOTSTRAP = 2000


def load_archive(folder=ARCHIVE):
    """Every archived gait as a dict: seed, family, robot, index, sequence and the physics' distance_cm."""
    return [{"seed": g.seed, "family": g.family, "robot": g.robot, "index": g.index, "sequence": g.sequence,
             "physics_cm": g.physics["distance_cm"]} for g in read_archive(folder)[1]]


def kernel_predict(robot, sequences):
    return model_distances_cm(robot, sequences)


def scalar_predict(robot, sequences):
    return [subunits_to_cm(distance(robot, s)) for s in sequences]


def predictions(rows, predict):
    """The model's distance (cm) for each row, one ``predict`` call per robot variant."""
    variants = robot_variants(default_robot())
    out = [None] * len(rows)
    for name in dict.fromkeys(r["robot"] for r in rows):
        chosen = [k for k, r in enumerate(rows) if r["robot"] == name]
        for k, cm in zip(chosen, predict(variants[name], [rows[k]["sequence"] for k in chosen]), strict=True):
            out[k] = float(cm)
    return out


def _key(row):
    return f"{row['seed']}/{row['robot']}/{row['family']}/{row['index']}"


def _figures(model, physics):
    return pearson(model, physics), spearman(model, physics)


def _delta(model, base, physics, rng):
    """Paired bootstrap 95 % intervals of the change in r and rho."""
    model, base, physics = map(np.asarray, (model, base, physics))
    samples = []
    for _ in range(BOOTSTRAP):
        k = rng.integers(0, len(physics), len(physics))
        r1, s1 = _figures(model[k], physics[k])
        r0, s0 = _figures(base[k], physics[k])
        samples.append((r1 - r0, s1 - s0))
    low, high = np.percentile(np.array(samples), [2.5, 97.5], axis=0)
    return low, high


def groups(rows):
    """(name, indices) of the sets the figures are reported on."""
    def pick(test):
        return [k for k, r in enumerate(rows) if test(r)]
    nominal = [("tuning, nominal", pick(lambda r: r["seed"] >= TUNING_SEED and r["robot"] == "nominal")),
               ("held-out, nominal", pick(lambda r: r["seed"] < TUNING_SEED and r["robot"] == "nominal"))]
    families = list(dict.fromkeys(r["family"] for r in rows))
    per_family = [(f"  held-out {f}", pick(lambda r, f=f: r["seed"] < TUNING_SEED and r["robot"] == "nominal"
                                           and r["family"] == f)) for f in families]
    robots = [n for n in dict.fromkeys(r["robot"] for r in rows) if n != "nominal"]
    per_robot = [(f"{s} {n}", pick(lambda r, n=n, t=t: r["robot"] == n and (r["seed"] >= TUNING_SEED) == t))
                 for n in robots for s, t in (("tuning", True), ("held-out", False))]
    return [(name, idx) for name, idx in nominal + per_family + per_robot if len(idx) > 1]


def report(predict, baseline=None, save=None, out=sys.stdout):
    """Print the figures of ``predict`` (see the module's doc); returns {group: (n, r, rho)}."""
    rows = load_archive()
    model = predictions(rows, predict)
    physics = [r["physics_cm"] for r in rows]
    base = None
    if baseline is not None:
        saved = json.loads(Path(baseline).read_text())
        base = [saved.get(_key(r)) for r in rows]
        if any(b is None for b in base):
            sys.exit(f"{baseline}: does not hold every archived gait; save it again")
    if save is not None:
        Path(save).write_text(json.dumps({_key(r): m for r, m in zip(rows, model, strict=True)}) + "\n")
    rng = np.random.default_rng(1301)
    figures = {}
    for name, idx in groups(rows):
        m, p = [model[k] for k in idx], [physics[k] for k in idx]
        r, rho = _figures(m, p)
        figures[name] = (len(idx), r, rho)
        error = np.mean(np.abs(np.subtract(m, p)))
        line = f"{name:<28} n {len(idx):4d}  r {r:6.3f}  rho {rho:6.3f}  |err| {error:6.1f} cm"
        if base is not None:
            b = [base[k] for k in idx]
            r0, s0 = _figures(b, p)
            low, high = _delta(m, b, p, rng)
            line += (f"  delta r {r - r0:+.3f} [{low[0]:+.3f}, {high[0]:+.3f}]"
                     f"  rho {rho - s0:+.3f} [{low[1]:+.3f}, {high[1]:+.3f}]")
        print(line, file=out)
    return figures


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--save", help="write every gait's model distance to this JSON file")
    parser.add_argument("--baseline", help="a --save file to compare against, with bootstrap intervals")
    parser.add_argument("--scalar", action="store_true", help="the scalar reference instead of the kernel")
    args = parser.parse_args()
    report(scalar_predict if args.scalar else kernel_predict, args.baseline, args.save)


if __name__ == "__main__":
    main()
