"""The scalar reference model: one robot, one activation at a time (the paper's Figures 2 and 3).

This is the golden model: the compiled kernel (:mod:`sim.kernel`) and the HDL are checked against it. It runs
the rules of :mod:`sim.rules` as they are (the kernel compiles the same functions), one leg at a time, and keeps
the body's planar pose. Lengths are integers in 0.1 mm; movement is kept in sixtieths of that (:data:`SUBUNITS`)
and headings in :data:`~sim.rules.HEADING_UNITS` per revolution. ``docs/model.md`` gives the formulas and ties
each to the paper.
"""

from dataclasses import dataclass
from functools import lru_cache

from .activation import LEG_COUNT, horizontal_bit, vertical_bit
from .rules import (
    GAITKIT,
    HEADING_UNITS,
    PAPER,
    PROFILES,
    SUBUNITS,
    body_motion,
    contact,
    credited_movement,
    displacement,
    landing_point,
    move,
    rate_share,
    rocked_motion,
    rocking_support,
    step_motion,
    straight_fitness,
    subunits,
    support_holds,
    trig,
)

__all__ = [
    "DISTANCE_ACTIVATIONS",
    "FITNESS_ACTIVATIONS",
    "SUBUNITS",
    "LegsState",
    "Pose",
    "Step",
    "Walk",
    "belly_corners",
    "distance",
    "fitness",
    "heading_degrees",
    "initial_state",
    "profile_number",
    "simulate",
    "step",
    "subunits_to_cm",
    "subunits_to_mm",
    "support_contains_com",
    "support_holds",
    "walk",
]

#: The paper reports distance travelled in 300 activations ...
DISTANCE_ACTIVATIONS = 300
#: ... and computes fitness over 100.
FITNESS_ACTIVATIONS = 100


@dataclass(frozen=True)
class LegsState:
    """Current vertical (``up``) and horizontal (``back``) position of each leg."""

    up: tuple
    back: tuple


@dataclass(frozen=True)
class Pose:
    """The body's planar pose relative to where it started: ``fine_x`` along the initial heading and ``fine_y``
    to its left, exact, in world positions (:data:`~sim.rules.POSITION_BITS` fractional bits below a subunit);
    ``heading`` counter-clockwise in :data:`~sim.rules.HEADING_UNITS`. ``x`` and ``y`` are the position in
    subunits. The paper profile keeps only ``x``, its credited movement."""

    fine_x: int = 0
    fine_y: int = 0
    heading: int = 0

    @property
    def x(self):
        return subunits(self.fine_x)

    @property
    def y(self):
        return subunits(self.fine_y)


@dataclass(frozen=True)
class Step:
    """What one activation did: the state and pose after it, and the quantities of Figure 3."""

    activation: int
    state: LegsState        #: leg positions after the activation
    pose: Pose              #: the body's pose after it
    grounded: tuple         #: the legs bearing load at the activation's end (bools, leg order)
    belly_down: bool        #: at the end no foot reaches below the belly: the body lies on it
    balanced: bool          #: the support held the centre of mass throughout the activation
    movement: int           #: forward movement along the initial heading in this activation, subunits


@dataclass(frozen=True)
class Walk:
    """Where a sequence took the body: ``distance`` along the initial heading and ``lateral`` across it (to the
    left), in subunits; ``heading`` turned counter-clockwise, in :data:`~sim.rules.HEADING_UNITS`."""

    distance: int
    lateral: int
    heading: int

    @property
    def distance_cm(self):
        return subunits_to_cm(self.distance)

    @property
    def lateral_cm(self):
        return subunits_to_cm(self.lateral)

    @property
    def heading_deg(self):
        return heading_degrees(self.heading)


def profile_number(robot):
    """The robot's model profile as :mod:`sim.rules` numbers it."""
    return PROFILES.index(robot.profile)


def initial_state(robot):
    """The robot's starting posture."""
    return LegsState(tuple(leg.start_up for leg in robot.legs), tuple(leg.start_back for leg in robot.legs))


@lru_cache(maxsize=64)
def belly_corners(robot):
    """The belly box the physics stand-in builds (:func:`sim.physics.mjcf.belly_box`), in length units, rounded:
    ``(front, rear, half_y)``, its corners at x = front or rear and y = +-half_y; its underside is the belly
    plane. :func:`sim.rules.rocking_support` lands on them."""
    from .physics.mjcf import LENGTH_UNIT_M, belly_box

    centre, half_x, half_y = belly_box(robot)
    return (round((centre + half_x) / LENGTH_UNIT_M), round((centre - half_x) / LENGTH_UNIT_M),
            round(half_y / LENGTH_UNIT_M))


def support_contains_com(robot, feet_x, grounded, margin=None):
    """True if the grounded feet can hold the body (:func:`sim.rules.support_holds`); ``feet_x`` are the feet's
    current x positions (their y never changes); ``margin`` defaults to the robot's balance margin."""
    mask = sum(1 << i for i in range(LEG_COUNT) if grounded[i])
    return support_holds(feet_x, [leg.foot_y for leg in robot.legs], mask, robot.com_x, robot.com_y,
                         robot.balance_margin if margin is None else margin)


def _half_step(robot, profile, up, back, activation, half):
    """Figure 3's steps over one half of an activation (the whole of it for the paper profile): the legs'
    positions after it, the body's motion (:func:`sim.rules.body_motion`; the paper profile's credited movement
    as ``forward``), the grounded legs, belly-down and balance."""
    legs = robot.legs
    feet_y = [leg.foot_y for leg in legs]
    # 1) vertical movement
    new_up = [move(up[i], vertical_bit(activation, i), rate_share(leg.rate_up, profile, half),
                   rate_share(leg.rate_down, profile, half), leg.max_down, leg.max_up) for i, leg in enumerate(legs)]
    # 2) the legs on the ground and balance, the feet where they stand before 3)
    mask, below = contact(new_up, robot.contact_tolerance)
    feet_x = [leg.foot_x - back[i] for i, leg in enumerate(legs)]
    margin = 0 if profile == PAPER else robot.balance_margin
    balanced = support_holds(feet_x, feet_y, mask, robot.com_x, robot.com_y, margin)
    if profile == GAITKIT and not balanced and below != mask:
        # A body that cannot stand on its lowest feet tips until every foot below the belly takes load.
        mask = below
        balanced = support_holds(feet_x, feet_y, mask, robot.com_x, robot.com_y, margin)
    # 3) horizontal movement
    new_back = [move(back[i], horizontal_bit(activation, i), rate_share(leg.rate_back, profile, half),
                     rate_share(leg.rate_forward, profile, half), 0, leg.max_back) for i, leg in enumerate(legs)]
    delta = [new_back[i] - back[i] for i in range(LEG_COUNT)]
    # 4-6) the body's movement
    if profile == PAPER:
        motion = (credited_movement(delta, mask, balanced, SUBUNITS * robot.balance_penalty,
                                    robot.asymmetry_weight), 0, 0)
    else:
        a = -1
        if not balanced and support_holds(feet_x, feet_y, mask, robot.com_x, robot.com_y, 0):
            # Inside the support but nearer than the margin to its weakest edge: the body rocks over that edge.
            a, b, m = rocking_support(feet_x, feet_y, new_up, mask, robot.com_x, robot.com_y, *belly_corners(robot))
        if a >= 0:
            landing = landing_point(m, feet_x, feet_y, delta, *belly_corners(robot))
            motion = rocked_motion(feet_x[a], feet_y[a], delta[a], feet_x[b], feet_y[b], delta[b], *landing)
        else:
            motion = body_motion(feet_x, feet_y, delta, mask, balanced, robot.com_x, robot.com_y,
                                 robot.tipped_percent, [0.0] * LEG_COUNT)
    grounded = tuple(bool((mask >> i) & 1) for i in range(LEG_COUNT))
    return new_up, new_back, motion, grounded, mask == 0, balanced


#: id(robot) -> (robot, its memo of :func:`_activation`): by identity, as :mod:`sim.kernel` keeps its tables
#: (hashing a robot, every leg's every field, would cost a good part of what the memo saves).
_MEMOS = {}
_MEMO_ROBOTS, _MEMO_ENTRIES = 16, 1 << 16


def _activation(robot, profile, state, activation):
    """Figure 3 at the activation's middle and end (the gaitkit profile) or once (the paper's), from ``state``:
    the state after it, its body-frame motion at its start (:func:`sim.rules.step_motion`), the grounded legs
    and belly-down at its end, and whether balance held throughout. A pure function of its arguments, so
    :func:`step` keeps its results per robot: a cyclic gait returns to the same states again and again."""
    up, back = state.up, state.back
    balanced = True
    motions = []
    for half in range(1 if profile == PAPER else 2):
        up, back, motion, grounded, belly_down, half_balanced = _half_step(robot, profile, up, back,
                                                                           activation, half)
        motions.append(motion)
        balanced &= half_balanced
    motion = motions[0] if profile == PAPER else step_motion(*motions[0], *motions[1], *trig(motions[0][2]))
    return LegsState(tuple(up), tuple(back)), motion, grounded, belly_down, balanced


def step(robot, state, activation, pose=None):
    """Apply one activation (:func:`_activation`); returns the :class:`Step`, with the pose moved on from
    ``pose`` (default: the start).

    The activation's motion in the body frame at its start moves the pose exactly
    (:func:`sim.rules.displacement`), facing the heading it had at the activation's start."""
    entry = _MEMOS.get(id(robot))
    if entry is None or entry[0] is not robot:
        if len(_MEMOS) >= _MEMO_ROBOTS:
            _MEMOS.clear()
        entry = _MEMOS[id(robot)] = (robot, {})
    memo = entry[1]
    key = (state, activation)
    result = memo.get(key)
    if result is None:
        if len(memo) >= _MEMO_ENTRIES:
            memo.clear()
        result = memo[key] = _activation(robot, profile_number(robot), state, activation)
    after, (forward, left, turn), grounded, belly_down, balanced = result
    start = Pose() if pose is None else pose
    dx, dy = displacement(forward, left, *trig(start.heading))
    pose = Pose(start.fine_x + dx, start.fine_y + dy, start.heading + turn)
    return Step(activation, after, pose, grounded, belly_down, balanced, pose.x - start.x)


def simulate(robot, activations, state=None):
    """Apply ``activations`` in order from ``state`` (default: the start posture and pose); one :class:`Step` each."""
    state = initial_state(robot) if state is None else state
    pose = Pose()
    steps = []
    for activation in activations:
        result = step(robot, state, activation, pose)
        steps.append(result)
        state, pose = result.state, result.pose
    return steps


def walk(robot, sequence, count=DISTANCE_ACTIVATIONS):
    """The :class:`Walk` of ``count`` activations of ``sequence`` from the start posture."""
    steps = simulate(robot, sequence.activations(count))
    pose = steps[-1].pose if steps else Pose()
    return Walk(pose.x, pose.y, pose.heading)


def distance(robot, sequence, count=DISTANCE_ACTIVATIONS):
    """Movement (subunits) along the initial heading over ``count`` activations of ``sequence``."""
    return walk(robot, sequence, count).distance


def fitness(robot, sequence, count=FITNESS_ACTIVATIONS, straight=False):
    """The paper's fitness: the distance over 100 activations (tail once, then the cycle); ``straight``:
    :func:`sim.rules.straight_fitness` of that walk instead."""
    if straight:
        result = walk(robot, sequence, count)
        return straight_fitness(result.distance, result.lateral, result.heading)
    return distance(robot, sequence, count)


def heading_degrees(value):
    """A heading in :data:`~sim.rules.HEADING_UNITS` as degrees."""
    return value * 360 / HEADING_UNITS


def subunits_to_mm(value):
    """Sixtieths of 0.1 mm to millimetres."""
    return value / (SUBUNITS * 10)


def subunits_to_cm(value):
    """Sixtieths of 0.1 mm to centimetres (the paper's unit)."""
    return value / (SUBUNITS * 100)
