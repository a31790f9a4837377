"""Fast batch fitness: the leg-state model's compiled kernel (:mod:`sim.kernel`) over many chromosomes.

The kernel plays genes (12-bit words, each repeated); a chromosome's affecters change its words
(:func:`cga.expansion.affect`), so this module applies them, compiled, and hands the words to the kernel. The
tests check it agrees with the scalar reference :mod:`sim.model` exactly, on random sequences, chromosomes and
robots.
"""

import numba
import numpy as np
from gaitkit.sim.kernel import MEMO_TYPE, TABLES_TYPE, call_memo, int_array, kernel_tables, new_memo
from gaitkit.sim.kernel import play_batch as _play_words_batch
from gaitkit.sim.kernel import play_rows as _play_words
from gaitkit.sim.model import FITNESS_ACTIVATIONS
from gaitkit.sim.rules import straight_fitness

from .expansion import affect
from .population import Genomes

__all__ = ["evaluate", "evaluate_sequences", "kernel_tables", "new_memo", "play_batch", "play_rows"]

_affect = numba.njit(cache=True)(affect)
_straight = numba.njit(cache=True)(straight_fitness)

# Declared types, so that each entry point compiles once (see sim.kernel: the CGA calls these with constants).
_INT, _BOOL, _ints = numba.types.int64, numba.types.boolean, int_array

_PLAY_ROWS = numba.void(TABLES_TYPE, MEMO_TYPE, _INT, _ints(2), _ints(2), _ints(1), _ints(1), _INT, _INT, _BOOL,
                        _ints(1), _ints(1), _ints(2), _ints(1), _INT, _INT)
_PLAY_BATCH = numba.void(TABLES_TYPE, MEMO_TYPE, _ints(2), _ints(2), _ints(1), _ints(1), _INT, _INT, _BOOL, _ints(1),
                         _ints(1), _ints(2), _INT)


@numba.njit(cache=True)
def _words(activations, coordinators, inhibitors, order, first, last):
    """The words the kernel plays: each chromosome's activations as its affecters change them (rows of
    ``order[first:last]``; the others are left zero)."""
    words = np.zeros(activations.shape, dtype=np.int64)
    for c in range(first, last):
        b = order[c]
        for g in range(activations.shape[1]):
            # The model reads only the 12 activation bits.
            words[b, g] = _affect(activations[b, g], coordinators[b], inhibitors[b]) & 0xFFF
    return words


@numba.njit(_PLAY_ROWS, cache=True)
def play_rows(tables, memo, lane, activations, repetitions, coordinators, inhibitors, tail, count, straight, totals,
              rows, traces, order, first, last):
    """Into ``totals[b]``, for each row ``b`` of ``order[first:last]``, the chromosome's movement over ``count``
    activations (:func:`sim.kernel.play_rows`), or with ``straight`` its :func:`sim.rules.straight_fitness`;
    its per-step movement into ``traces[rows[b]]`` where ``rows[b] >= 0``."""
    words = _words(activations, coordinators, inhibitors, order, first, last)
    ends = np.zeros((activations.shape[0] if straight else 0, 2), dtype=np.int64)
    _play_words(tables, memo, lane, words, repetitions, tail, count, totals, ends, rows, traces, order, first, last)
    if straight:
        for c in range(first, last):
            b = order[c]
            totals[b] = _straight(totals[b], ends[b, 0], ends[b, 1])


@numba.njit(_PLAY_BATCH, cache=True)
def play_batch(tables, memo, activations, repetitions, coordinators, inhibitors, tail, count, straight, totals, rows,
               traces, threads):
    """:func:`play_rows` for every row, on ``threads`` threads when the batch is large enough."""
    batch = activations.shape[0]
    words = _words(activations, coordinators, inhibitors, np.arange(batch), 0, batch)
    ends = np.zeros((batch if straight else 0, 2), dtype=np.int64)
    _play_words_batch(tables, memo, words, repetitions, tail, count, totals, ends, rows, traces, threads)
    if straight:
        for b in range(batch):
            totals[b] = _straight(totals[b], ends[b, 0], ends[b, 1])


def evaluate(robot, genomes, count=FITNESS_ACTIVATIONS, trace=None, straight=False):
    """Each chromosome's forward movement (subunits) over ``count`` activations from the start posture, or
    with ``straight`` the :func:`sim.rules.straight_fitness` of its walk.

    With ``trace`` (``True`` for every chromosome, or an index array of some), also returns their
    (len(trace), count) per-activation movements, in the order given.
    """
    if not isinstance(genomes, Genomes):
        raise TypeError(f"expected Genomes, got {type(genomes).__name__}")
    if count < 1:
        raise ValueError(f"count must be >= 1, got {count}")
    if len(genomes) and (genomes.cycle_repetitions.sum(axis=1) == 0).any():
        raise ValueError("a chromosome's cycle expands to no activation")
    totals = np.empty(len(genomes), dtype=np.int64)
    rows = np.full(len(genomes), -1, dtype=np.int64)
    traced = np.arange(len(genomes)) if trace is True else np.asarray([] if trace is None else trace, dtype=np.int64)
    rows[traced] = np.arange(len(traced))
    traces = np.zeros((max(len(traced), 1), count if len(traced) else 0), dtype=np.int64)
    if len(genomes):
        threads = numba.get_num_threads()
        play_batch(kernel_tables(robot), call_memo(len(genomes), threads), genomes.activations, genomes.repetitions,
                   genomes.coordinators, genomes.inhibitors, genomes.tail_length, count, straight, totals, rows, traces,
                   threads)
    if trace is None:
        return totals
    return totals, traces[:len(traced)]


def evaluate_sequences(robot, sequences, count=FITNESS_ACTIVATIONS):
    """:func:`evaluate` for :class:`sim.sequence.ActivationSequence` objects (each activation one gene)."""
    tail = max(len(s.tail) for s in sequences)
    cycle = max(len(s.cycle) for s in sequences)
    activations = np.zeros((len(sequences), tail + cycle), dtype=np.int64)
    repetitions = np.zeros_like(activations)
    for row, sequence in enumerate(sequences):
        activations[row, :len(sequence.tail)] = sequence.tail
        repetitions[row, :len(sequence.tail)] = 1
        activations[row, tail:tail + len(sequence.cycle)] = sequence.cycle
        repetitions[row, tail:tail + len(sequence.cycle)] = 1
    zeros = np.zeros(len(sequences), dtype=np.int64)
    return evaluate(robot, Genomes(activations, repetitions, zeros, zeros, tail), count)
