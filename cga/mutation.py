"""Mutation (paper p. 5): after each recombination one of two types, chosen at random per child.

* :func:`replace_genes`: each gene has a chance of being replaced by a completely random gene.
* :func:`flip_bits`: each part of each gene (activation, repetitions) has a chance of having one random
  bit flipped; so has each part of the affecters, taken as the paper describes them: the coordinators'
  six per-leg bit pairs and the inhibitors' five groups (the pairs of leg 0, of leg 1, ...). A flip that
  takes the repetitions above ``max_repetitions`` clamps them to it.

Each function draws its uniforms with one call per kind and applies them in one compiled loop over the
chromosomes (:func:`mutate` runs once per generation on every offspring of every population).
"""

import numba
import numpy as np

from sim.activation import ACTIVATION_BITS, ACTIVATION_MASK

from .population import Genomes

__all__ = ["flip_bits", "mutate", "replace_genes"]

#: Each inhibitor group: (first bit from the top, size): leg 0's five pairs, leg 1's four, ...
_INHIBITOR_GROUPS = ((0, 5), (5, 4), (9, 3), (12, 2), (14, 1))
#: The coordinators' six per-leg bit pairs, as (first bit from the top, size).
_COORDINATOR_PAIRS = tuple((2 * leg, 2) for leg in range(6))
_INHIBITOR_TOPS, _INHIBITOR_SIZES = (np.array(c, dtype=np.int64) for c in zip(*_INHIBITOR_GROUPS, strict=True))
_COORDINATOR_TOPS, _COORDINATOR_SIZES = (np.array(c, dtype=np.int64) for c in zip(*_COORDINATOR_PAIRS, strict=True))


@numba.njit(cache=True)
def _replace_row(activations, repetitions, draws, rate, max_repetitions):
    for g in range(activations.shape[0]):
        if draws[g, 0] < rate:
            activations[g] = np.int64(draws[g, 1] * (ACTIVATION_MASK + 1))
            repetitions[g] = np.int64(draws[g, 2] * (max_repetitions + 1))


@numba.njit(cache=True)
def _flip_parts(value, draws, tops, sizes, rate):
    """``value`` with, per (top bit, size) part and with probability ``rate``, one random bit of it flipped."""
    width = 0
    for k in range(sizes.shape[0]):
        width += sizes[k]
    mask = 0
    for k in range(sizes.shape[0]):
        if draws[k, 0] < rate:
            mask |= np.int64(1) << (width - 1 - tops[k] - np.int64(draws[k, 1] * sizes[k]))
    return value ^ mask


@numba.njit(cache=True)
def _flip_row(activations, repetitions, gene_draws, repetition_draws, rate, max_repetitions):
    repetition_bits = 0
    while max_repetitions >> repetition_bits:
        repetition_bits += 1
    for g in range(activations.shape[0]):
        if gene_draws[g, 0] < rate:
            activations[g] ^= np.int64(1) << np.int64(gene_draws[g, 1] * ACTIVATION_BITS)
        if repetition_draws[g, 0] < rate:
            repetitions[g] = min(repetitions[g] ^ (np.int64(1) << np.int64(repetition_draws[g, 1] * repetition_bits)),
                                 max_repetitions)


@numba.njit(cache=True)
def _mutate(activations, repetitions, coordinators, inhibitors, replace, genes, reps, coords, inhibs, use_replace,
            rate, affecter_rate, max_repetitions):
    """In place: each row replaced (``use_replace[n] < 0.5``) or bit-flipped, from the given uniforms."""
    for n in range(activations.shape[0]):
        if use_replace[n] < 0.5:
            _replace_row(activations[n], repetitions[n], replace[n], rate, max_repetitions)
        else:
            _flip_row(activations[n], repetitions[n], genes[n], reps[n], rate, max_repetitions)
            coordinators[n] = _flip_parts(coordinators[n], coords[n], _COORDINATOR_TOPS, _COORDINATOR_SIZES,
                                          affecter_rate)
            inhibitors[n] = _flip_parts(inhibitors[n], inhibs[n], _INHIBITOR_TOPS, _INHIBITOR_SIZES, affecter_rate)


def _run(genomes, layout, rate, affecter_rate, replace=None, flips=None, use_replace=None):
    count, width = genomes.activations.shape
    replace = np.zeros((count, width, 3)) if replace is None else replace
    flips = [np.zeros((count, width, 2)), np.zeros((count, width, 2)), np.zeros((count, 6, 2)),
             np.zeros((count, 5, 2))] if flips is None else flips
    activations, repetitions = genomes.activations.copy(), genomes.repetitions.copy()
    coordinators, inhibitors = genomes.coordinators.copy(), genomes.inhibitors.copy()
    _mutate(activations, repetitions, coordinators, inhibitors, replace, *flips, use_replace, float(rate),
            float(affecter_rate), layout.max_repetitions)
    return Genomes(activations, repetitions, coordinators, inhibitors, genomes.tail_length)


def _flip_draws(genomes, rng):
    count, width = genomes.activations.shape
    return [rng.random((count, width, 2)), rng.random((count, width, 2)), rng.random((count, 6, 2)),
            rng.random((count, 5, 2))]


def replace_genes(genomes, layout, rate, rng):
    """Replace each gene with probability ``rate`` by a random one (activation and repetitions uniform)."""
    replace = rng.random((*genomes.activations.shape, 3))
    return _run(genomes, layout, rate, 0.0, replace=replace, use_replace=np.zeros(len(genomes)))


def flip_bits(genomes, layout, rate, rng, affecter_rate=None):
    """Flip one random bit of each gene part, each with probability ``rate``, and of each affecter part, each
    with probability ``affecter_rate`` (default ``rate``)."""
    affecter_rate = rate if affecter_rate is None else affecter_rate
    flips = _flip_draws(genomes, rng)
    return _run(genomes, layout, rate, affecter_rate, flips=flips, use_replace=np.ones(len(genomes)))


def mutate(genomes, layout, rate, rng, affecter_rate=None):
    """Each chromosome gets one of the two mutation types, chosen with probability 1/2."""
    affecter_rate = rate if affecter_rate is None else affecter_rate
    replace = rng.random((*genomes.activations.shape, 3))
    flips = _flip_draws(genomes, rng)
    return _run(genomes, layout, rate, affecter_rate, replace, flips, rng.random(len(genomes)))
