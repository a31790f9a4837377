"""Recombination of parent pairs (paper p. 5): the circular crossover and the gene-by-gene crossover.

Both take two :class:`~cga.population.Genomes` of equal size, pair row ``k`` of one with row ``k`` of the
other, and return two children per pair that between them hold exactly the parents' material: at every
gene member, bit and affecter, ``{child_a, child_b} == {parent_a, parent_b}``. :func:`recombine` chooses
between them (or copying) per pair; all three draw their uniforms with one call per kind and cross in one
compiled loop over the pairs.
"""

import numba
import numpy as np
from gaitkit.sim.activation import ACTIVATION_MASK

from .chromosome import COORDINATOR_MASK, INHIBITOR_MASK
from .population import Genomes

__all__ = ["circular", "cross_pairs", "gene_by_gene", "recombine", "uniforms_per_pair"]


#: Uniforms per pair of :func:`recombine`'s draws (``_PER_GENE``: per pair and gene), in the order it draws them.
_KIND, _RING, _PER_GENE, _AFFECTERS = 2, 5, 4, 2


def uniforms_per_pair(genes):
    """Uniforms :func:`recombine` draws per pair of ``genes``-gene parents, by draw, in the order it draws them
    (one call each): ``kind`` (recombine or copy, gene-by-gene or circular), ``ring`` (the circular crossover's
    tail point, section start and length, two affecter swaps), ``genes`` (the gene-by-gene crossover's four
    choices per gene), ``affecters`` (its two affecter masks)."""
    return {"kind": _KIND, "ring": _RING, "genes": _PER_GENE * genes, "affecters": _AFFECTERS}


@numba.njit(cache=True, inline="always")
def _mix(a, b, mask):
    """Bitwise: child one takes ``a``'s bits outside ``mask`` and ``b``'s inside, child two the rest."""
    return (a & ~mask) | (b & mask), (b & ~mask) | (a & mask)


@numba.njit(cache=True)
def cross_pairs(a_act, a_rep, a_coord, a_inhib, b_act, b_rep, b_coord, b_inhib, kind, ring, genes, affecters, tail,
                gene_crossover, crossover_rate):
    """In place on copies of the parents (``a_*`` become child one, ``b_*`` child two), per pair:
    copied unless ``kind[p, 1] < crossover_rate``, then gene-by-gene if ``kind[p, 0] < gene_crossover``,
    else circular (uniforms ``ring[p]``: tail point, section start, section length, two affecter swaps)."""
    width = a_act.shape[1]
    cycle = width - tail
    for p in range(a_act.shape[0]):
        if not kind[p, 1] < crossover_rate:
            continue
        if kind[p, 0] < gene_crossover:
            for g in range(width):
                d = genes[p, g]
                mask = np.int64(d[2] * (ACTIVATION_MASK + 1))
                if d[0] < 0.5:
                    mask = ACTIVATION_MASK if d[1] < 0.5 else 0
                a_act[p, g], b_act[p, g] = _mix(a_act[p, g], b_act[p, g], mask)
                if d[3] < 0.5:
                    a_rep[p, g], b_rep[p, g] = b_rep[p, g], a_rep[p, g]
            coordinators = np.int64(affecters[p, 0] * (COORDINATOR_MASK + 1))
            inhibitors = np.int64(affecters[p, 1] * (INHIBITOR_MASK + 1))
        else:
            d = ring[p]
            point = np.int64(d[0] * (tail + 1))
            start = np.int64(d[1] * cycle)
            length = 1 + np.int64(d[2] * (cycle - 1)) if cycle > 1 else 0
            for g in range(width):
                if (point <= g < tail) or (g >= tail and (g - tail - start + cycle) % cycle < length):
                    a_act[p, g], b_act[p, g] = b_act[p, g], a_act[p, g]
                    a_rep[p, g], b_rep[p, g] = b_rep[p, g], a_rep[p, g]
            coordinators = COORDINATOR_MASK if d[3] < 0.5 else 0
            inhibitors = INHIBITOR_MASK if d[4] < 0.5 else 0
        a_coord[p], b_coord[p] = _mix(a_coord[p], b_coord[p], coordinators)
        a_inhib[p], b_inhib[p] = _mix(a_inhib[p], b_inhib[p], inhibitors)


def _children(a, b, kind, ring, genes, affecters, gene_crossover, crossover_rate):
    pairs, width = a.activations.shape
    kind = np.zeros((pairs, 2)) if kind is None else kind
    ring = np.zeros((pairs, 5)) if ring is None else ring
    genes = np.zeros((pairs, width, 4)) if genes is None else genes
    affecters = np.zeros((pairs, 2)) if affecters is None else affecters
    one = [a.activations.copy(), a.repetitions.copy(), a.coordinators.copy(), a.inhibitors.copy()]
    two = [b.activations.copy(), b.repetitions.copy(), b.coordinators.copy(), b.inhibitors.copy()]
    cross_pairs(*one, *two, kind, ring, genes, affecters, a.tail_length, float(gene_crossover), float(crossover_rate))
    return Genomes(*one, a.tail_length), Genomes(*two, a.tail_length)


def circular(a, b, rng):
    """One point in the tail, two in the circular cycle: the children swap one section of the circle.

    Tail genes from the crossing point on are swapped. In the cycle, a section of 1 to ``cycle - 1``
    consecutive genes starting anywhere (wrapping around the end) is swapped. Each affecter is swapped
    with probability 1/2.
    """
    return _children(a, b, None, rng.random((len(a), 5)), None, None, 0.0, 1.0)


def gene_by_gene(a, b, rng):
    """Crossover in every pair of corresponding genes, between their members or within their bits.

    For each gene, with probability 1/2 the activations are crossed as whole members (swapped with
    probability 1/2), otherwise bit by bit (each bit swapped with probability 1/2). The repetitions are
    crossed as members. The affecters are crossed bit by bit.
    """
    genes = rng.random((*a.activations.shape, 4))
    return _children(a, b, None, None, genes, rng.random((len(a), 2)), 1.0, 1.0)


def recombine(a, b, rng, gene_crossover=0.25, crossover_rate=1.0):
    """Each pair's children: with probability ``crossover_rate`` recombined, ``gene_crossover`` of those by
    :func:`gene_by_gene`, the others by :func:`circular`; the pairs not recombined are copied."""
    kind = rng.random((len(a), _KIND))
    ring = rng.random((len(a), _RING))
    genes = rng.random((*a.activations.shape, _PER_GENE))
    affecters = rng.random((len(a), _AFFECTERS))
    return _children(a, b, kind, ring, genes, affecters, gene_crossover, crossover_rate)
