"""Does anytime learning pay? Evolve on the nominal model, and with the true robot teaching the model, and walk
both final champions on the true robot's physics.

For each seed: ``evolve`` on the nominal model (the robot file the user has), and ``evolve --anytime-robot
TRUE`` from the same file; each final champion is walked in TRUE's physics for 100 activations (the fitness's
length) and 300 (the model's distance), and the nominal tripod beside them. docs/calibration.md quotes it.

    .venv/bin/python scripts/anytime_check.py [--true robots/servobot-worn.toml | --variant half-rate-R2]
        [--seeds 0,1,2]
        [--generations 2000] [--every 100] [--tests 10] [--prior W] [--straight] [--ceiling]

``--ceiling`` also evolves on the true robot's own model (its exact rates: the best any refit can reach) and
walks that champion in its physics.
"""

import argparse
import time

from gaitkit.cga.anytime import Learner
from gaitkit.cga.config import Config
from gaitkit.cga.expansion import expand
from gaitkit.cga.run import Run
from gaitkit.sim.physics.families import robot_variants
from gaitkit.sim.physics.walker import PhysicsWalker
from gaitkit.sim.robot import default_robot, load_robot
from gaitkit.sim.sequence import ActivationSequence

TRIPOD = ActivationSequence((), (0x696, 0x696, 0x696, 0x969, 0x969, 0x969))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--true", default="robots/servobot-worn.toml")
    parser.add_argument("--variant", default=None,
                        help="instead of --true, a robot variant of sim.physics.families.robot_variants")
    parser.add_argument("--seeds", default="0,1,2")
    parser.add_argument("--generations", type=int, default=2000)
    parser.add_argument("--every", type=int, default=100)
    parser.add_argument("--tests", type=int, default=10)
    parser.add_argument("--straight", action="store_true", help="both runs with the straight-walking fitness")
    parser.add_argument("--prior", type=float, default=None, help="the refit's prior weight (default: the learner's)")
    parser.add_argument("--ceiling", action="store_true", help="also evolve on the true robot's own model")
    args = parser.parse_args()
    true = robot_variants(default_robot())[args.variant] if args.variant else load_robot(args.true)
    walker = PhysicsWalker(true)
    nominal = default_robot()
    config = Config(generations=args.generations, straight=args.straight)

    def true_cm(sequence):
        return tuple(walker.walk([("", sequence)], n)[0].distance_cm for n in (100, 300))

    tripod = true_cm(TRIPOD)
    print(f"true robot {args.variant or args.true}; nominal tripod walks {tripod[0]:.1f} / {tripod[1]:.1f} cm "
          "(100 / 300)")
    totals = {"nominal": [], "anytime": []}
    for seed in (int(s) for s in args.seeds.split(",")):
        for kind in ("nominal", "anytime", "ceiling") if args.ceiling else ("nominal", "anytime"):
            started = time.monotonic()
            run = Run.start(true if kind == "ceiling" else nominal, config, [seed])
            if kind == "anytime":
                run.learner = Learner(nominal, walker, seed, every=args.every, tests=args.tests, prior=args.prior)
            run.run()
            distance = true_cm(expand(run.best(0).chromosome))
            totals.setdefault(kind, []).append(distance)
            walks = sum(len(r.walks) for r in run.learner.rounds) if run.learner else 0
            print(f"seed {seed} {kind:>8}: true robot {distance[0]:6.1f} / {distance[1]:6.1f} cm, "
                  f"{walks} true walks, {time.monotonic() - started:.0f} s, "
                  f"gait {[f'0x{a:03X}' if a >= 0 else a for a in expand(run.best(0).chromosome).marked()]}")
            if run.learner:
                best = max((w for r in run.learner.rounds for w in r.walks), key=lambda w: w.distance_cm)
                walked = true_cm(best.sequence)
                totals.setdefault("best walked", []).append(walked)
                print(f"seed {seed} best walked: true robot {walked[0]:6.1f} / {walked[1]:6.1f} cm ({best.label}), "
                      f"gait {[f'0x{a:03X}' if a >= 0 else a for a in best.sequence.marked()]}")
        for kind in ("anytime", "best walked", "ceiling") if args.ceiling else ("anytime", "best walked"):
            gain = [a / n - 1 for a, n in zip(totals[kind][-1], totals["nominal"][-1], strict=True)]
            print(f"seed {seed} {kind} vs nominal: {gain[0]:+.0%} / {gain[1]:+.0%} (100 / 300 activations)")


if __name__ == "__main__":
    main()
