"""Issue 13's weak-leg check: do gaits evolved on a weak-legged robot's model beat the nominal tripod in its physics?

For each seed, the CGA evolves on the model of the half-rate-R2 robot (``sim.physics.families.robot_variants``:
the nominal ServoBot with leg R2 swinging at half rate), and the final champion is walked in that robot's physics
for 300 activations, beside the nominal tripod (``examples/gaits/tripod.json``). The goal: each champion walks at
least 15 % farther than the tripod. docs/physics.md quotes it.

    .venv/bin/python scripts/weakleg_check.py [--seeds 0,1,2] [--generations 2000] [--variant half-rate-R2]
"""

import argparse

from gaitkit.cga.config import Config
from gaitkit.cga.expansion import expand
from gaitkit.cga.run import Run
from gaitkit.sim.model import DISTANCE_ACTIVATIONS, walk
from gaitkit.sim.physics.families import robot_variants
from gaitkit.sim.physics.simulate import simulate
from gaitkit.sim.robot import default_robot
from gaitkit.sim.sequence import load_sequence

#: The goal: each evolved gait at least this much farther than the nominal tripod.
GOAL = 0.15


def words(sequence):
    return " ".join(f"0x{a:03X}" if a >= 0 else str(a) for a in sequence.marked())


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", default="0,1,2")
    parser.add_argument("--generations", type=int, default=Config.generations)
    parser.add_argument("--variant", default="half-rate-R2")
    args = parser.parse_args()
    robot = robot_variants(default_robot())[args.variant]
    tripod = load_sequence("examples/gaits/tripod.json")
    seeds = [int(s) for s in args.seeds.split(",")]
    champions = [expand(Run.start(robot, Config(generations=args.generations), [seed]).run().best(0).chromosome)
                 for seed in seeds]
    walked = simulate(robot, [tripod, *champions], DISTANCE_ACTIVATIONS)
    base = walked[0].distance_cm
    print(f"{args.variant}: the nominal tripod walks {base:.1f} cm in its physics "
          f"({DISTANCE_ACTIVATIONS} activations; model {walk(robot, tripod).distance_cm:.1f} cm)")
    met = True
    for seed, sequence, result in zip(seeds, champions, walked[1:], strict=True):
        gain = result.distance_cm / base - 1
        met &= gain >= GOAL
        print(f"seed {seed}: [{words(sequence)}] physics {result.distance_cm:.1f} cm ({gain:+.0%}), heading "
              f"{result.heading_deg:.1f} deg; model {walk(robot, sequence).distance_cm:.1f} cm")
    print(f"goal (each at least {GOAL:+.0%}): {'met' if met else 'NOT met'}")


if __name__ == "__main__":
    main()
