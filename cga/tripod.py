"""The tripod verdict: does a gait support the robot alternately on legs 0, 3, 4 and on legs 1, 2, 5?

On the model, after the tail and three passes of the cycle (the steady state), every activation of the
next pass must leave either exactly one tripod on the ground or all six legs, and each tripod must be
the one on the ground at least once: the two tripods in antiphase.
"""

from gaitkit.sim.model import simulate

__all__ = ["TRIPODS", "is_tripod"]

#: The two tripods: right front and rear with left middle, and the other three.
TRIPODS = (frozenset({0, 3, 4}), frozenset({1, 2, 5}))
_ALL = frozenset(range(6))
_WARM_UP_PASSES = 3


def is_tripod(robot, sequence):
    """True if ``sequence`` (an ActivationSequence) is a tripod gait on ``robot``'s model."""
    period = len(sequence.cycle)
    steps = simulate(robot, sequence.activations(len(sequence.tail) + (_WARM_UP_PASSES + 1) * period))
    supports = [frozenset(i for i, g in enumerate(s.grounded) if g) for s in steps[-period:]]
    return all(s in (*TRIPODS, _ALL) for s in supports) and all(t in supports for t in TRIPODS)
