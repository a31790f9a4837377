"""Gait analysis: what one steady-state cycle of a gait does on the leg-state model.

From the model's ground contacts (:func:`sim.model.simulate`): each leg's stance/swing timeline, duty factors,
stance-onset phases relative to leg 0, the stride period, the fewest legs in stance, the static stability margin,
and a classification (tripod, ripple/tetrapod, wave/metachronal or other) with the evidence behind it.
``docs/analysis.md`` defines every quantity.

Two tripod verdicts live here, under two names, because they answer two questions:

* :func:`tripod_in_nature`, the paper's "tripod in nature": the two :data:`TRIPODS` alternately support the
  robot (each activation leaves one of them or all six legs on the ground). The CGA's experiment records it.
* the **gait class** "tripod" (:func:`classify`): the stricter phase test, both tripods touching down *and*
  lifting off half a stride apart. A tripod whose two halves stand unequally long is a tripod in nature and
  of class "other"; the commands print both, named.

The steady state always exists: a leg's positions depend only on its own bits, and one cycle maps each
coordinate through a composition of clamped additions, a non-decreasing map of an integer interval, whose
orbits are monotone and so reach a fixed point within the coordinate's range. :func:`steady_cycle` still
bounds its search and raises :class:`NotPeriodicError` past the bound.
"""

import math
from dataclasses import dataclass, replace

from .activation import LEG_COUNT, LEG_LABELS
from .model import DISTANCE_ACTIVATIONS, initial_state, simulate, step, subunits_to_cm

__all__ = [
    "CLASSES",
    "DEFAULT_TOLERANCE",
    "TRIPODS",
    "GaitAnalysis",
    "NotPeriodicError",
    "SteadyCycle",
    "analyse",
    "classify",
    "stability_margin",
    "steady_cycle",
    "tripod_in_nature",
]

#: The classes :func:`classify` returns.
CLASSES = ("tripod", "ripple/tetrapod", "wave/metachronal", "other")
#: The two tripods: legs 0, 3, 4 (R1, L2, R3) and legs 1, 2, 5 (L1, R2, L3), each the front and rear leg
#: of one side with the middle leg of the other.
TRIPODS = ((0, 3, 4), (1, 2, 5))
#: :func:`tripod_in_nature` judges the pass of the cycle that follows this many warm-up passes after the tail.
IN_NATURE_WARM_UP_PASSES = 3
#: Each side's legs from rear to front, right then left.
_SIDES = (("right", (4, 2, 0)), ("left", (5, 3, 1)))
#: Default phase tolerance, as a fraction of the stride.
DEFAULT_TOLERANCE = 0.1


class NotPeriodicError(ValueError):
    """The leg state at the start of a cycle did not repeat within the search bound."""


@dataclass(frozen=True)
class SteadyCycle:
    """One steady-state cycle: the steps it plays and where it starts in the played sequence."""

    start: int          #: index (in the played activations) of the cycle's first activation
    settle_cycles: int  #: cycle repetitions played after the tail before the steady state
    steps: tuple        #: :class:`sim.model.Step` for each activation of the cycle
    back_before: tuple  #: each step's horizontal leg positions before it (the model's balance positions)


def steady_cycle(robot, sequence, max_cycles=None):
    """Play the tail, then the cycle until the leg state at a cycle's start repeats; return that cycle.

    ``max_cycles`` bounds the search (default: one more than the largest throw of any leg, which the
    monotonicity argument in the module docstring guarantees is enough).
    """
    if max_cycles is None:
        max_cycles = 2 + max(max(leg.max_up - leg.max_down, leg.max_back) for leg in robot.legs)
    if max_cycles < 1:
        raise ValueError(f"max_cycles must be >= 1, got {max_cycles}")
    state = initial_state(robot)
    for activation in sequence.tail:
        state = step(robot, state, activation).state
    seen = {}
    for repetition in range(max_cycles + 1):
        if state in seen:
            first = seen[state]
            # The monotone argument makes the period one cycle; a longer one would still be analysed whole.
            return _replay(robot, sequence, state, first, repetition - first)
        seen[state] = repetition
        if repetition < max_cycles:
            for activation in sequence.cycle:
                state = step(robot, state, activation).state
    raise NotPeriodicError(f"the leg state at the start of the cycle did not repeat within {max_cycles} "
                           f"cycle repetitions")


def _replay(robot, sequence, state, first, period):
    steps, backs = [], []
    for _ in range(period):
        for activation in sequence.cycle:
            backs.append(state.back)
            result = step(robot, state, activation)
            steps.append(result)
            state = result.state
    start = len(sequence.tail) + first * len(sequence.cycle)
    return SteadyCycle(start, first, tuple(steps), tuple(backs))


def stability_margin(robot, feet_x, grounded):
    """Signed distance (0.1 mm) from the CoM to the nearest edge of the grounded feet's support polygon.

    Positive inside, negative outside (minus the distance to the polygon); with one or two feet the
    polygon is a point or a segment, so the margin is at most 0. ``None`` with no foot on the ground.
    """
    points = sorted({(feet_x[i], robot.legs[i].foot_y) for i in range(LEG_COUNT) if grounded[i]})
    if not points:
        return None
    hull = _convex_hull(points)
    p = (robot.com_x, robot.com_y)
    if len(hull) == 1:
        return -math.dist(p, hull[0])
    edges = list(zip(hull, hull[1:] + hull[:1], strict=True)) if len(hull) > 2 else [(hull[0], hull[1])]
    outside = min(_segment_distance(p, a, b) for a, b in edges)
    if len(hull) > 2 and all(_cross(a, b, p) >= 0 for a, b in edges):
        return min(_cross(a, b, p) / math.dist(a, b) for a, b in edges)
    return -outside


def _cross(a, b, p):
    return (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])


def _convex_hull(points):
    """Counter-clockwise hull of sorted distinct integer points, collinear points dropped."""
    if len(points) <= 2:
        return list(points)

    def half(sequence):
        chain = []
        for point in sequence:
            while len(chain) >= 2 and _cross(chain[-2], chain[-1], point) <= 0:
                chain.pop()
            chain.append(point)
        return chain

    lower, upper = half(points), half(reversed(points))
    hull = lower[:-1] + upper[:-1]
    return hull if len(hull) >= 2 else [points[0], points[-1]]


def _segment_distance(p, a, b):
    dx, dy = b[0] - a[0], b[1] - a[1]
    length2 = dx * dx + dy * dy
    t = 0.0 if length2 == 0 else max(0.0, min(1.0, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / length2))
    return math.hypot(p[0] - (a[0] + t * dx), p[1] - (a[1] + t * dy))


@dataclass(frozen=True)
class GaitAnalysis:
    """Everything :func:`analyse` measures over one steady-state cycle (``docs/analysis.md``)."""

    start: int                   #: index of the analysed cycle's first activation in the played sequence
    settle_cycles: int           #: cycle repetitions before the state became periodic
    period: int                  #: activations in the analysed cycle
    stance: tuple                #: per leg, a bool per activation: the model's grounded flag
    duty: tuple                  #: per leg, the fraction of the cycle in stance
    onsets: tuple                #: per leg, the activations (within the cycle) where a stance begins
    strides: int                 #: strides per cycle (0 if no leg ever changes between stance and swing)
    stride_period: float | None  #: activations per stride (``period / strides``; ``None`` without strides)
    phase: tuple                 #: per leg, stance-onset phase relative to leg 0 in [0, 1) (``None`` if undefined)
    liftoff_phase: tuple         #: per leg, stance-end phase relative to leg 0's stance onset (``None`` likewise)
    legs_in_stance: tuple        #: per activation, how many legs are in stance
    min_legs_in_stance: int
    margin_mm: tuple             #: per activation, the static stability margin (``None`` when belly down)
    min_margin_mm: float | None  #: the smallest margin over the cycle (``None`` if belly down throughout)
    min_margin_at: int | None    #: the activation (within the cycle) where it occurs
    belly_down: int              #: activations of the cycle with the body on its belly
    distance_cm: float           #: the paper's distance: cm in 300 activations from the start posture
    cycle_distance_cm: float     #: forward movement over the analysed cycle
    tripod_in_nature: bool       #: the paper's support-set verdict, :func:`tripod_in_nature`
    classification: str          #: the gait class, one of :data:`CLASSES` (:func:`classify`)
    evidence: tuple              #: lines explaining the classification


def analyse(robot, sequence, tolerance=DEFAULT_TOLERANCE, max_cycles=None):
    """Analyse ``sequence`` on ``robot``: one steady-state cycle's timelines, metrics and classification.

    ``tolerance`` is the phase tolerance of the classifier, as a fraction of the stride.
    """
    if not 0 <= tolerance < 0.25:
        raise ValueError(f"tolerance must be in [0, 0.25), got {tolerance}")
    cycle = steady_cycle(robot, sequence, max_cycles)
    period = len(cycle.steps)
    stance = tuple(tuple(bool(s.grounded[leg]) for s in cycle.steps) for leg in range(LEG_COUNT))
    duty = tuple(sum(row) / period for row in stance)
    onsets = tuple(_edges(row, True) for row in stance)
    liftoffs = tuple(_edges(row, False) for row in stance)
    strides = math.gcd(*(len(o) for o in onsets))
    stride_period = period / strides if strides else None
    phase = tuple(_relative_phase(o, onsets[0], period) for o in onsets)
    liftoff_phase = tuple(_relative_phase(o, onsets[0], period) for o in liftoffs)
    counts = tuple(sum(stance[leg][t] for leg in range(LEG_COUNT)) for t in range(period))

    margins = []
    for s, back in zip(cycle.steps, cycle.back_before, strict=True):
        feet_x = [leg.foot_x - back[i] for i, leg in enumerate(robot.legs)]
        value = None if s.belly_down else stability_margin(robot, feet_x, s.grounded)
        margins.append(None if value is None else value / 10)
    defined = [(m, t) for t, m in enumerate(margins) if m is not None]
    min_margin, min_at = min(defined) if defined else (None, None)

    classification, evidence = classify(stance, tolerance)
    played = sequence.activations(DISTANCE_ACTIVATIONS)
    distance = sum(s.movement for s in simulate(robot, played))
    return GaitAnalysis(
        start=cycle.start, settle_cycles=cycle.settle_cycles, period=period, stance=stance, duty=duty,
        onsets=onsets, strides=strides, stride_period=stride_period, phase=phase, liftoff_phase=liftoff_phase,
        legs_in_stance=counts, min_legs_in_stance=min(counts), margin_mm=tuple(margins),
        min_margin_mm=min_margin, min_margin_at=min_at, belly_down=sum(s.belly_down for s in cycle.steps),
        distance_cm=subunits_to_cm(distance), cycle_distance_cm=subunits_to_cm(sum(s.movement for s in cycle.steps)),
        tripod_in_nature=tripod_in_nature(robot, sequence), classification=classification, evidence=tuple(evidence))


def tripod_in_nature(robot, sequence):
    """The paper's "tripod in nature": do the two :data:`TRIPODS` alternately support ``robot``?

    After the tail and :data:`IN_NATURE_WARM_UP_PASSES` passes of the cycle, every activation of the next pass
    must leave exactly one tripod or all six legs on the ground, and each tripod must be the one on the ground
    at least once. Unlike the gait class (:func:`classify`) it does not ask how long each tripod stands.
    """
    period = len(sequence.cycle)
    steps = simulate(robot, sequence.activations(len(sequence.tail) + (IN_NATURE_WARM_UP_PASSES + 1) * period))
    supports = [frozenset(leg for leg, grounded in enumerate(s.grounded) if grounded) for s in steps[-period:]]
    tripods = [frozenset(tripod) for tripod in TRIPODS]
    allowed = (*tripods, frozenset(range(LEG_COUNT)))
    return all(s in allowed for s in supports) and all(tripod in supports for tripod in tripods)


def _edges(row, rising):
    """Indices t where the circular ``row`` turns to ``rising`` (stance onsets, or lift-offs if False)."""
    return tuple(t for t in range(len(row)) if row[t] == rising and row[t - 1] != rising)


def _relative_phase(events, reference, period):
    """The circular mean phase of ``events`` within the strides that ``reference`` onsets delimit."""
    if not events or not reference:
        return None
    x = y = 0.0
    for t in events:
        # The reference onset at or before t (circularly) and the stride that starts there.
        k = max((i for i, r in enumerate(reference) if r <= t), default=len(reference) - 1)
        begin = reference[k]
        end = reference[(k + 1) % len(reference)]
        length = (end - begin) % period or period
        fraction = ((t - begin) % period) / length
        x += math.cos(2 * math.pi * fraction)
        y += math.sin(2 * math.pi * fraction)
    value = (math.atan2(y, x) / (2 * math.pi)) % 1.0
    value = round(value, 9) % 1.0
    return value


def _circular_distance(a, b):
    d = abs(a - b) % 1.0
    return min(d, 1.0 - d)


def _names(legs):
    return ",".join(LEG_LABELS[leg] for leg in legs)


def _phases(values, legs):
    return ", ".join(f"{LEG_LABELS[leg]} {values[leg]:.2f}" for leg in legs)


def classify(stance, tolerance=DEFAULT_TOLERANCE):
    """Classify a periodic stance pattern (six rows of bools over one cycle); returns (class, evidence lines).

    * **tripod**: legs 0, 3, 4 and legs 1, 2, 5 each touch down and lift off together, the two groups half a
      stride apart;
    * **ripple/tetrapod** and **wave/metachronal**: on each side the legs touch down rear to front, each a
      fraction of a stride in (0, 1/2) after the one behind it, the two legs of a segment not in phase; wave
      when at most one leg is in swing at a time, ripple/tetrapod when at most two;
    * **other**: anything else.

    Phases are compared within ``tolerance`` (a fraction of the stride).
    """
    findings = _findings(stance, tolerance)
    classification, rule = _decide(findings)
    return classification, _evidence(findings, rule, tolerance)


@dataclass(frozen=True)
class _Findings:
    """What :func:`classify` reads off a stance pattern, each fact computed once. The phase facts (from
    ``phase`` on) are left empty unless every leg touches down: phases need a stance onset in every leg."""

    stance: tuple
    groups: tuple           #: per distinct stance timeline, the legs that share it (in leg order)
    still: tuple            #: legs that never touch down (in stance or in swing throughout)
    touchdowns: tuple       #: per leg, stance onsets per cycle
    swing: int              #: the most legs in swing at once
    phase: tuple = ()       #: per leg, stance-onset phase relative to leg 0
    lift: tuple = ()        #: per leg, lift-off phase relative to leg 0's onset
    misses: tuple = ()      #: where the tripod test fails: (leg, "touches down" or "lifts off", phase, wanted)
    triples: tuple = ()     #: two groups of three identical timelines half a stride apart, if the legs form them
    advances: tuple = ()    #: per side and pair of neighbours: (side, leg behind, leg ahead, phase advance)
    metachronal: bool = False  #: every advance in [tolerance, 1/2 - tolerance]
    in_phase: tuple = ()    #: the right leg of each segment whose two legs touch down in phase


def _findings(stance, tolerance):
    period = len(stance[0])
    onsets = [_edges(row, True) for row in stance]
    groups = {}
    for leg in range(LEG_COUNT):
        groups.setdefault(stance[leg], []).append(leg)
    base = _Findings(
        stance=stance, groups=tuple(tuple(g) for g in groups.values()),
        still=tuple(leg for leg in range(LEG_COUNT) if not onsets[leg]),
        touchdowns=tuple(len(o) for o in onsets),
        swing=max(LEG_COUNT - sum(stance[leg][t] for leg in range(LEG_COUNT)) for t in range(period)))
    if base.still:
        return base
    phase = tuple(_relative_phase(o, onsets[0], period) for o in onsets)
    lift = tuple(_relative_phase(_edges(row, False), onsets[0], period) for row in stance)
    advances = tuple((side, behind, ahead, (phase[ahead] - phase[behind]) % 1.0)
                     for side, (rear, middle, front) in _SIDES for behind, ahead in ((rear, middle), (middle, front)))
    return replace(
        base, phase=phase, lift=lift, misses=_tripod_misses(phase, lift, tolerance),
        triples=_alternating_triples(base.groups, phase, tolerance), advances=advances,
        metachronal=all(tolerance <= a[3] <= 0.5 - tolerance for a in advances),
        in_phase=tuple(leg for leg in (0, 2, 4) if _circular_distance(phase[leg], phase[leg + 1]) <= tolerance))


def _decide(f):
    """The class and the rule that decided it (one of the rules :func:`_evidence` words)."""
    if f.still:
        return "other", "still"
    if len(set(f.touchdowns)) > 1:
        return "other", "irregular"
    if not f.misses:
        return "tripod", "tripod"
    if not f.metachronal:
        return "other", "not metachronal"
    if f.in_phase:
        return "other", "in phase"
    if f.swing <= 1:
        return "wave/metachronal", "wave"
    if f.swing == 2:
        return "ripple/tetrapod", "ripple"
    return "other", "too many in swing"


def _evidence(f, rule, tolerance):
    """The evidence lines: the facts read, in the order the tests use them, up to the deciding ``rule``."""
    lines = [_groups_line(f.groups)]
    if rule == "still":
        words = [f"{LEG_LABELS[leg]} {'in stance' if f.stance[leg][0] else 'in swing'} throughout" for leg in f.still]
        return [*lines, "not a walking gait: " + "; ".join(words)]
    if rule == "irregular":
        counts = ", ".join(f"{LEG_LABELS[leg]} {f.touchdowns[leg]}" for leg in range(LEG_COUNT))
        return [*lines, f"irregular: the legs touch down unequally often per cycle ({counts})"]
    period, strides = len(f.stance[0]), f.touchdowns[0]
    lines += [f"{strides} stride(s) of {period / strides:g} activations per cycle of {period}",
              "stance-onset phase relative to R1: " + _phases(f.phase, range(LEG_COUNT)),
              "lift-off phase relative to R1's onset: " + _phases(f.lift, range(LEG_COUNT))]
    if rule == "tripod":
        (a, b) = TRIPODS
        return [*lines, f"tripod: {_names(a)} move together, {_names(b)} move together half a stride later "
                        f"(within {tolerance:g} of a stride)"]
    leg, event, phase, wanted = f.misses[0]
    lines.append(f"not the tripod class: {LEG_LABELS[leg]} {event} at phase {phase:.2f}, not {wanted:.2f}")
    if f.triples:
        first, second = f.triples
        lines.append(f"two groups of three alternate ({{{_names(first)}}} and {{{_names(second)}}}), "
                     f"but not the tripods {{{_names(TRIPODS[0])}}} and {{{_names(TRIPODS[1])}}}")
    lines += [f"{side}: {LEG_LABELS[ahead]} touches down {advance:.2f} of a stride after {LEG_LABELS[behind]}"
              for side, behind, ahead, advance in f.advances]
    lines.append(f"at most {f.swing} leg(s) in swing at once")
    if rule == "not metachronal":
        return [*lines, f"not metachronal: on some side a leg does not touch down {tolerance:g}..{0.5 - tolerance:g} "
                        "of a stride after the one behind it"]
    if rule == "in phase":
        return [*lines, "not metachronal: " + "; ".join(f"{LEG_LABELS[leg]} and {LEG_LABELS[leg + 1]} in phase"
                                                        for leg in f.in_phase)]
    lines.append("metachronal: each side touches down rear to front, the two sides out of phase")
    final = {"wave": "wave: one leg in swing at a time", "ripple": "ripple/tetrapod: two legs in swing at a time",
             "too many in swing": f"{f.swing} legs in swing at once: neither wave nor ripple"}
    return [*lines, final[rule]]


def _tripod_misses(phase, lift, tolerance):
    """Where the phases fail the tripod test, each as (leg, event, its phase, the phase wanted); () for a tripod."""
    misses = []
    for group, offset in zip(TRIPODS, (0.0, 0.5), strict=True):
        for leg in group:
            if _circular_distance(phase[leg], offset) > tolerance:
                misses.append((leg, "touches down", phase[leg], offset))
            if _circular_distance(lift[leg], lift[0] + offset) > tolerance:
                misses.append((leg, "lifts off", lift[leg], (lift[0] + offset) % 1))
    return tuple(misses)


def _alternating_triples(groups, phase, tolerance):
    """The two groups if the legs form two groups of three identical timelines half a stride apart, else ()."""
    if sorted(len(g) for g in groups) != [3, 3]:
        return ()
    first, second = sorted(groups)
    if _circular_distance(phase[first[0]], phase[second[0]] + 0.5) > tolerance:
        return ()
    return first, second


def _groups_line(groups):
    together = [g for g in groups if len(g) > 1]
    if not together:
        return "no two legs share a stance timeline"
    return "legs with identical stance timelines: " + "; ".join("{" + _names(g) + "}" for g in together)
