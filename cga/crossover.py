"""Recombination of parent pairs (paper p. 5): the circular crossover and the gene-by-gene crossover.

Both take two :class:`~cga.population.Genomes` of equal size, pair row ``k`` of one with row ``k`` of the
other, and return two children per pair that between them hold exactly the parents' material: at every
gene member, bit and affecter, ``{child_a, child_b} == {parent_a, parent_b}``.
"""

import numpy as np

from sim.activation import ACTIVATION_MASK

from .chromosome import COORDINATOR_MASK, INHIBITOR_MASK
from .population import Genomes

__all__ = ["circular", "gene_by_gene", "swap"]


def swap(a, b, take_b):
    """Children of ``a`` and ``b`` where ``take_b`` (bool, broadcast) marks the entries swapped."""
    return np.where(take_b, b, a), np.where(take_b, a, b)


def _mix(a, b, mask):
    """Bitwise: child one takes ``a``'s bits outside ``mask`` and ``b``'s inside, child two the rest."""
    return (a & ~mask) | (b & mask), (b & ~mask) | (a & mask)


def circular(a, b, rng):
    """One point in the tail, two in the circular cycle: the children swap one section of the circle.

    Tail genes from the crossing point on are swapped. In the cycle, a section of 1 to ``cycle - 1``
    consecutive genes starting anywhere (wrapping around the end) is swapped. Each affecter is swapped
    with probability 1/2.
    """
    pairs, genes = a.activations.shape
    tail = a.tail_length
    cycle = genes - tail
    tail_point = rng.integers(0, tail + 1, size=(pairs, 1))
    start = rng.integers(0, cycle, size=(pairs, 1))
    length = rng.integers(1, cycle, size=(pairs, 1)) if cycle > 1 else np.zeros((pairs, 1), dtype=np.int64)
    affecters = rng.random((pairs, 2)) < 0.5
    position = np.arange(genes)[None, :]
    in_tail = (position < tail) & (position >= tail_point)
    in_section = (position >= tail) & ((position - tail - start) % cycle < length)
    take_b = in_tail | in_section
    act_a, act_b = swap(a.activations, b.activations, take_b)
    rep_a, rep_b = swap(a.repetitions, b.repetitions, take_b)
    coord_a, coord_b = swap(a.coordinators, b.coordinators, affecters[:, 0])
    inhib_a, inhib_b = swap(a.inhibitors, b.inhibitors, affecters[:, 1])
    return Genomes(act_a, rep_a, coord_a, inhib_a, tail), Genomes(act_b, rep_b, coord_b, inhib_b, tail)


def gene_by_gene(a, b, rng):
    """Crossover in every pair of corresponding genes, between their members or within their bits.

    For each gene, with probability 1/2 the activations are crossed as whole members (swapped with
    probability 1/2), otherwise bit by bit (each bit swapped with probability 1/2). The repetitions are
    crossed as members. The affecters are crossed bit by bit.
    """
    pairs, genes = a.activations.shape
    by_member = rng.random((pairs, genes)) < 0.5
    member_swap = rng.random((pairs, genes)) < 0.5
    bits = rng.integers(0, ACTIVATION_MASK + 1, size=(pairs, genes))
    activation_mask = np.where(by_member, np.where(member_swap, ACTIVATION_MASK, 0), bits)
    act_a, act_b = _mix(a.activations, b.activations, activation_mask)
    rep_a, rep_b = swap(a.repetitions, b.repetitions, rng.random((pairs, genes)) < 0.5)
    coord_a, coord_b = _mix(a.coordinators, b.coordinators, rng.integers(0, COORDINATOR_MASK + 1, size=pairs))
    inhib_a, inhib_b = _mix(a.inhibitors, b.inhibitors, rng.integers(0, INHIBITOR_MASK + 1, size=pairs))
    tail = a.tail_length
    return Genomes(act_a, rep_a, coord_a, inhib_a, tail), Genomes(act_b, rep_b, coord_b, inhib_b, tail)
