"""The ServoBot leg-state model: robot descriptions, activations, and the per-activation fitness.

This package imports none of gaitkit's other packages; they all build on it.
"""

from .activation import LEFT_LEGS, LEG_COUNT, RIGHT_LEGS, horizontal_bit, mirror, vertical_bit
from .errors import InputError
from .robot import Leg, Robot, default_robot, load_robot, parse_robot
from .sequence import ActivationSequence

__all__ = [
    "LEFT_LEGS",
    "LEG_COUNT",
    "RIGHT_LEGS",
    "ActivationSequence",
    "InputError",
    "Leg",
    "Robot",
    "default_robot",
    "horizontal_bit",
    "load_robot",
    "mirror",
    "parse_robot",
    "vertical_bit",
]
