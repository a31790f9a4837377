"""Mutation (paper p. 5): after each recombination one of two types, chosen at random per child.

* :func:`replace_genes`: each gene has a chance of being replaced by a completely random gene.
* :func:`flip_bits`: each part of each gene (activation, repetitions) has a chance of having one random
  bit flipped; so has each part of the affecters, taken as the paper describes them: the coordinators'
  six per-leg bit pairs and the inhibitors' five groups (the pairs of leg 0, of leg 1, ...). A flip that
  takes the repetitions above ``max_repetitions`` clamps them to it.
"""

import numpy as np

from sim.activation import ACTIVATION_BITS, ACTIVATION_MASK

from .population import Genomes

__all__ = ["flip_bits", "mutate", "replace_genes"]

#: Each inhibitor group: (first bit from the top, size): leg 0's five pairs, leg 1's four, ...
_INHIBITOR_GROUPS = ((0, 5), (5, 4), (9, 3), (12, 2), (14, 1))
#: The coordinators' six per-leg bit pairs, as (top bit, size) parts.
_COORDINATOR_PAIRS = tuple((2 * leg, 2) for leg in range(6))
_PART_ARRAYS = {parts: tuple(np.array(column, dtype=np.int64) for column in zip(*parts, strict=True))
                for parts in (_INHIBITOR_GROUPS, _COORDINATOR_PAIRS)}


def replace_genes(genomes, layout, rate, rng):
    """Replace each gene with probability ``rate`` by a random one (activation and repetitions uniform)."""
    draws = rng.random((*genomes.activations.shape, 3))
    hit = draws[..., 0] < rate
    activations = np.where(hit, (draws[..., 1] * (ACTIVATION_MASK + 1)).astype(np.int64), genomes.activations)
    repetitions = np.where(hit, (draws[..., 2] * (layout.max_repetitions + 1)).astype(np.int64),
                           genomes.repetitions)
    return Genomes(activations, repetitions, genomes.coordinators, genomes.inhibitors, genomes.tail_length)


def _flip(values, bits, rate, rng):
    draws = rng.random((*values.shape, 2))
    bit = (draws[..., 1] * bits).astype(np.int64)
    return np.where(draws[..., 0] < rate, values ^ (np.int64(1) << bit), values)


def _flip_parts(values, parts, rate, rng):
    """Flip, with probability ``rate`` per part, one random bit of each (top bit, size) part of 15/12 bits."""
    tops, sizes = _PART_ARRAYS[parts]
    width = int(sizes.sum())
    draws = rng.random((len(values), len(parts), 2))
    bit = width - 1 - tops - (draws[..., 1] * sizes).astype(np.int64)
    # The parts are disjoint, so the sum of their one-bit masks is their union.
    return values ^ np.where(draws[..., 0] < rate, np.int64(1) << bit, 0).sum(axis=1)


def flip_bits(genomes, layout, rate, rng, affecter_rate=None):
    """Flip one random bit of each gene part, each with probability ``rate``, and of each affecter part, each
    with probability ``affecter_rate`` (default ``rate``)."""
    affecter_rate = rate if affecter_rate is None else affecter_rate
    repetition_bits = layout.max_repetitions.bit_length()
    activations = _flip(genomes.activations, ACTIVATION_BITS, rate, rng)
    repetitions = np.minimum(_flip(genomes.repetitions, repetition_bits, rate, rng), layout.max_repetitions)
    coordinators = _flip_parts(genomes.coordinators, _COORDINATOR_PAIRS, affecter_rate, rng)
    inhibitors = _flip_parts(genomes.inhibitors, _INHIBITOR_GROUPS, affecter_rate, rng)
    return Genomes(activations, repetitions, coordinators, inhibitors, genomes.tail_length)


def mutate(genomes, layout, rate, rng, affecter_rate=None):
    """Each chromosome gets one of the two mutation types, chosen with probability 1/2."""
    replaced = replace_genes(genomes, layout, rate, rng)
    flipped = flip_bits(genomes, layout, rate, rng, affecter_rate)
    use_replace = rng.random(len(genomes)) < 0.5
    row = use_replace[:, None]
    return Genomes(np.where(row, replaced.activations, flipped.activations),
                   np.where(row, replaced.repetitions, flipped.repetitions),
                   np.where(use_replace, replaced.coordinators, flipped.coordinators),
                   np.where(use_replace, replaced.inhibitors, flipped.inhibitors), genomes.tail_length)
