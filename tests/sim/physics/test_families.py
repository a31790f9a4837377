"""The held-out gait families: valid, deterministic, independent, and each with the property it claims.

No physics here (fast); scripts/heldout.py runs them in physics."""

import dataclasses

import pytest
from gaitkit.sim.activation import LEFT_LEGS, LEG_COUNT, RIGHT_LEGS, horizontal_bit, vertical_bit
from gaitkit.sim.errors import InputError
from gaitkit.sim.model import simulate as model_simulate
from gaitkit.sim.physics.families import (
    FAMILIES,
    MIRROR_SYMMETRIC_SPLITS,
    ROBOT_VARIANTS,
    SPLITS,
    check_robot,
    generate,
    phase_word,
    robot_variants,
)
from gaitkit.sim.sequence import ActivationSequence

COUNT = 40
SEEDS = (0, 1, 7)


def words(sequence):
    return sequence.tail + sequence.cycle


def rotations(cycle):
    return {cycle[k:] + cycle[:k] for k in range(len(cycle))}


def test_phase_word_is_the_tripod():
    assert phase_word({0, 3, 4}) == 0x969 and phase_word({1, 2, 5}) == 0x696
    assert phase_word(set(range(6))) == 0xAAA and phase_word(set()) == 0x555
    assert len(SPLITS) == 10 and SPLITS[0] == {0, 3, 4}
    assert {phase_word(g) for g in SPLITS} >= {0x969, 0x996}       # 0x996/0x669: legs 0, 2, 5 lifted
    assert len(MIRROR_SYMMETRIC_SPLITS) == 4


@pytest.mark.parametrize("family", FAMILIES)
def test_valid_deterministic_and_seeded(family):
    description, _ = FAMILIES[family]
    assert description and "\n" not in description
    gaits = generate(family, 0, COUNT)
    assert len(gaits) == COUNT and all(isinstance(g, ActivationSequence) for g in gaits)
    for gait in gaits:
        assert gait == ActivationSequence.from_marked(gait.marked())   # re-validates every word
        assert all(0 <= w <= 0xFFF for w in words(gait))
    assert generate(family, 0, COUNT) == gaits
    assert generate(family, 0, 5) == gaits[:5]                        # count does not change the draws
    assert generate(family, 1, COUNT) != gaits
    assert len(set(gaits)) > (1 if family == "standing" else COUNT // 2)   # not one gait over and over


def test_families_are_independent():
    reference = {family: generate(family, 3, 10) for family in FAMILIES}
    for family in FAMILIES:
        generate(family, 3, 97)         # a draw of another size from one family ...
        for other in FAMILIES:          # ... changes no family's gaits, and families differ from each other
            assert generate(other, 3, 10) == reference[other]
    seen = [tuple(reference[family]) for family in FAMILIES]
    assert len(set(seen)) == len(seen)


def test_generate_refuses_bad_arguments():
    with pytest.raises(ValueError, match="unknown gait family"):
        generate("hopping", 0, 1)
    for bad in (-1, 1.5, True):
        with pytest.raises(ValueError, match="seed"):
            generate("random", bad, 1)
    with pytest.raises(ValueError, match="count"):
        generate("random", 0, -1)
    assert generate("random", 0, 0) == []


def test_random_is_a_chromosome_expansion():
    gaits = [g for seed in SEEDS for g in generate("random", seed, COUNT)]

    def runs(seq):
        out = []
        for w in seq:
            if out and out[-1][0] == w:
                out[-1][1] += 1
            else:
                out.append([w, 1])
        return out

    for gait in gaits:
        # Adjacent equal genes merge into one run, so at most 4*genes words and at most genes runs.
        assert len(gait.tail) <= 16 and 1 <= len(gait.cycle) <= 32
        assert len(runs(gait.tail)) <= 4 and len(runs(gait.cycle)) <= 8
    assert any(not g.tail for g in gaits) and any(len(g.tail) > 4 for g in gaits)
    assert any(len(set(g.cycle)) >= 6 for g in gaits)


def _split_distance(cycle):
    """The fewest bit flips that turn ``cycle`` into a clean two-phase alternation of one 3-vs-3 split."""
    best = None
    for group in SPLITS:
        a, b = phase_word(group), phase_word(set(range(LEG_COUNT)) - group)
        flips = sum(min(bin(w ^ a).count("1"), bin(w ^ b).count("1")) for w in cycle)
        best = flips if best is None else min(best, flips)
    return best


def test_tripod_like_is_a_perturbed_tripod():
    gaits = [g for seed in SEEDS for g in generate("tripod-like", seed, COUNT)]
    for gait in gaits:
        assert not gait.tail and 2 <= len(gait.cycle) <= 8
        assert _split_distance(gait.cycle) <= 3
    assert any(_split_distance(g.cycle) == 0 for g in gaits) and any(_split_distance(g.cycle) > 0 for g in gaits)
    groups = {frozenset(leg for leg in range(6) if vertical_bit(g.cycle[0], leg)) for g in gaits}
    assert len(groups) >= 8                                     # many groupings, not just the classic tripod
    assert {len(g.cycle) for g in gaits} >= {2, 8}              # phase lengths 1..4


def test_turning_gaits_are_not_their_own_mirror():
    gaits = [g for seed in SEEDS for g in generate("turning", seed, COUNT)]
    for gait in gaits:
        mirrored = gait.mirrored()
        assert mirrored.cycle not in rotations(gait.cycle)     # a straight gait's mirror is itself, phase-shifted
    # Both directions: the right side weak in some gaits, the left in others. A side is weak when its stance
    # legs push back in fewer activations (or push forward) than the other side's.
    def stance_back(gait, side):
        return sum(1 for w in gait.cycle for leg in side if not vertical_bit(w, leg) and horizontal_bit(w, leg))
    weaker = {("R" if stance_back(g, RIGHT_LEGS) < stance_back(g, LEFT_LEGS) else "L") for g in gaits}
    assert weaker == {"R", "L"}
    # A straight tripod's mirror is a rotation (the check above means something).
    tripod = ActivationSequence((), [0x969] * 3 + [0x696] * 3)
    assert tripod.mirrored().cycle in rotations(tripod.cycle)


def test_backward_pushes_forward_on_the_ground():
    # Model-free: every leg swings back when lifted and pushes forward when lowered (the tripod's inverse).
    for seed in SEEDS:
        for gait in generate("backward", seed, COUNT):
            for w in words(gait):
                assert all(vertical_bit(w, leg) == horizontal_bit(w, leg) for leg in range(LEG_COUNT))
    assert {len(g.cycle) for g in generate("backward", 0, COUNT)} >= {2, 6}


def test_belly_lies_on_the_belly(default_robot):
    for seed in SEEDS:
        for gait in generate("belly", seed, COUNT):
            lifted = max(sum(vertical_bit(w, leg) for leg in range(LEG_COUNT)) for w in gait.cycle)
            assert lifted >= 4
            assert any(sum(vertical_bit(w, leg) for leg in range(6)) == 0 for w in gait.cycle)   # lowered: row
    belly = [any(s.belly_down for s in model_simulate(default_robot, g.activations(24)))
             for g in generate("belly", 0, COUNT)]
    assert sum(belly) >= COUNT // 3                 # most lift every foot above the belly plane at times


def test_drag_has_a_leg_that_never_lifts_or_never_swings():
    kinds = set()
    for seed in SEEDS:
        for gait in generate("drag", seed, COUNT):
            never_lifts = [leg for leg in range(6) if not any(vertical_bit(w, leg) for w in words(gait))]
            never_swings = [leg for leg in range(6) if len({horizontal_bit(w, leg) for w in words(gait)}) == 1]
            assert never_lifts or never_swings
            kinds |= {"lift"} if never_lifts else set()
            kinds |= {"swing"} if never_swings else set()
    assert kinds == {"lift", "swing"}


def test_wave_ripple_lifts_one_or_two_legs_at_a_time():
    sizes = set()
    for seed in SEEDS:
        for gait in generate("wave-ripple", seed, COUNT):
            lifted = [frozenset(leg for leg in range(6) if vertical_bit(w, leg)) for w in gait.cycle]
            per_gait = {len(group) for group in lifted}
            assert per_gait in ({1}, {2})
            assert frozenset().union(*lifted) == frozenset(range(6))     # every leg gets its turn
            sizes |= per_gait
    assert sizes == {1, 2}


def test_standing_hardly_moves():
    for seed in SEEDS:
        for gait in generate("standing", seed, COUNT):
            # Every leg keeps its horizontal bit, or every leg is down and all swing together (rocking).
            constant = all(len({horizontal_bit(w, leg) for w in gait.cycle}) == 1 for leg in range(6))
            rocking = all(w in (0x000, 0x555) for w in gait.cycle)
            assert constant or rocking


def test_robot_variants(default_robot):
    variants = robot_variants(default_robot)
    assert list(variants) == list(ROBOT_VARIANTS)
    nominal = variants["nominal"]
    assert nominal == default_robot
    for name, robot in variants.items():
        check_robot(robot)
        if name != "nominal":
            assert robot.legs != nominal.legs and name in robot.name

    def changed(name):
        return {(i, f.name) for i in range(6) for f in dataclasses.fields(nominal.legs[i])
                if getattr(variants[name].legs[i], f.name) != getattr(nominal.legs[i], f.name)}

    assert changed("half-rate-R2") == {(2, "rate_back"), (2, "rate_forward")}
    assert variants["half-rate-R2"].legs[2].rate_back == nominal.legs[2].rate_back // 2
    assert changed("slow-lift-L1") == {(1, "rate_up"), (1, "rate_down")}
    assert changed("weak-rear") == {(4, "rate_back"), (5, "rate_back")}
    assert {leg for leg, _ in changed("short-stroke-L")} == set(LEFT_LEGS)
    for leg in LEFT_LEGS:
        assert variants["short-stroke-L"].legs[leg].max_back == nominal.legs[leg].max_back * 2 // 3


def test_robot_variants_keep_the_invariants(default_robot):
    # A robot standing half-way back: the short stroke must pull start_back in, and rates stay >= 1.
    robot = default_robot
    for leg in range(6):
        robot = robot.with_leg(leg, start_back=robot.legs[leg].max_back, rate_back=1, rate_up=1)
    variants = robot_variants(robot)
    assert all(leg.start_back <= leg.max_back for leg in variants["short-stroke-L"].legs)
    assert variants["half-rate-R2"].legs[2].rate_back == 1
    with pytest.raises(InputError):
        check_robot(default_robot.with_leg(0, start_back=default_robot.legs[0].max_back + 1))
