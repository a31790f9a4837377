"""Held-out validation of the leg-state model against the physics stand-in, per gait family and robot variant.

`gaitkit physics-compare --families all` is the same report for users (sim.physics.heldout); this script keeps
the prototyping form, with every gait in one JSON file.

    .venv/bin/python scripts/heldout.py [--seed N] [--count K] [--robots nominal,half-rate-R2,...] [--out FILE.json]

For each robot variant (``gaitkit.sim.physics.families.robot_variants``) and each family (``FAMILIES``), K gaits
(default 12) are generated from ``--seed``, played in physics (300 activations; one batch per robot) and on the
current model, and per family are printed: n, Pearson r, Spearman rho, mean |model - physics| (cm), mean
|heading| in physics (degrees); then the same pooled over all families. With ``--out`` every gait and its
results go to a JSON file, so that models can be prototyped against the physics without rerunning it.
"""

import argparse
import json
import math
import sys
import time

from gaitkit.sim.model import DISTANCE_ACTIVATIONS
from gaitkit.sim.physics.compare import model_distances_cm
from gaitkit.sim.physics.families import FAMILIES, ROBOT_VARIANTS, generate, robot_variants
from gaitkit.sim.physics.heldout import summary
from gaitkit.sim.physics.simulate import simulate
from gaitkit.sim.robot import default_robot, load_robot


def _fmt(value, spec):
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return format("nan", ">" + spec.split(".")[0])
    return format(value, spec)


def print_table(robot_name, summaries, pooled, seconds):
    print(f"\n== robot {robot_name}  ({seconds:.1f} s physics)")
    print(f"{'family':<12} {'n':>3} {'pearson':>8} {'spearman':>8} {'|err| cm':>9} {'|head| deg':>10}"
          f" {'model cm':>9} {'phys cm':>8}")
    for name, s in [*summaries.items(), ("pooled", pooled)]:
        print(f"{name:<12} {s['n']:>3} {_fmt(s['pearson'], '8.3f')} {_fmt(s['spearman'], '8.3f')}"
              f" {_fmt(s['mean_abs_error_cm'], '9.1f')} {_fmt(s['mean_abs_heading_deg'], '10.1f')}"
              f" {_fmt(s['mean_model_cm'], '9.1f')} {_fmt(s['mean_physics_cm'], '8.1f')}")


def _json_safe(value):
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_json_safe(v) for v in value]
    return value


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--count", type=int, default=12, help="gaits per family (default 12)")
    parser.add_argument("--robots", default="nominal", help=f"comma-separated, of: {', '.join(ROBOT_VARIANTS)}")
    parser.add_argument("--families", default=",".join(FAMILIES), help="comma-separated family names")
    parser.add_argument("--robot-file", default=None, help="base robot TOML (default: the bundled ServoBot)")
    parser.add_argument("--activations", type=int, default=DISTANCE_ACTIVATIONS)
    parser.add_argument("--out", default=None, help="write every gait and its results to this JSON file")
    args = parser.parse_args(argv)
    if args.seed < 0 or not 1 <= args.count <= 10_000 or not 1 <= args.activations <= 100_000:
        parser.error("need --seed >= 0, --count in 1..10000, --activations in 1..100000")
    robot_names = [name.strip() for name in args.robots.split(",") if name.strip()]
    family_names = [name.strip() for name in args.families.split(",") if name.strip()]
    for name in robot_names:
        if name not in ROBOT_VARIANTS:
            parser.error(f"unknown robot variant {name!r}; known: {', '.join(ROBOT_VARIANTS)}")
    for name in family_names:
        if name not in FAMILIES:
            parser.error(f"unknown family {name!r}; known: {', '.join(FAMILIES)}")

    base = load_robot(args.robot_file) if args.robot_file else default_robot()
    variants = robot_variants(base)
    gaits = {family: generate(family, args.seed, args.count) for family in family_names}
    started = time.perf_counter()
    rows, report = [], {}
    for robot_name in robot_names:
        robot = variants[robot_name]
        batch = [(family, sequence) for family in family_names for sequence in gaits[family]]
        sequences = [sequence for _, sequence in batch]
        t0 = time.perf_counter()
        physics = simulate(robot, sequences, args.activations)
        seconds = time.perf_counter() - t0
        model = model_distances_cm(robot, sequences, args.activations)
        robot_rows = []
        for index, ((family, sequence), result, model_cm) in enumerate(zip(batch, physics, model, strict=True)):
            robot_rows.append({
                "family": family, "index": index - family_names.index(family) * args.count, "robot": robot_name,
                "tail": [f"0x{w:03X}" for w in sequence.tail], "cycle": [f"0x{w:03X}" for w in sequence.cycle],
                "physics": result.as_dict(), "model_cm": model_cm,
            })
        summaries = {family: summary([r for r in robot_rows if r["family"] == family]) for family in family_names}
        pooled = summary(robot_rows)
        print_table(robot_name, summaries, pooled, seconds)
        print(f"   {len(sequences)} gaits, {len(sequences) / seconds:.1f} gaits/s")
        report[robot_name] = {"families": summaries, "pooled": pooled, "physics_seconds": seconds}
        rows.extend(robot_rows)
    total = time.perf_counter() - started
    print(f"\ntotal {total:.1f} s")
    if args.out:
        document = {
            "seed": args.seed, "count": args.count, "activations": args.activations, "robot_source": base.source,
            "families": {name: FAMILIES[name][0] for name in family_names},
            "robots": {name: ROBOT_VARIANTS[name] for name in robot_names},
            "summary": report, "seconds": total, "gaits": rows,
        }
        with open(args.out, "w") as handle:
            json.dump(_json_safe(document), handle, indent=1)
            handle.write("\n")
        print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
