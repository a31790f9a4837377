"""The robot compiled for the model's kernel: each leg's positions as a small automaton, and balance by table.

A leg's vertical and horizontal positions move independently, each by its own bit, clamped at its limits,
by the shares of :func:`sim.rules.rate_share` (the whole rate at once in the paper profile). So the positions
one coordinate takes from the start posture, activation by activation (half 0 then half 1 with one bit), form a
finite set: :func:`automaton`
numbers them and tabulates each move as a jump between numbers. The kernel then carries numbers, not positions.

Balance (:func:`sim.rules.support_holds`) depends only on which legs are grounded and where their
feet stand, that is, on the grounded legs' horizontal numbers. Where those take few values (the default
robot: seven per leg; a leg whose throw its rate does not halve evenly, a dozen or two) every case is decided
once, here, into :class:`Legs` ``.support``: one verdict (:func:`verdict`: holds at the balance margin, holds
only without it, or not) per (grounded mask, horizontal number of each grounded leg), at most
:data:`SUPPORT_TABLE_LIMIT` of them. Beyond that (legs with hundreds of positions) ``.support`` is empty
and the kernel decides each case as it meets it (measured: 1.9-2.1 times the time on random chromosomes;
about the same on a generation's offspring, whose genes the kernel's memo mostly replays).
"""

from dataclasses import dataclass
from functools import lru_cache

import numba
import numpy as np

from .model import belly_corners, profile_number
from .rules import HELPERS, PAPER, SUBUNITS, move, rate_share, support_holds


def _compiled_helper(helper):
    """Have numba compile a rule's call of ``helper`` (a plain function) as the helper itself, inlined: the rule
    stays the one definition both sides run, and the support test in the kernel's innermost loop pays no call
    (a plain compiled call made it about 3 times slower)."""
    @numba.extending.overload(helper, inline="always", strict=False)
    def implementation(*args):
        return helper

    return implementation


for _helper in HELPERS:
    _compiled_helper(_helper)      # before any rule is compiled

__all__ = ["HOLDS", "INSIDE", "OUT", "SUPPORT_TABLE_LIMIT", "Legs", "automaton", "compile_robot", "supported",
           "verdict"]

#: The largest balance table built (verdicts, one byte each); beyond it the kernel decides case by case.
SUPPORT_TABLE_LIMIT = 1 << 22

#: Columns of :attr:`Legs.body`.
COM_X, COM_Y, TOLERANCE, PENALTY, WEIGHT, MARGIN, PROFILE, TIPPED, BELLY_FRONT, BELLY_REAR, BELLY_HALF_Y = range(11)
#: :attr:`Legs.support`'s verdicts: the feet cannot hold the CoM, they hold it at the balance margin, or it is
#: inside their polygon but nearer than the margin to an edge (where the gaitkit profile's body rocks).
OUT, HOLDS, INSIDE = 0, 1, 2


@dataclass(frozen=True, eq=False)
class Legs:
    """One robot as the kernel's arrays (every leg padded to the largest automaton; ``[leg, number]``)."""

    up: np.ndarray              #: (6, U) vertical position of each number
    up_next: np.ndarray         #: (6, U, bit, half) number after a vertical half-move
    up_start: np.ndarray        #: (6,) number of the start posture
    back: np.ndarray            #: (6, H) horizontal position of each number
    back_next: np.ndarray       #: (6, H, bit, half)
    back_moved: np.ndarray      #: (6, H, bit, half) how far that half-move takes the foot back
    back_start: np.ndarray      #: (6,)
    foot_x: np.ndarray          #: (6,) foot x completely forward
    foot_y: np.ndarray          #: (6,)
    body: np.ndarray            #: com x, com y, contact tolerance, penalty (subunits), asymmetry weight, margin,
                                #: profile, tipped percent, the belly's front x, rear x, half width (the columns above)
    support: np.ndarray         #: int8 verdicts (OUT, HOLDS, INSIDE), empty when too large (module docstring)
    support_base: np.ndarray    #: (64,) where each grounded mask's verdicts start
    support_stride: np.ndarray  #: (64, 6) per mask, each leg's number's stride (0 for legs not grounded)


_move = numba.njit(cache=True)(move)


@numba.njit(cache=True)
def _reach(start, on_0, off_0, on_1, off_1, low, high):
    """The moves of :func:`automaton` from ``start``, over positions ``base ..`` (each held as its offset from
    ``base``): which positions are boundaries and middles, and each boundary's middle and each middle's end by
    bit (-1: no such move)."""
    base = min(low, start)
    span = max(high, start) - base + 1
    boundary = np.zeros(span, dtype=np.bool_)
    middle = np.zeros(span, dtype=np.bool_)
    to_middle = np.full((span, 2), -1, dtype=np.int64)
    to_end = np.full((span, 2), -1, dtype=np.int64)
    stack = np.empty(span, dtype=np.int64)
    boundary[start - base] = True
    stack[0] = start
    top = 1
    while top:
        top -= 1
        position = stack[top]
        for bit in range(2):
            half = _move(position, bit, on_0, off_0, low, high)
            to_middle[position - base, bit] = half - base
            middle[half - base] = True
            end = _move(half, bit, on_1, off_1, low, high)
            to_end[half - base, bit] = end - base
            if not boundary[end - base]:
                boundary[end - base] = True
                stack[top] = end
                top += 1
    return base, boundary, middle, to_middle, to_end


@lru_cache(maxsize=4096)
def automaton(start, on, off, low, high, profile):
    """Every position a coordinate takes from ``start`` moving by ``on`` (bit 1, clamped at ``high``) or ``off``
    (bit 0, at ``low``) per activation, half by half: the sorted positions at activation boundaries and middles,
    and the (count, 2, 2) table of the number each (bit, half) move leads to.

    An activation moves both halves with one bit, half 0 from a boundary and half 1 from a middle; the table
    holds only those moves (the others, never made, lead nowhere: to the position's own number). Closing over
    every move from every position instead would, for a rate that does not halve evenly, reach nearly every
    position of the throw.

    Compiled and cached: a calibration builds thousands of robots that differ in a leg or two (in Python, the
    automata were most of a refit's time). The positions are a tuple and the table is read-only.
    """
    base, boundary, middle, to_middle, to_end = _reach(start, rate_share(on, profile, 0), rate_share(off, profile, 0),
                                                       rate_share(on, profile, 1), rate_share(off, profile, 1),
                                                       low, high)
    offsets = np.flatnonzero(boundary | middle)
    number = np.full(len(boundary), -1, dtype=np.int64)
    number[offsets] = np.arange(len(offsets))
    jumps = np.empty((len(offsets), 2, 2), dtype=np.int64)
    own = np.arange(len(offsets))[:, None]
    for half, table in enumerate((to_middle, to_end)):
        target = table[offsets]
        jumps[:, :, half] = np.where(target >= 0, number[np.maximum(target, 0)], own)
    jumps.setflags(write=False)
    return tuple((offsets + base).tolist()), jumps


def _padded(automata):
    """Stack per-leg (positions, jumps) padded to the longest (padding repeats the last position)."""
    size = max(len(p) for p, _ in automata)
    positions = np.array([(*p, *[p[-1]] * (size - len(p))) for p, _ in automata], dtype=np.int64)
    jumps = np.zeros((len(automata), size, 2, 2), dtype=np.int64)
    for leg, (_, table) in enumerate(automata):
        jumps[leg, :len(table)] = table
    return positions, jumps


#: sim.rules.support_holds compiled: (feet_x, feet_y, grounded mask, com x, com y, margin) -> balanced.
supported = numba.njit(cache=True)(support_holds)


@numba.njit(cache=True)
def _fill(support, base, sizes, back, foot_x, foot_y, body):
    """Every verdict of the table: for each mask of three or more legs, each combination of their numbers
    (in :func:`_support_layout`'s order: mixed radix, leg 0's number fastest)."""
    feet_x = np.empty(6, dtype=np.int64)
    for mask in range(64):
        legs = 0
        for i in range(6):
            legs += (mask >> i) & 1
        if legs < 3:
            continue
        count = 1
        for i in range(6):
            if (mask >> i) & 1:
                count *= sizes[i]
        for case in range(count):
            rest = case
            for i in range(6):
                feet_x[i] = foot_x[i]
                if (mask >> i) & 1:
                    feet_x[i] = foot_x[i] - back[i, rest % sizes[i]]
                    rest //= sizes[i]
            support[base[mask] + case] = verdict(feet_x, foot_y, mask, body)
    return support


@numba.njit(cache=True)
def verdict(feet_x, feet_y, mask, body):
    """:data:`HOLDS` if the feet in ``mask`` hold the CoM at the balance margin (:func:`sim.rules.support_holds`),
    :data:`INSIDE` if only without it, else :data:`OUT`."""
    if supported(feet_x, feet_y, mask, body[COM_X], body[COM_Y], body[MARGIN]):
        return HOLDS
    if body[MARGIN] > 0 and supported(feet_x, feet_y, mask, body[COM_X], body[COM_Y], 0):
        return INSIDE
    return OUT


def _support_layout(sizes, limit):
    """Per mask of three or more legs its base offset and per-leg strides (mixed radix, leg 0 fastest), and
    the verdicts in all; None if they would be more than ``limit``."""
    base = np.zeros(64, dtype=np.int64)
    stride = np.zeros((64, 6), dtype=np.int64)
    total = 0
    for mask in range(64):
        if bin(mask).count("1") < 3:
            continue
        base[mask] = total
        step = 1            # Python integers: with large automata the product outgrows int64
        for i in range(6):
            if mask >> i & 1:
                stride[mask, i] = step
                step *= int(sizes[i])
                if total + step > limit:
                    return None
        total += step
    return base, stride, total


def compile_robot(robot, support_limit=None):
    """The kernel's :class:`Legs` for ``robot``; a balance table only up to ``support_limit`` verdicts
    (default :data:`SUPPORT_TABLE_LIMIT`)."""
    return _compiled(robot, SUPPORT_TABLE_LIMIT if support_limit is None else support_limit)


@lru_cache(maxsize=64)
def _compiled(robot, support_limit):
    profile = profile_number(robot)
    vertical = [automaton(leg.start_up, leg.rate_up, leg.rate_down, leg.max_down, leg.max_up, profile)
                for leg in robot.legs]
    horizontal = [automaton(leg.start_back, leg.rate_back, leg.rate_forward, 0, leg.max_back, profile)
                  for leg in robot.legs]
    up, up_next = _padded(vertical)
    back, back_next = _padded(horizontal)
    foot_x = np.array([leg.foot_x for leg in robot.legs], dtype=np.int64)
    foot_y = np.array([leg.foot_y for leg in robot.legs], dtype=np.int64)
    # The paper applies Figure 3 once per activation: its whole penalty at once, and no balance margin.
    penalty = robot.balance_penalty * SUBUNITS // (1 if profile == PAPER else 2)
    margin = 0 if profile == PAPER else robot.balance_margin
    body = np.array([robot.com_x, robot.com_y, robot.contact_tolerance, penalty, robot.asymmetry_weight, margin,
                     profile, robot.tipped_percent, *belly_corners(robot)], dtype=np.int64)
    sizes = np.array([len(p) for p, _ in horizontal], dtype=np.int64)
    layout = _support_layout(sizes, support_limit)
    if layout is None:
        support, base, stride = np.zeros(0, dtype=np.int8), np.zeros(64, dtype=np.int64), np.zeros((64, 6), np.int64)
    else:
        base, stride, total = layout
        support = _fill(np.zeros(total, dtype=np.int8), base, sizes, back, foot_x, foot_y, body)
    start = (np.array([p.index(leg.start_up) for leg, (p, _) in zip(robot.legs, vertical, strict=True)]),
             np.array([p.index(leg.start_back) for leg, (p, _) in zip(robot.legs, horizontal, strict=True)]))
    moved = np.take_along_axis(back, back_next.reshape(6, -1), axis=1).reshape(back_next.shape) - back[:, :, None, None]
    return Legs(up, up_next, start[0].astype(np.int64), back, back_next, moved, start[1].astype(np.int64), foot_x,
                foot_y, body, support, base, stride)
