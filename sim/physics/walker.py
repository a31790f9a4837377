"""A robot that walks gaits and says what they did: the physics stand-in behind the interface a real robot uses.

Calibration and anytime learning need only this: ``walker.walk(labelled, activations)`` plays each
``(label, sequence)`` for ``activations`` and returns a :class:`~sim.measurements.Walk` per gait (distance,
lateral drift, heading change). :class:`PhysicsWalker` answers from MuJoCo; a real robot answers from a tape
measure, through the same method (an interactive one is issue 15's next step).
"""

from ..measurements import Walk

__all__ = ["PhysicsWalker"]


class PhysicsWalker:
    """Walks gaits on the physics stand-in of ``robot`` (its TOML's legs and ``[physics]``)."""

    def __init__(self, robot, nthread=None):
        from .simulate import PhysicsRobot

        self.robot = robot
        self._physics = PhysicsRobot(robot, nthread)

    def walk(self, labelled, activations):
        """One :class:`Walk` per ``(label, sequence)``, each played from the settled start posture."""
        labelled = list(labelled)
        results = self._physics.run([sequence.activations(activations) for _, sequence in labelled])
        return [Walk(sequence, activations, r.distance_cm, r.lateral_cm, r.heading_deg, label)
                for (label, sequence), r in zip(labelled, results, strict=True)]
