"""Gene-by-Gene Evaluation (paper p. 5), the CGA's clean-up operator.

Each generation one or two individuals are picked (:func:`pick`). Their genes are evaluated move by move
from the model's per-activation movement over the fitness run (:func:`refine`), on the first pass through
the cycle after the tail:

* a gene whose moves sum to a loss (negative movement) performs poorly in its position and is eliminated
  (its repetitions set to 0), unless that would leave the cycle empty;
* a gene whose repetition ``k`` moves less than repetition ``k - 1`` is cut to its first ``k`` repetitions
  (its later repetitions do worse than its early ones);
* genes with zero repetitions are moved to the end of the cycle, order otherwise kept, so that the active
  genes lead it (:func:`compact`; this never changes what the chromosome plays).

The evolution keeps a refined chromosome only if its fitness is not below the original's.
"""

import numba
import numpy as np

from .population import Genomes

__all__ = ["PICK_UNIFORMS", "compact", "compact_rows", "pick", "pick_rows", "refine", "refine_rows"]

#: Uniforms :func:`pick` draws per population: the first pick, the second, whether the second counts.
PICK_UNIFORMS = 3


@numba.njit(cache=True)
def pick_rows(draws, size, picks, made):
    """:func:`pick` for each population from its :data:`PICK_UNIFORMS` uniforms ``draws[k]``, into ``picks``
    and ``made``."""
    for k in range(draws.shape[0]):
        first = min(np.int64(draws[k, 0] * size), size - 1)
        second = np.int64(draws[k, 1] * max(size - 1, 1))
        second += second >= first
        picks[k, 0] = first
        picks[k, 1] = min(second, size - 1)
        made[k, 0] = True
        made[k, 1] = draws[k, 2] < 0.5 and size > 1


def pick(populations, size, rng):
    """For each of ``populations`` populations of ``size``, one or two distinct individuals (each count with
    probability 1/2): an (S, 2) index array and an (S, 2) mask of the picks made."""
    picks = np.empty((populations, 2), dtype=np.int64)
    made = np.empty((populations, 2), dtype=np.bool_)
    pick_rows(rng.random((populations, PICK_UNIFORMS)), size, picks, made)
    return picks, made


@numba.njit(cache=True)
def compact_rows(activations, repetitions, tail):
    """In place: :func:`compact` on the arrays of chromosomes."""
    cycle = activations.shape[1] - tail
    kept_activations = np.empty(cycle, dtype=np.int64)
    kept_repetitions = np.empty(cycle, dtype=np.int64)
    for row in range(activations.shape[0]):
        n = 0
        for active in (True, False):
            for g in range(tail, activations.shape[1]):
                if (repetitions[row, g] != 0) == active:
                    kept_activations[n] = activations[row, g]
                    kept_repetitions[n] = repetitions[row, g]
                    n += 1
        # Gene by gene, not as slices: a slice assigned from an array compiles numba's shape-mismatch message.
        for g in range(cycle):
            activations[row, tail + g], repetitions[row, tail + g] = kept_activations[g], kept_repetitions[g]


def compact(genomes):
    """Move zero-repetition cycle genes behind the active ones (stable); the expansion is unchanged."""
    activations, repetitions = genomes.activations.copy(), genomes.repetitions.copy()
    compact_rows(activations, repetitions, genomes.tail_length)
    return Genomes(activations, repetitions, genomes.coordinators, genomes.inhibitors, genomes.tail_length)


@numba.njit(cache=True)
def _refine(repetitions, traces, tail):
    """In place: eliminate poor genes and cut dropping repetitions (the rules of the module docstring)."""
    count = traces.shape[1]
    genes = repetitions.shape[1]
    for row in range(repetitions.shape[0]):
        reps = repetitions[row]
        t = 0
        for gene in range(tail):
            t += reps[gene]
        cut = np.full(genes, -1, dtype=np.int64)
        eliminated = np.zeros(genes, dtype=np.bool_)
        for gene in range(tail, genes):
            if t >= count:
                break
            r = reps[gene]
            if r == 0:
                continue
            end = min(t + r, count)
            total = 0
            for i in range(t, end):
                total += traces[row, i]
            if total < 0:
                eliminated[gene] = True
            else:
                for k in range(1, end - t):
                    if traces[row, t + k] < traces[row, t + k - 1]:
                        cut[gene] = k
                        break
            t += r
        remaining = 0
        for gene in range(tail, genes):
            if cut[gene] >= 0:
                reps[gene] = cut[gene]
            if not eliminated[gene]:
                remaining += reps[gene]
        if remaining > 0:
            for gene in range(tail, genes):
                if eliminated[gene]:
                    reps[gene] = 0


@numba.njit(cache=True)
def refine_rows(activations, repetitions, traces, tail):
    """In place: :func:`refine` on the arrays of chromosomes."""
    _refine(repetitions, traces, tail)
    compact_rows(activations, repetitions, tail)


def refine(genomes, traces):
    """The refined (then compacted) chromosomes, given each one's (count,) per-activation movement trace."""
    activations, repetitions = genomes.activations.copy(), genomes.repetitions.copy()
    refine_rows(activations, repetitions, np.ascontiguousarray(traces, dtype=np.int64), genomes.tail_length)
    return Genomes(activations, repetitions, genomes.coordinators, genomes.inhibitors, genomes.tail_length)
