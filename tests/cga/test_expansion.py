import numpy as np
from gaitkit.cga.chromosome import Chromosome
from gaitkit.cga.expansion import INHIBITOR_PAIRS, affect, expand, inhibitor_mask
from gaitkit.sim.activation import activation_from_bits, horizontal_bit, vertical_bit


def reference_affect(word, coordinators, inhibitors):
    """The rules of docs/cga.md written leg by leg, independently of the bit tricks."""
    vertical = [vertical_bit(word, leg) for leg in range(6)]
    horizontal = [horizontal_bit(word, leg) for leg in range(6)]
    for index, (i, j) in enumerate(INHIBITOR_PAIRS):
        if inhibitors >> (14 - index) & 1 and horizontal[i] and horizontal[j]:
            horizontal[j] = 0
    for leg in range(6):
        if coordinators >> (11 - 2 * leg) & 1 and horizontal[leg]:
            vertical[leg] = 0
    for leg in range(6):
        if coordinators >> (10 - 2 * leg) & 1 and vertical[leg]:
            horizontal[leg] = 0
    return activation_from_bits(vertical, horizontal)


def test_paper_example_inhibitor_2_3():
    assert inhibitor_mask(2, 3) == 0x0020
    assert affect(0x555, 0, 0x0020) == 0x545


def test_inhibitor_pairs_are_the_papers_groups():
    assert len(INHIBITOR_PAIRS) == 15
    assert INHIBITOR_PAIRS[:5] == ((0, 1), (0, 2), (0, 3), (0, 4), (0, 5))
    assert INHIBITOR_PAIRS[-1] == (4, 5)
    assert inhibitor_mask(0, 1) == 0x4000 and inhibitor_mask(4, 5) == 0x0001


def test_inhibitors_apply_in_order_on_the_updated_word():
    # All legs back; (0,1) stops leg 1, so (1,2) no longer sees leg 1 back and leaves leg 2 alone.
    both = inhibitor_mask(0, 1) | inhibitor_mask(1, 2)
    assert affect(0x555, 0, both) == 0x555 & ~(1 << 8)


def test_coordinators():
    # Leg 0 up and back; its back-down coordinator puts it down.
    assert affect(0xC00, 0x800, 0) == 0x400
    # Leg 0 up and back; its forward-up coordinator brings it forward.
    assert affect(0xC00, 0x400, 0) == 0x800
    # Both: back-down first (down and back), so forward-up then has nothing to do.
    assert affect(0xC00, 0xC00, 0) == 0x400
    # Inhibitors before coordinators: leg 1 inhibited forward, so its back-down coordinator does nothing.
    assert affect(0xF00, 0x200, inhibitor_mask(0, 1)) == 0xE00


def test_affect_matches_leg_by_leg_reference():
    rng = np.random.default_rng(3)
    columns = (rng.integers(0, high, 3000).tolist() for high in (4096, 4096, 32768))
    for word, coordinators, inhibitors in zip(*columns, strict=True):
        assert affect(word, coordinators, inhibitors) == reference_affect(word, coordinators, inhibitors)


def test_expand_repeats_and_marks_the_cycle():
    chromosome = Chromosome([(0x111, 2)], [(0x969, 3), (0xFFF, 0), (0x696, 1)], 0, 0)
    assert expand(chromosome).marked() == [0x111, 0x111, -1, 0x969, 0x969, 0x969, 0x696]
    assert expand(Chromosome([(0x111, 0)], [(0x555, 2)], 0, 0x0020)).marked() == [-1, 0x545, 0x545]
