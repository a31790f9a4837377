"""Can the model see a slower leg? Its predicted change against the physics' change, per robot variant.

For each variant of sim.physics.families (a half-rate swing, a slow lift, weak rear legs), every calibration
probe candidate (sim.probes.candidates, 8 per family) is walked in the physics of the nominal robot and of the
variant, and played on both robots' models. Printed per output (distance, lateral, heading): Pearson r of the
model's change against the physics' change, and both mean absolute changes. docs/calibration.md quotes it.

    .venv/bin/python scripts/rate_sensitivity.py [--activations 100]
"""

import argparse

import numpy as np
from gaitkit.sim import calibration, probes
from gaitkit.sim.physics.families import robot_variants
from gaitkit.sim.physics.walker import PhysicsWalker
from gaitkit.sim.robot import default_robot


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--activations", type=int, default=100)
    args = parser.parse_args()
    nominal = default_robot()
    variants = robot_variants(nominal)
    pool = probes.candidates(per_family=8)
    walks = PhysicsWalker(nominal).walk(pool, args.activations)
    physics_nominal, model_nominal = calibration.measured(walks), calibration.predict(nominal, walks)
    print(f"{len(pool)} probe candidates, {args.activations} activations")
    for name in ("half-rate-R2", "slow-lift-L1", "weak-rear"):
        robot = variants[name]
        changed = PhysicsWalker(robot).walk(pool, args.activations)
        physics = calibration.measured(changed) - physics_nominal
        model = calibration.predict(robot, changed) - model_nominal
        for column, output in enumerate(("distance cm", "lateral cm", "heading deg")):
            r = np.corrcoef(physics[:, column], model[:, column])[0, 1]
            print(f"{name:<14} {output:<12} r {r:5.2f}   physics mean |change| {np.abs(physics[:, column]).mean():5.1f}"
                  f"   model {np.abs(model[:, column]).mean():5.1f}")


if __name__ == "__main__":
    main()
