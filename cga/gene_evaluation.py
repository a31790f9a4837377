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

__all__ = ["compact", "pick", "refine"]


def pick(populations, size, rng):
    """For each of ``populations`` populations of ``size``, one or two distinct individuals (each count with
    probability 1/2): an (S, 2) index array and an (S, 2) mask of the picks made."""
    draws = rng.random((populations, 3))
    first = (draws[:, 0] * size).astype(np.int64)
    second = (draws[:, 1] * max(size - 1, 1)).astype(np.int64)
    second += second >= first
    made = np.stack([np.ones(populations, dtype=bool), (draws[:, 2] < 0.5) & (size > 1)], axis=1)
    return np.stack([first, np.minimum(second, size - 1)], axis=1), made


def compact(genomes):
    """Move zero-repetition cycle genes behind the active ones (stable); the expansion is unchanged."""
    tail = genomes.tail_length
    cycle_reps = genomes.repetitions[:, tail:]
    order = np.argsort(cycle_reps == 0, axis=1, kind="stable") + tail
    head = np.broadcast_to(np.arange(tail), (len(genomes), tail))
    order = np.concatenate([head, order], axis=1)
    rows = np.arange(len(genomes))[:, None]
    return Genomes(genomes.activations[rows, order], genomes.repetitions[rows, order], genomes.coordinators,
                   genomes.inhibitors, tail)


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


def refine(genomes, traces):
    """The refined (then compacted) chromosomes, given each one's (count,) per-activation movement trace."""
    repetitions = genomes.repetitions.copy()
    _refine(repetitions, np.ascontiguousarray(traces, dtype=np.int64), genomes.tail_length)
    return compact(Genomes(genomes.activations, repetitions, genomes.coordinators, genomes.inhibitors,
                           genomes.tail_length))
