"""Named gait families for held-out validation of the leg-state model against the physics stand-in.

The model predicts the physics well on converged tripods (r ~ 0.95 over the paper experiment's snapshots) and
badly elsewhere (r ~ 0.1 on random chromosomes, ~ 0.8 on other hand-written gaits). A model change tuned on the
experiment's snapshots, or on the six example gaits, can fit exactly those. This module gives a validation set
that cannot be tuned to: each family is a *generator*, ``(rng, count) -> list[ActivationSequence]``, fully
determined by a :class:`numpy.random.Generator`, so a model can be tuned on one seed and reported on others
(``generate(family, seed, count)``). A model that only fits the gaits it saw will not fit a fresh seed; a model
that captures the mechanism a family exercises will.

Families (:data:`FAMILIES`) and what each exercises:

* ``random`` -- what a random CGA chromosome expands to: a tail of 0-4 random words, a cycle of 1-8, each word
  repeated 1-4 times. Early-evolution gaits: unbalanced, dragging, tipping; the balance penalty and the
  belly rules dominate the model here.
* ``tripod-like`` -- the tripod with random phase lengths (1-4 activations each), any 3-vs-3 leg grouping
  (the classic 0x969/0x696 and the nine others, e.g. 0x996/0x669) and 0-3 flipped bits. Support swaps inside
  an activation (the half-activation rule), the balance margin for non-classic triples, stalls at the end of
  a throw.
* ``turning`` -- tripod alternation with one side's stance legs pushing forward while the other side's push
  back (a spin in place), or one side's stroke shortened (it pushes back for fewer activations of each stance
  phase: an arc); both directions, varying curvature. The model has no heading: this is its known blind spot.
* ``backward`` -- tripods, ripples and waves with the horizontal bits inverted (a grounded leg pushes forward,
  a lifted one swings back), random phase lengths. Negative distances: checks that the model's sign and scale
  hold when the body moves the other way (and the feet start completely forward, at the end of their stroke).
* ``belly`` -- 4-6 legs lifted together (all feet above the belly plane at times, the body lying on its belly),
  then lowered and pushed back: rowing. The model counts belly-down as no support and out of balance; the
  physics lets the belly slide.
* ``drag`` -- a tripod or ripple with one or two legs that never lift (vertical bit always 0) or never swing
  (horizontal bit constant): load sharing with a foot that brakes, or a support polygon missing a corner.
* ``wave-ripple`` -- one leg (wave) or two legs (ripple) lift at a time, random leg orders and phase lengths:
  statically stable, slow gaits whose grounded legs stall at the end of their throw.
* ``standing`` -- near-stationary gaits (standing, marching in place, rocking, one leg waving): the model and
  the physics should both say ~0; a check that a model change does not invent movement.

Why it is a fair held-out test: the families are defined by mechanism (how legs are grouped and timed), not by
any model's or physics' output, so no family was chosen for where a model does well; each gait is drawn from a
family-specific stream (``np.random.default_rng([seed, family_index])``), so the families are independent of
each other and of ``count`` (the first k gaits of a larger draw are the same k gaits); and nothing here imports
the model, the CGA or the physics, so tuning either cannot change the set.

:func:`robot_variants` gives robots with one leg or side degraded (halved rates, a shortened stroke), for the
same test on robots the model was not calibrated on.
"""

import dataclasses

import numpy as np

from ..activation import (
    ACTIVATION_BITS,
    LEFT_LEGS,
    LEG_COUNT,
    RIGHT_LEGS,
    activation_from_bits,
    horizontal_bit,
    vertical_bit,
)
from ..robot import parse_robot
from ..robot_writer import robot_data
from ..sequence import ActivationSequence

__all__ = ["FAMILIES", "MIRROR_SYMMETRIC_SPLITS", "ROBOT_VARIANTS", "SPLITS", "check_robot", "generate",
           "phase_word", "robot_variants"]

#: Every 3-vs-3 split of the legs, as the group containing leg 0 (10 splits); the classic tripod's first.
SPLITS = tuple(sorted((frozenset(g) for g in (
    {0, a, b} for a in range(1, LEG_COUNT) for b in range(a + 1, LEG_COUNT))),
    key=lambda g: (g != {0, 3, 4}, sorted(g))))
#: The splits that are their own mirror image (mirroring swaps the two groups): a straight gait on one of
#: these is its own mirror up to a phase shift.
MIRROR_SYMMETRIC_SPLITS = tuple(g for g in SPLITS if {leg ^ 1 for leg in g} == set(range(LEG_COUNT)) - g)


def phase_word(lifted, back=None):
    """The activation lifting ``lifted`` legs (up, forward) and lowering the rest (down, back).

    ``back`` overrides the horizontal bits: a set of legs moving back (all others forward)."""
    vertical = [int(leg in lifted) for leg in range(LEG_COUNT)]
    if back is None:
        back = set(range(LEG_COUNT)) - set(lifted)
    horizontal = [int(leg in back) for leg in range(LEG_COUNT)]
    return activation_from_bits(vertical, horizontal)


def _int(rng, low, high):
    """A random integer in ``[low, high]``."""
    return int(rng.integers(low, high + 1))


def _choice(rng, items):
    return items[int(rng.integers(len(items)))]


def _flip(rng, words, flips):
    """``words`` with ``flips`` random bits flipped (each in a random word)."""
    words = list(words)
    for _ in range(flips):
        index = int(rng.integers(len(words)))
        words[index] ^= 1 << int(rng.integers(ACTIVATION_BITS))
    return words


def _map_bits(word, vertical=None, horizontal=None):
    """``word`` with per-leg bit functions applied: ``vertical(leg, v) -> v'``, ``horizontal(leg, v, h) -> h'``."""
    vs = [vertical_bit(word, leg) for leg in range(LEG_COUNT)]
    hs = [horizontal_bit(word, leg) for leg in range(LEG_COUNT)]
    new_v = [vertical(leg, vs[leg]) if vertical else vs[leg] for leg in range(LEG_COUNT)]
    new_h = [horizontal(leg, vs[leg], hs[leg]) if horizontal else hs[leg] for leg in range(LEG_COUNT)]
    return activation_from_bits(new_v, new_h)


def _groups_cycle(groups, lengths):
    """The clean lift-group cycle: group k lifted for ``lengths[k]`` activations, every other leg pushing back."""
    cycle = []
    for group, length in zip(groups, lengths, strict=True):
        cycle.extend([phase_word(group)] * length)
    return cycle


# --- the families -------------------------------------------------------------------------------------------


def random_family(rng, count):
    """Random CGA chromosomes, expanded: tail of 0-4 words, cycle of 1-8, each word repeated 1-4 times."""
    gaits = []
    for _ in range(count):
        def genes(n):
            words = []
            for _ in range(n):
                words.extend([_int(rng, 0, 0xFFF)] * _int(rng, 1, 4))
            return words

        tail = genes(_int(rng, 0, 4))
        cycle = genes(_int(rng, 1, 8))
        gaits.append(ActivationSequence(tail, cycle))
    return gaits


def tripod_like_family(rng, count):
    """Perturbed tripods: any 3-vs-3 grouping (classic a third of the time), phases of 1-4, 0-3 bits flipped."""
    gaits = []
    for _ in range(count):
        group = SPLITS[0] if rng.random() < 1 / 3 else _choice(rng, SPLITS)
        other = frozenset(range(LEG_COUNT)) - group
        pair = [group, other] if rng.random() < 0.5 else [other, group]
        cycle = _groups_cycle(pair, [_int(rng, 1, 4), _int(rng, 1, 4)])
        cycle = _flip(rng, cycle, _int(rng, 0, 3))
        gaits.append(ActivationSequence((), cycle))
    return gaits


def turning_family(rng, count):
    """Spins in place (one side's stance legs push forward) and arcs (one side's stroke shortened), both ways."""
    gaits = []
    for _ in range(count):
        group = _choice(rng, MIRROR_SYMMETRIC_SPLITS)
        groups = [group, frozenset(range(LEG_COUNT)) - group]
        lengths = [_int(rng, 1, 4)] * 2 if rng.random() < 0.7 else [_int(rng, 1, 4), _int(rng, 1, 4)]
        weak_side = RIGHT_LEGS if rng.random() < 0.5 else LEFT_LEGS     # the side that turns the robot its way
        cycle = []
        if rng.random() < 0.5:
            # Spin: the weak side's legs run backwards (push forward on the ground, swing back in the air).
            for lifted, length in zip(groups, lengths, strict=True):
                back = {leg for leg in range(LEG_COUNT) if (leg in lifted) == (leg in weak_side)}
                cycle.extend([phase_word(lifted, back)] * length)
        else:
            # Arc: in each stance phase the weak side's grounded legs stay forward for the first few
            # activations (held at 0, so no drag) and push back only for the last `short` of them.
            lengths = [max(length, 2) for length in lengths]
            for lifted, length in zip(groups, lengths, strict=True):
                short = _int(rng, 0, length - 1)
                for index in range(length):
                    back = set(range(LEG_COUNT)) - set(lifted)
                    if index < length - short:
                        back -= set(weak_side)
                    cycle.append(phase_word(lifted, back))
        gaits.append(ActivationSequence((), cycle))
    return gaits


def _wave_ripple_cycle(rng):
    """A wave (one leg lifting at a time) or a ripple (two), random order and phase lengths."""
    order = [int(leg) for leg in rng.permutation(LEG_COUNT)]
    if rng.random() < 0.5:
        groups = [frozenset([leg]) for leg in order]
    else:
        groups = [frozenset(order[k:k + 2]) for k in range(0, LEG_COUNT, 2)]
    lengths = [_int(rng, 1, 4)] * len(groups) if rng.random() < 0.5 else [_int(rng, 1, 4) for _ in groups]
    return _groups_cycle(groups, lengths)


def backward_family(rng, count):
    """Tripods (any grouping), ripples and waves with the horizontal bits inverted, random phase lengths."""
    gaits = []
    for _ in range(count):
        if rng.random() < 0.6:
            group = _choice(rng, SPLITS)
            groups = [group, frozenset(range(LEG_COUNT)) - group]
            forward = _groups_cycle(groups, [_int(rng, 1, 4), _int(rng, 1, 4)])
        else:
            forward = _wave_ripple_cycle(rng)
        cycle = [_map_bits(word, horizontal=lambda leg, v, h: 1 - h) for word in forward]
        gaits.append(ActivationSequence((), cycle))
    return gaits


def belly_family(rng, count):
    """Rowing on the belly: 4-6 legs lift and swing forward together, then all lower and push back."""
    gaits = []
    for _ in range(count):
        size = _choice(rng, (4, 5, 6, 6))
        lifted = frozenset(int(leg) for leg in rng.permutation(LEG_COUNT)[:size])
        # The legs left down in the lift phase push back, hold forward or do each their own thing.
        stay = sorted(set(range(LEG_COUNT)) - lifted)
        back = {leg for leg in stay if rng.random() < 0.5}
        row = [phase_word(lifted, back)] * _int(rng, 1, 4)
        push = [phase_word(frozenset())] * _int(rng, 1, 4)
        if rng.random() < 0.3:
            # A pause on the belly with every foot up (legs held back), before the swing.
            row = [phase_word(frozenset(range(LEG_COUNT)), set(range(LEG_COUNT)))] * _int(rng, 1, 2) + row
        cycle = row + push
        # A flipped horizontal bit or two (vertical bits stay: the lift is what the family is about).
        for _ in range(_int(rng, 0, 2)):
            index = int(rng.integers(len(cycle)))
            cycle[index] ^= 1 << (2 * int(rng.integers(LEG_COUNT)))
        gaits.append(ActivationSequence((), cycle))
    return gaits


def drag_family(rng, count):
    """A tripod or ripple with one or two legs that never lift (vertical bit 0) or never swing (horizontal fixed)."""
    gaits = []
    for _ in range(count):
        if rng.random() < 0.5:
            group = SPLITS[0] if rng.random() < 0.5 else _choice(rng, SPLITS)
            groups = [group, frozenset(range(LEG_COUNT)) - group]
            cycle = _groups_cycle(groups, [_int(rng, 1, 4)] * 2)
        else:
            order = [int(leg) for leg in rng.permutation(LEG_COUNT)]
            groups = [frozenset(order[k:k + 2]) for k in range(0, LEG_COUNT, 2)]
            cycle = _groups_cycle(groups, [_int(rng, 1, 4)] * 3)
        legs = [int(leg) for leg in rng.permutation(LEG_COUNT)[:_int(rng, 1, 2)]]
        for leg in legs:
            if rng.random() < 0.5:
                cycle = [_map_bits(w, vertical=lambda i, v, leg=leg: 0 if i == leg else v) for w in cycle]
            else:
                fixed = _int(rng, 0, 1)
                cycle = [_map_bits(w, horizontal=lambda i, v, h, leg=leg, fixed=fixed: fixed if i == leg else h)
                         for w in cycle]
        gaits.append(ActivationSequence((), cycle))
    return gaits


def wave_ripple_family(rng, count):
    """Waves and ripples: one or two legs lift at a time, random leg orders and phase lengths."""
    return [ActivationSequence((), _wave_ripple_cycle(rng)) for _ in range(count)]


def standing_family(rng, count):
    """Near-stationary gaits: standing, marching in place, rocking on all feet, one leg waving."""
    gaits = []
    for _ in range(count):
        kind = _int(rng, 0, 3)
        if kind == 0:
            # Standing: every leg down, held forward or back (after at most one push).
            cycle = [phase_word(frozenset(), set(range(LEG_COUNT)) if rng.random() < 0.5 else set())]
        elif kind == 1:
            # Marching in place: a tripod-style lift without any horizontal movement.
            group = _choice(rng, SPLITS)
            fixed = set(range(LEG_COUNT)) if rng.random() < 0.5 else set()
            length = _int(rng, 1, 4)
            cycle = ([phase_word(group, fixed)] * length
                     + [phase_word(frozenset(range(LEG_COUNT)) - group, fixed)] * length)
        elif kind == 2:
            # Rocking: every leg down, all pushing back then all forward together.
            length = _int(rng, 1, 4)
            cycle = [phase_word(frozenset())] * length + [phase_word(frozenset(), set())] * length
        else:
            # One leg lifting and lowering, the others standing.
            leg = _int(rng, 0, LEG_COUNT - 1)
            length = _int(rng, 1, 4)
            cycle = [phase_word({leg}, set())] * length + [phase_word(frozenset(), set())] * length
        gaits.append(ActivationSequence((), cycle))
    return gaits


#: Family name -> (one-line description, generator ``(rng, count) -> list[ActivationSequence]``). The order is
#: fixed: a family's index is part of its random stream's seed.
FAMILIES = {
    "random": ("random CGA chromosomes expanded: tail 0-4, cycle 1-8 words, each repeated 1-4 times",
               random_family),
    "tripod-like": ("tripods with any 3-vs-3 grouping, phases of 1-4 activations, 0-3 flipped bits",
                    tripod_like_family),
    "turning": ("tripod alternation spinning in place or arcing (one side's stroke shortened), both ways",
                turning_family),
    "backward": ("tripods, ripples and waves with the horizontal bits inverted: walking backwards",
                 backward_family),
    "belly": ("4-6 legs lifted together (lying on the belly), then lowered and pushed back: rowing",
              belly_family),
    "drag": ("a tripod or ripple with one or two legs that never lift or never swing", drag_family),
    "wave-ripple": ("waves and ripples (one or two legs lifted at a time), random orders and phase lengths",
                    wave_ripple_family),
    "standing": ("near-stationary: standing, marching in place, rocking, one leg waving", standing_family),
}


def generate(family, seed, count):
    """``count`` gaits of ``family`` from the stream ``default_rng([seed, family_index])``."""
    if family not in FAMILIES:
        raise ValueError(f"unknown gait family {family!r}; known: {', '.join(FAMILIES)}")
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    if isinstance(count, bool) or not isinstance(count, int | np.integer) or count < 0:
        raise ValueError(f"count must be a non-negative integer, got {count!r}")
    rng = np.random.default_rng([int(seed), list(FAMILIES).index(family)])
    return FAMILIES[family][1](rng, int(count))


# --- robot variants -----------------------------------------------------------------------------------------

#: Variant name -> description.
ROBOT_VARIANTS = {
    "nominal": "the robot as given",
    "half-rate-R2": "leg 2 (R2) swings at half its back and forward rates",
    "slow-lift-L1": "leg 1 (L1) lifts and lowers at half its rates",
    "weak-rear": "the rear legs (4, 5) push back at half their rate",
    "short-stroke-L": "the left legs (1, 3, 5) have 2/3 of their horizontal throw",
}


def _halved(rate):
    return max(1, rate // 2)


def robot_variants(robot):
    """Name -> :class:`~sim.robot.Robot` for every entry of :data:`ROBOT_VARIANTS`, each validated."""
    def halve(r, legs, *fields):
        for leg in legs:
            r = r.with_leg(leg, **{f: _halved(getattr(r.legs[leg], f)) for f in fields})
        return r

    def short_stroke(r, legs):
        for leg in legs:
            max_back = max(1, r.legs[leg].max_back * 2 // 3)
            r = r.with_leg(leg, max_back=max_back, start_back=min(r.legs[leg].start_back, max_back),
                           rate_back=min(r.legs[leg].rate_back, max_back),
                           rate_forward=min(r.legs[leg].rate_forward, max_back))
        return r

    variants = {
        "nominal": robot,
        "half-rate-R2": halve(robot, [2], "rate_back", "rate_forward"),
        "slow-lift-L1": halve(robot, [1], "rate_up", "rate_down"),
        "weak-rear": halve(robot, [4, 5], "rate_back"),
        "short-stroke-L": short_stroke(robot, LEFT_LEGS),
    }
    result = {}
    for name, variant in variants.items():
        if name != "nominal":
            variant = dataclasses.replace(variant, name=f"{robot.name} [{name}]", digest="")
        check_robot(variant)
        result[name] = variant
    return result


def check_robot(robot):
    """Raise :class:`~sim.errors.InputError` unless ``robot`` passes the robot file's validation.

    The robot is written back to the TOML's structure (every leg field explicit) and parsed again, so every
    invariant :func:`~sim.robot.parse_robot` checks holds (start positions within the throw, positive rates,
    the physics reach beyond half the stroke, ...)."""
    data = robot_data(robot)
    parsed = parse_robot(data, robot.name)
    if parsed.legs != robot.legs:
        raise ValueError(f"{robot.name}: legs changed in validation")
    return parsed
