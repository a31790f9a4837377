"""The scalar reference model: one robot, one activation at a time (the paper's Figures 2 and 3).

This is the golden model: the batch evaluator and the HDL are checked against it. Every quantity is an
integer; forward movement is kept in sixtieths of a length unit (:data:`SUBUNITS`) so that the mean over
one to six grounded legs, and over one to three legs per side, is exact. ``docs/model.md`` gives the
formulas and ties each to the paper.
"""

from dataclasses import dataclass
from itertools import combinations

from .activation import LEFT_LEGS, LEG_COUNT, RIGHT_LEGS, horizontal_bit, vertical_bit

__all__ = [
    "DISTANCE_ACTIVATIONS",
    "FITNESS_ACTIVATIONS",
    "SUBUNITS",
    "LegsState",
    "Step",
    "distance",
    "fitness",
    "initial_state",
    "simulate",
    "step",
    "subunits_to_cm",
    "subunits_to_mm",
    "support_contains_com",
    "support_holds",
]

#: Movement is counted in 1/60 of a length unit: 60 is divisible by every grounded-leg count 1..6.
SUBUNITS = 60
#: The paper reports distance travelled in 300 activations ...
DISTANCE_ACTIVATIONS = 300
#: ... and computes fitness over 100.
FITNESS_ACTIVATIONS = 100
#: Every pair of legs: the candidate edges of a support polygon.
PAIRS = tuple(combinations(range(LEG_COUNT), 2))


@dataclass(frozen=True)
class LegsState:
    """Current vertical (``up``) and horizontal (``back``) position of each leg."""

    up: tuple
    back: tuple


@dataclass(frozen=True)
class Step:
    """What one activation did: the state after it and the quantities of Figure 3."""

    activation: int
    state: LegsState        #: leg positions after the activation
    grounded: tuple         #: the probable legs on the ground at the activation's end (bools, leg order)
    belly_down: bool        #: at the end no foot reaches below the belly: the body lies on it
    balanced: bool          #: the support polygon held the centre of mass in both halves
    thrust_right: int       #: backward movement of the grounded right legs, summed over both halves
    thrust_left: int        #: the same for the left legs
    movement: int           #: forward movement credited, in sixtieths of a length unit


def initial_state(robot):
    """The robot's starting posture."""
    return LegsState(tuple(leg.start_up for leg in robot.legs), tuple(leg.start_back for leg in robot.legs))


def support_contains_com(robot, feet_x, grounded):
    """True if the grounded feet can hold the body: at least three of them, not all on one line, and the
    centre of mass inside their support polygon, at least ``robot.balance_margin`` from every edge.

    ``feet_x`` are the feet's current x positions; their y never changes. See :func:`support_holds`.
    """
    mask = sum(1 << i for i in range(LEG_COUNT) if grounded[i])
    return support_holds(feet_x, [leg.foot_y for leg in robot.legs], mask, robot.com_x, robot.com_y,
                         robot.balance_margin)


def support_holds(feet_x, feet_y, mask, com_x, com_y, margin):
    """:func:`support_contains_com` for the feet in ``mask`` (bit i = leg i) at (``feet_x``, ``feet_y``).

    Exact in integers: an edge is a line through two grounded feet with every grounded foot on one (closed)
    side of it, and the CoM's distance ``cross / |b - a|`` to it is compared squared. Integers and loops only,
    so that the compiled fitness kernel (``cga.legs``) runs this very function.
    """
    count = 0
    for i in range(LEG_COUNT):
        count += (mask >> i) & 1
    if count < 3:
        return False
    collinear = True
    for a in range(LEG_COUNT):
        for b in range(a + 1, LEG_COUNT):
            if not ((mask >> a) & 1 and (mask >> b) & 1):
                continue
            ax, ay = feet_x[a], feet_y[a]
            dx, dy = feet_x[b] - ax, feet_y[b] - ay
            if dx == 0 and dy == 0:
                continue
            left = right = True
            for k in range(LEG_COUNT):
                if (mask >> k) & 1:
                    side = dx * (feet_y[k] - ay) - dy * (feet_x[k] - ax)
                    left &= side >= 0
                    right &= side <= 0
            if left and right:
                continue
            collinear = False
            if not (left or right):
                continue
            com = dx * (com_y - ay) - dy * (com_x - ax)
            if right:
                com = -com
            if com < 0 or com * com < margin * margin * (dx * dx + dy * dy):
                return False
    return not collinear


def half_rate(rate, half):
    """The part of a per-activation ``rate`` covered in ``half`` 0 (floor of half) or 1 (the rest).

    Clamped moves in one direction compose, so the two halves end exactly where one whole move would.
    """
    first = rate // 2
    return first if half == 0 else rate - first


def _half_step(robot, up, back, activation, half):
    """Steps 1-6 of Figure 3 over one half of an activation; returns the new positions and the results."""
    legs = robot.legs
    # 1) vertical movement
    new_up = []
    for i, leg in enumerate(legs):
        if vertical_bit(activation, i):
            new_up.append(min(up[i] + half_rate(leg.rate_up, half), leg.max_up))
        else:
            new_up.append(max(up[i] - half_rate(leg.rate_down, half), leg.max_down))
    # 2) probable legs on the ground and balance: the rigid body rests on its lowest feet; with no foot
    #    below the belly plane it lies on its belly. Balance uses the feet where they stand before step 3.
    lowest = min(new_up)
    belly_down = lowest >= 0
    grounded = tuple(not belly_down and u < 0 and u <= lowest + robot.contact_tolerance for u in new_up)
    feet_x = [leg.foot_x - back[i] for i, leg in enumerate(legs)]
    balanced = support_contains_com(robot, feet_x, grounded)
    # 3) horizontal movement
    new_back = []
    for i, leg in enumerate(legs):
        if horizontal_bit(activation, i):
            new_back.append(min(back[i] + half_rate(leg.rate_back, half), leg.max_back))
        else:
            new_back.append(max(back[i] - half_rate(leg.rate_forward, half), 0))
    # 4) forward movement: the mean backward movement of the grounded feet
    delta = [new_back[i] - back[i] for i in range(LEG_COUNT)]
    count = sum(grounded)
    movement = (SUBUNITS // count) * sum(d for d, g in zip(delta, grounded, strict=True) if g) if count else 0
    # 5) out of balance, for half an activation
    if not balanced:
        movement -= SUBUNITS // 2 * robot.balance_penalty
    # 6) asymmetric thrust: the per-side means of the grounded legs' backward movement differ
    thrust_right = sum(delta[i] for i in RIGHT_LEGS if grounded[i])
    thrust_left = sum(delta[i] for i in LEFT_LEGS if grounded[i])
    count_right = sum(grounded[i] for i in RIGHT_LEGS)
    count_left = sum(grounded[i] for i in LEFT_LEGS)
    if count_right and count_left:
        # Per-side means in sixtieths are multiples of 10, so half their difference is exact.
        difference = (SUBUNITS // count_right) * thrust_right - (SUBUNITS // count_left) * thrust_left
        movement -= robot.asymmetry_weight * abs(difference) // 2
    return new_up, new_back, grounded, belly_down, balanced, thrust_right, thrust_left, movement


def step(robot, state, activation):
    """Apply one activation: Figure 3's steps 1-6 at its middle and at its end; returns the :class:`Step`.

    A servo moves at its rate through the whole 100 ms, so the model looks twice per activation: legs that
    swap support cross half-way, and only then do the newly lowered feet carry the body.
    """
    up, back = state.up, state.back
    movement = thrust_right = thrust_left = 0
    balanced = True
    for half in (0, 1):
        up, back, grounded, belly_down, half_balanced, right, left, moved = _half_step(robot, up, back,
                                                                                         activation, half)
        balanced &= half_balanced
        thrust_right += right
        thrust_left += left
        movement += moved
    new_state = LegsState(tuple(up), tuple(back))
    return Step(activation, new_state, grounded, belly_down, balanced, thrust_right, thrust_left, movement)


def simulate(robot, activations, state=None):
    """Apply ``activations`` in order from ``state`` (default: the start posture); one :class:`Step` each."""
    state = initial_state(robot) if state is None else state
    steps = []
    for activation in activations:
        result = step(robot, state, activation)
        steps.append(result)
        state = result.state
    return steps


def distance(robot, sequence, count=DISTANCE_ACTIVATIONS):
    """Forward movement (sixtieths) over ``count`` activations of ``sequence`` from the start posture."""
    return sum(s.movement for s in simulate(robot, sequence.activations(count)))


def fitness(robot, sequence, count=FITNESS_ACTIVATIONS):
    """The paper's fitness: the same movement over 100 activations (tail once, then the cycle)."""
    return distance(robot, sequence, count)


def subunits_to_mm(value):
    """Sixtieths of 0.1 mm to millimetres."""
    return value / (SUBUNITS * 10)


def subunits_to_cm(value):
    """Sixtieths of 0.1 mm to centimetres (the paper's unit)."""
    return value / (SUBUNITS * 100)
