"""Mutation (paper p. 5): after each recombination one of two types, chosen at random per child.

* :func:`replace_genes`: each gene has a chance of being replaced by a completely random gene.
* :func:`flip_bits`: each part of each gene (activation, repetitions) has a chance of having one random
  bit flipped; so has each part of the affecters, taken as the paper describes them: the coordinators'
  six per-leg bit pairs and the inhibitors' five groups (the pairs of leg 0, of leg 1, ...). A flip that
  takes the repetitions above ``max_repetitions`` clamps them to it.

Each chromosome draws one uniform per gene part and per affecter part (and one for the type): the part
mutates if it is below the rate, and the same uniform divided by the rate (again uniform) picks the bit or
the new activation. One draw and one compiled loop over all chromosomes (:func:`mutate` runs on every
offspring of every population each generation).
"""

import numba
import numpy as np
from gaitkit.sim.activation import ACTIVATION_BITS, ACTIVATION_MASK

from .population import Genomes

__all__ = ["flip_bits", "mutate", "mutate_rows", "replace_genes", "uniforms_per_chromosome"]

#: Each inhibitor group: (first bit from the top, size): leg 0's five pairs, leg 1's four, ...
_INHIBITOR_GROUPS = ((0, 5), (5, 4), (9, 3), (12, 2), (14, 1))
#: The coordinators' six per-leg bit pairs, as (first bit from the top, size).
_COORDINATOR_PAIRS = tuple((2 * leg, 2) for leg in range(6))
_INHIBITOR_TOPS, _INHIBITOR_SIZES = (np.array(c, dtype=np.int64) for c in zip(*_INHIBITOR_GROUPS, strict=True))
_COORDINATOR_TOPS, _COORDINATOR_SIZES = (np.array(c, dtype=np.int64) for c in zip(*_COORDINATOR_PAIRS, strict=True))


#: Uniforms per chromosome besides two per gene: the type, the six coordinator pairs, the five inhibitor groups.
_EXTRA = 1 + len(_COORDINATOR_PAIRS) + len(_INHIBITOR_GROUPS)


def uniforms_per_chromosome(genes):
    """Uniforms :func:`mutate` draws per chromosome of ``genes`` genes."""
    return 2 * genes + _EXTRA


@numba.njit(cache=True, inline="always")
def _scaled(u, rate, levels):
    """Given ``u < rate``, ``u / rate`` is uniform in [0, 1): the level it picks among ``levels``."""
    return min(np.int64(u / rate * levels), levels - 1)


@numba.njit(cache=True)
def _flip_parts(value, draws, tops, sizes, rate):
    """``value`` with, per (top bit, size) part and with probability ``rate``, one random bit of it flipped."""
    width = 0
    for k in range(sizes.shape[0]):
        width += sizes[k]
    mask = 0
    for k in range(sizes.shape[0]):
        if draws[k] < rate:
            mask |= np.int64(1) << (width - 1 - tops[k] - _scaled(draws[k], rate, sizes[k]))
    return value ^ mask


@numba.njit(cache=True)
def mutate_rows(activations, repetitions, coordinators, inhibitors, draws, rate, affecter_rate, max_repetitions):
    """In place, chromosome ``n`` from its uniforms ``draws[n]``: [type, one per gene's activation, one per
    gene's repetitions, one per coordinator pair, one per inhibitor group]. A part mutates if its uniform
    is below the rate; the same uniform, rescaled, then picks the bit (or the new activation)."""
    genes = activations.shape[1]
    repetition_bits = 0
    while max_repetitions >> repetition_bits:
        repetition_bits += 1
    for n in range(activations.shape[0]):
        d = draws[n]
        if d[0] < 0.5:
            for g in range(genes):
                if d[1 + g] < rate:
                    activations[n, g] = _scaled(d[1 + g], rate, ACTIVATION_MASK + 1)
                    repetitions[n, g] = np.int64(d[1 + genes + g] * (max_repetitions + 1))
            continue
        for g in range(genes):
            if d[1 + g] < rate:
                activations[n, g] ^= np.int64(1) << _scaled(d[1 + g], rate, ACTIVATION_BITS)
            if d[1 + genes + g] < rate:
                flipped = repetitions[n, g] ^ (np.int64(1) << _scaled(d[1 + genes + g], rate, repetition_bits))
                repetitions[n, g] = min(flipped, max_repetitions)
        affecters = 1 + 2 * genes
        coordinators[n] = _flip_parts(coordinators[n], d[affecters:affecters + 6], _COORDINATOR_TOPS,
                                      _COORDINATOR_SIZES, affecter_rate)
        inhibitors[n] = _flip_parts(inhibitors[n], d[affecters + 6:], _INHIBITOR_TOPS, _INHIBITOR_SIZES,
                                    affecter_rate)


def _run(genomes, layout, rate, affecter_rate, rng, kind=None):
    """Mutate copies of ``genomes``; ``kind`` 0 forces replacement, 1 bit flips, ``None`` picks at random."""
    draws = rng.random((len(genomes), uniforms_per_chromosome(genomes.activations.shape[1])))
    if kind is not None:
        draws[:, 0] = kind
    activations, repetitions = genomes.activations.copy(), genomes.repetitions.copy()
    coordinators, inhibitors = genomes.coordinators.copy(), genomes.inhibitors.copy()
    mutate_rows(activations, repetitions, coordinators, inhibitors, draws, float(rate), float(affecter_rate),
                layout.max_repetitions)
    return Genomes(activations, repetitions, coordinators, inhibitors, genomes.tail_length)


def replace_genes(genomes, layout, rate, rng):
    """Replace each gene with probability ``rate`` by a random one (activation and repetitions uniform)."""
    return _run(genomes, layout, rate, 0.0, rng, kind=0.0)


def flip_bits(genomes, layout, rate, rng, affecter_rate=None):
    """Flip one random bit of each gene part, each with probability ``rate``, and of each affecter part, each
    with probability ``affecter_rate`` (default ``rate``)."""
    return _run(genomes, layout, rate, rate if affecter_rate is None else affecter_rate, rng, kind=1.0)


def mutate(genomes, layout, rate, rng, affecter_rate=None):
    """Each chromosome gets one of the two mutation types, chosen with probability 1/2."""
    return _run(genomes, layout, rate, rate if affecter_rate is None else affecter_rate, rng)
