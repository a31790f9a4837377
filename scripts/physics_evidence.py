"""Evidence for docs/physics.md: how far model variants track the physics on experiment directories.

    .venv/bin/python scripts/physics_evidence.py DIR [DIR ...]

DIR as written by ``gaitkit experiment paper --out DIR``. Prints Pearson r of the physics distance (and of
the distance walked along the turning path) against: the model as it is; a prototype that evaluates support
half-way through the activation; a prototype whose step 4 is the least-squares planar rigid motion that keeps
the grounded feet planted (rotation allowed). The prototypes are evidence for model changes, not the model.
"""

import sys

import numpy as np
from gaitkit.sim.batch import _SHARE, evaluate, expand
from gaitkit.sim.model import DISTANCE_ACTIVATIONS, SUBUNITS
from gaitkit.sim.physics.compare import pearson
from gaitkit.sim.physics.simulate import simulate
from gaitkit.sim.robot import default_robot

from gaitkit.commands.physics_compare import load_snapshots


def _before(result, robot):
    """Grounded legs and horizontal positions at the start of each activation."""
    grounded = np.concatenate([np.ones_like(result.grounded[:, :1]), result.grounded[:, :-1]], axis=1)
    start = np.broadcast_to([leg.start_back for leg in robot.legs], (result.back.shape[0], 1, 6))
    return grounded, np.concatenate([start, result.back[:, :-1]], axis=1)


def half_way(robot, result):
    """Support half-way: the first half of each horizontal move on the legs grounded before the vertical move."""
    grounded_before, back_before = _before(result, robot)
    delta = result.back - back_before

    def half(grounded):
        return _SHARE[grounded.sum(-1)] * np.where(grounded, delta, 0).sum(-1) / 2

    movement = half(grounded_before) + half(result.grounded)
    movement = movement - np.where(result.balanced, 0, SUBUNITS * robot.balance_penalty)
    return movement.sum(1) / (SUBUNITS * 100)


def rigid_motion(robot, result):
    """Step 4 as the least-squares planar motion (vx, vy, w) keeping the grounded feet planted; integrated."""
    _, back_before = _before(result, robot)
    delta = result.back - back_before
    foot_x = np.array([leg.foot_x for leg in robot.legs], dtype=float)
    foot_y = np.array([leg.foot_y for leg in robot.legs], dtype=float)
    distances = []
    for b in range(delta.shape[0]):
        x = heading = 0.0  # distance along the initial heading
        for t in range(delta.shape[1]):
            grounded = result.grounded[b, t]
            vx, vy, w = 0.0, 0.0, 0.0
            if grounded.any():
                fx, fy = foot_x[grounded] - back_before[b, t, grounded], foot_y[grounded]
                rows = np.zeros((2 * len(fx), 3))
                rows[0::2, 0], rows[0::2, 2], rows[1::2, 1], rows[1::2, 2] = 1, -fy, 1, fx
                rhs = np.zeros(2 * len(fx))
                rhs[0::2] = delta[b, t, grounded]
                vx, vy, w = np.linalg.lstsq(rows, rhs, rcond=None)[0]
            vx = result.movement[b, t] / SUBUNITS  # keep the model's own forward movement and penalties
            x += vx * np.cos(heading) - vy * np.sin(heading)
            heading += w
        distances.append(x / 100)
    return np.array(distances)


def main(directories):
    robot = default_robot()
    sequences = [s.sequence for d in directories for s in load_snapshots(d)]
    result = evaluate(robot, expand(sequences, DISTANCE_ACTIVATIONS))
    physics = simulate(robot, sequences)
    distance = [r.distance_cm for r in physics]
    walked = [r.walked_cm for r in physics]
    print(f"{len(sequences)} snapshot gaits from {', '.join(directories)}")
    variants = {"model as it is": result.movement.sum(1) / (SUBUNITS * 100),
                "support half-way": half_way(robot, result), "rigid planar motion": rigid_motion(robot, result)}
    for name, model in variants.items():
        print(f"{name:22} r(physics distance) {pearson(model, distance):6.3f}   "
              f"r(walked) {pearson(model, walked):6.3f}")


if __name__ == "__main__":
    main(sys.argv[1:])
