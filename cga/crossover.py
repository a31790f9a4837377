"""Recombination of parent pairs (paper p. 5): the circular crossover and the gene-by-gene crossover.

Both take two :class:`~cga.population.Genomes` of equal size, pair row ``k`` of one with row ``k`` of the
other, and return two children per pair that between them hold exactly the parents' material: at every
gene member, bit and affecter, ``{child_a, child_b} == {parent_a, parent_b}``.
"""

from dataclasses import dataclass

import numpy as np

from sim.activation import ACTIVATION_MASK

from .chromosome import COORDINATOR_MASK, INHIBITOR_MASK
from .population import Genomes

__all__ = ["Masks", "apply", "circular", "circular_masks", "gene_by_gene", "gene_by_gene_masks", "recombine",
           "swap"]


@dataclass(frozen=True)
class Masks:
    """Which material each pair swaps: activation bits (pairs, genes), repetitions (pairs, genes) bool, and
    coordinator and inhibitor bits (pairs,). A crossover is its masks; :func:`apply` makes the children."""

    activations: np.ndarray
    repetitions: np.ndarray
    coordinators: np.ndarray
    inhibitors: np.ndarray


def swap(a, b, take_b):
    """Children of ``a`` and ``b`` where ``take_b`` (bool, broadcast) marks the entries swapped."""
    return np.where(take_b, b, a), np.where(take_b, a, b)


def _mix(a, b, mask):
    """Bitwise: child one takes ``a``'s bits outside ``mask`` and ``b``'s inside, child two the rest."""
    return (a & ~mask) | (b & mask), (b & ~mask) | (a & mask)


def apply(a, b, masks):
    """The two children of each pair of ``a`` and ``b`` under ``masks``."""
    act_a, act_b = _mix(a.activations, b.activations, masks.activations)
    rep_a, rep_b = swap(a.repetitions, b.repetitions, masks.repetitions)
    coord_a, coord_b = _mix(a.coordinators, b.coordinators, masks.coordinators)
    inhib_a, inhib_b = _mix(a.inhibitors, b.inhibitors, masks.inhibitors)
    tail = a.tail_length
    return Genomes(act_a, rep_a, coord_a, inhib_a, tail), Genomes(act_b, rep_b, coord_b, inhib_b, tail)


def circular_masks(pairs, genes, tail, rng):
    """The masks of :func:`circular` for ``pairs`` pairs of ``genes`` genes, ``tail`` of them the tail."""
    cycle = genes - tail
    draws = rng.random((pairs, 5))
    tail_point = (draws[:, 0:1] * (tail + 1)).astype(np.int64)
    start = (draws[:, 1:2] * cycle).astype(np.int64)
    length = 1 + (draws[:, 2:3] * (cycle - 1)).astype(np.int64) if cycle > 1 else np.zeros((pairs, 1), np.int64)
    affecters = draws[:, 3:5] < 0.5
    position = np.arange(genes)[None, :]
    in_tail = (position < tail) & (position >= tail_point)
    in_section = (position >= tail) & ((position - tail - start) % cycle < length)
    take_b = in_tail | in_section
    return Masks(np.where(take_b, ACTIVATION_MASK, 0), take_b, np.where(affecters[:, 0], COORDINATOR_MASK, 0),
                 np.where(affecters[:, 1], INHIBITOR_MASK, 0))


def circular(a, b, rng):
    """One point in the tail, two in the circular cycle: the children swap one section of the circle.

    Tail genes from the crossing point on are swapped. In the cycle, a section of 1 to ``cycle - 1``
    consecutive genes starting anywhere (wrapping around the end) is swapped. Each affecter is swapped
    with probability 1/2.
    """
    return apply(a, b, circular_masks(*a.activations.shape, a.tail_length, rng))


def gene_by_gene_masks(pairs, genes, rng):
    """The masks of :func:`gene_by_gene` for ``pairs`` pairs of ``genes`` genes."""
    draws = rng.random((pairs, genes, 4))
    by_member, member_swap = draws[..., 0] < 0.5, draws[..., 1] < 0.5
    bits = (draws[..., 2] * (ACTIVATION_MASK + 1)).astype(np.int64)
    activation_mask = np.where(by_member, np.where(member_swap, ACTIVATION_MASK, 0), bits)
    masks = rng.random((pairs, 2))
    return Masks(activation_mask, draws[..., 3] < 0.5, (masks[:, 0] * (COORDINATOR_MASK + 1)).astype(np.int64),
                 (masks[:, 1] * (INHIBITOR_MASK + 1)).astype(np.int64))


def gene_by_gene(a, b, rng):
    """Crossover in every pair of corresponding genes, between their members or within their bits.

    For each gene, with probability 1/2 the activations are crossed as whole members (swapped with
    probability 1/2), otherwise bit by bit (each bit swapped with probability 1/2). The repetitions are
    crossed as members. The affecters are crossed bit by bit.
    """
    return apply(a, b, gene_by_gene_masks(*a.activations.shape, rng))


def recombine(a, b, rng, gene_crossover=0.25, crossover_rate=1.0):
    """Each pair's children: with probability ``crossover_rate`` recombined, ``gene_crossover`` of those by
    :func:`gene_by_gene`, the others by :func:`circular`; the pairs not recombined are copied."""
    pairs, genes = a.activations.shape
    kind = rng.random((pairs, 2))
    by_gene = kind[:, 0] < gene_crossover
    crossed = kind[:, 1] < crossover_rate
    ring = circular_masks(pairs, genes, a.tail_length, rng)
    gene = gene_by_gene_masks(pairs, genes, rng)

    def pick(circle, by):
        shape = (-1, *([1] * (circle.ndim - 1)))
        return np.where(crossed.reshape(shape), np.where(by_gene.reshape(shape), by, circle), np.zeros_like(circle))

    return apply(a, b, Masks(pick(ring.activations, gene.activations), pick(ring.repetitions, gene.repetitions),
                             pick(ring.coordinators, gene.coordinators), pick(ring.inhibitors, gene.inhibitors)))
