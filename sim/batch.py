"""The batch evaluator: the model of :mod:`sim.model` over many activation sequences at once (numpy).

Same definition, second implementation: the tests check that it agrees with the scalar reference exactly.
Leg positions evolve leg by leg, so only the clamped position updates loop over time; grounding, balance
and movement are then computed for every sequence and activation in one vectorised pass.
"""

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .activation import ACTIVATION_BITS, LEFT_LEGS, LEG_COUNT, RIGHT_LEGS
from .model import PAIRS, SUBUNITS, half_rate

__all__ = ["BatchResult", "evaluate", "expand", "total_movement"]

_VERTICAL_SHIFTS = np.array([ACTIVATION_BITS - 1 - 2 * i for i in range(LEG_COUNT)], dtype=np.int64)
_HORIZONTAL_SHIFTS = _VERTICAL_SHIFTS - 1
#: SUBUNITS // n for n grounded legs (0 for none: no legs, no movement).
_SHARE = np.array([0] + [SUBUNITS // n for n in range(1, LEG_COUNT + 1)], dtype=np.int64)
_RIGHT = np.isin(np.arange(LEG_COUNT), RIGHT_LEGS)
_LEFT = np.isin(np.arange(LEG_COUNT), LEFT_LEGS)


@dataclass(frozen=True)
class BatchResult:
    """Per sequence ``b`` and activation ``t``: the state after it and the Figure 3 quantities."""

    up: np.ndarray            #: (B, N, 6) vertical positions after each activation
    # grounded, belly_down: at each activation's end; balanced: in both halves; thrust and movement: summed
    back: np.ndarray          #: (B, N, 6) horizontal positions after each activation
    grounded: np.ndarray      #: (B, N, 6) bool
    belly_down: np.ndarray    #: (B, N) bool
    balanced: np.ndarray      #: (B, N) bool
    thrust_right: np.ndarray  #: (B, N)
    thrust_left: np.ndarray   #: (B, N)
    movement: np.ndarray      #: (B, N) sixtieths of a length unit


@lru_cache(maxsize=64)
def _leg_arrays(robot):
    fields = ("foot_x", "foot_y", "max_up", "max_down", "max_back", "start_up", "start_back",
              "rate_up", "rate_down", "rate_back", "rate_forward")
    arrays = {f: np.array([getattr(leg, f) for leg in robot.legs], dtype=np.int64) for f in fields}
    for half in (0, 1):
        arrays[f"raised{half}"] = np.array([half_rate(r, half) for r in arrays["rate_up"]])
        arrays[f"lowered{half}"] = -np.array([half_rate(r, half) for r in arrays["rate_down"]])
        arrays[f"pushed{half}"] = np.array([half_rate(r, half) for r in arrays["rate_back"]])
        arrays[f"returned{half}"] = -np.array([half_rate(r, half) for r in arrays["rate_forward"]])
    return arrays


def _positions(legs, vertical_bits, horizontal_bits, count):
    """Leg positions at every half-activation boundary: index 2t is activation t's start, 2t+1 its middle."""
    batch = vertical_bits.shape[0]
    up = np.broadcast_to(legs["start_up"], (batch, LEG_COUNT)).copy()
    back = np.broadcast_to(legs["start_back"], (batch, LEG_COUNT)).copy()
    ups = np.empty((batch, 2 * count + 1, LEG_COUNT), dtype=np.int64)
    backs = np.empty((batch, 2 * count + 1, LEG_COUNT), dtype=np.int64)
    ups[:, 0], backs[:, 0] = up, back
    for t in range(count):
        for half in (0, 1):
            up = np.clip(up + np.where(vertical_bits[:, t], legs[f"raised{half}"], legs[f"lowered{half}"]),
                         legs["max_down"], legs["max_up"])
            back = np.clip(back + np.where(horizontal_bits[:, t], legs[f"pushed{half}"], legs[f"returned{half}"]),
                           0, legs["max_back"])
            ups[:, 2 * t + 1 + half] = up
            backs[:, 2 * t + 1 + half] = back
    return ups, backs


def _balance(robot, grounded, feet_x):
    """:func:`sim.model.support_contains_com` for every sequence and activation at once."""
    ys = [leg.foot_y for leg in robot.legs]
    px, py, margin = robot.com_x, robot.com_y, robot.balance_margin
    shape = grounded.shape[:-1]
    noncollinear = np.zeros(shape, dtype=bool)
    violated = np.zeros(shape, dtype=bool)
    for a, b in PAIRS:
        xa, xb, dy = feet_x[..., a], feet_x[..., b], ys[b] - ys[a]
        dx = xb - xa
        pair = grounded[..., a] & grounded[..., b] & ((dx != 0) | (dy != 0))
        left = pair.copy()
        right = pair.copy()
        for k in range(LEG_COUNT):
            if k in (a, b):
                continue
            side = dx * (ys[k] - ys[a]) - dy * (feet_x[..., k] - xa)
            off = ~grounded[..., k]
            left &= off | (side >= 0)
            right &= off | (side <= 0)
        noncollinear |= pair & ~(left & right)
        com = dx * (py - ys[a]) - dy * (px - xa)
        com = np.where(right, -com, com)
        short = (com < 0) | (com * com < margin * margin * (dx * dx + dy * dy))
        violated |= (left ^ right) & short
    return (grounded.sum(axis=-1) >= 3) & noncollinear & ~violated


def evaluate(robot, activations):
    """Run the model on a (B, N) array of activations, each row from the start posture."""
    activations = np.asarray(activations, dtype=np.int64)
    if activations.ndim != 2:
        raise ValueError(f"activations must be a (sequences, activations) array, got shape {activations.shape}")
    legs = _leg_arrays(robot)
    count = activations.shape[1]
    vertical_bits = ((activations[..., None] >> _VERTICAL_SHIFTS) & 1).astype(bool)
    horizontal_bits = ((activations[..., None] >> _HORIZONTAL_SHIFTS) & 1).astype(bool)
    ups, backs = _positions(legs, vertical_bits, horizontal_bits, count)
    # The first half runs from each activation's start (2t) to its middle (2t+1), the second on to its end.
    first = _half(robot, legs, ups[:, 1::2], backs[:, 0:-1:2], backs[:, 1::2])
    second = _half(robot, legs, ups[:, 2::2], backs[:, 1::2], backs[:, 2::2])
    return BatchResult(up=ups[:, 2::2], back=backs[:, 2::2], grounded=second.grounded,
                       belly_down=second.belly_down, balanced=first.balanced & second.balanced,
                       thrust_right=first.thrust_right + second.thrust_right,
                       thrust_left=first.thrust_left + second.thrust_left,
                       movement=first.movement + second.movement)


def _half(robot, legs, ups, before, after):
    """Figure 3's steps 1-6 over one half of every activation (positions after it, feet before it)."""
    lowest = ups.min(axis=-1)
    belly_down = lowest >= 0
    grounded = ~belly_down[..., None] & (ups < 0) & (ups <= lowest[..., None] + robot.contact_tolerance)
    balanced = _balance(robot, grounded, legs["foot_x"] - before)
    delta = np.where(grounded, after - before, 0)
    movement = _SHARE[grounded.sum(axis=-1)] * delta.sum(axis=-1)
    movement -= np.where(balanced, 0, SUBUNITS // 2 * robot.balance_penalty)
    thrust_right = delta[..., _RIGHT].sum(axis=-1)
    thrust_left = delta[..., _LEFT].sum(axis=-1)
    count_right = grounded[..., _RIGHT].sum(axis=-1)
    count_left = grounded[..., _LEFT].sum(axis=-1)
    difference = _SHARE[count_right] * thrust_right - _SHARE[count_left] * thrust_left
    movement -= np.where((count_right > 0) & (count_left > 0), robot.asymmetry_weight * np.abs(difference) // 2, 0)
    return BatchResult(ups, after, grounded, belly_down, balanced, thrust_right, thrust_left, movement)


def total_movement(robot, activations):
    """Forward movement (sixtieths) summed over each row of a (B, N) activation array."""
    return evaluate(robot, activations).movement.sum(axis=1)


def expand(sequences, count):
    """A (len(sequences), count) array of the first ``count`` activations each sequence plays."""
    out = np.empty((len(sequences), count), dtype=np.int64)
    for row, sequence in enumerate(sequences):
        out[row] = sequence.activations(count)
    return out
