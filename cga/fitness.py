"""Fast batch fitness: the leg-state model of :mod:`sim.model`, compiled with numba, over many chromosomes.

A third implementation of one definition (after ``sim.model`` and ``sim.batch``); the tests check it agrees
with the scalar reference exactly, on random sequences, chromosomes and robots. It plays the genes directly
(no expanded arrays) on the robot compiled to leg-position automata and a balance table (:mod:`cga.legs`),
runs chromosomes in parallel on every core, and skips what repeats exactly (the model is deterministic, so
from an equal state the same activations move the robot equally): once the state at a gene boundary of a
cycle pass equals the state at that boundary of the previous pass, the rest of the pass and every remaining
whole pass are added without simulating them; once an activation leaves the state unchanged, so are its
remaining repetitions; and a gene played from a state it was played from before in the same call is
replayed from a memo.
"""

import os
from dataclasses import fields

import numba
import numpy as np
from gaitkit.sim.model import FITNESS_ACTIVATIONS, SUBUNITS

from .expansion import affect
from .legs import COM_X, COM_Y, MARGIN, PENALTY, TOLERANCE, WEIGHT, compile_robot, supported
from .population import Genomes

__all__ = ["evaluate", "evaluate_sequences", "kernel_tables", "play_batch", "play_rows"]

_affect = numba.njit(cache=True)(affect)

if "NUMBA_THREADING_LAYER" not in os.environ:
    # OpenMP where it loads: a run makes thousands of short parallel calls, and waking numba's own workqueue
    # pool costs about 165 us a call on a 2-core machine against OpenMP's 10 (its workers spin briefly).
    numba.config.THREADING_LAYER = "default"
    numba.config.THREADING_LAYER_PRIORITY = ["omp", "workqueue", "tbb"]

#: Slots of play_rows' memo of gene plays (a generation's offspring make about 1,500 distinct plays), and the
#: fewest rows a call must play to keep one (allocating it costs more than a few rows gain from it).
_MEMO_BITS = 14
_MEMO_SLOTS = 1 << _MEMO_BITS
_MEMO_ROWS = 16
#: Fibonacci hashing's multiplier (2**64 / golden ratio, as a wrapping int64).
_MIX = np.int64(-7046029254386353131)


@numba.njit(cache=True)
def _bits(largest):
    """Bits that hold 0..largest."""
    bits = 0
    while largest >> bits:
        bits += 1
    return bits


#: SUBUNITS // n for n = 0..6 grounded legs (0 for none), so the kernel divides by table lookup.
_SHARE = np.array([0] + [SUBUNITS // n for n in range(1, 7)], dtype=np.int64)


#: id(robot) -> (robot, its kernel tables): by identity, because hashing a robot (every leg's every field) on
#: each of the thousands of calls in a run costs more than some evaluations.
_TABLES = {}


def kernel_tables(robot):
    """The robot as the kernel's tuple of arrays (:class:`cga.legs.Legs`' fields, in order)."""
    entry = _TABLES.get(id(robot))
    if entry is None or entry[0] is not robot:
        if len(_TABLES) >= 64:
            _TABLES.clear()
        legs = compile_robot(robot)
        entry = _TABLES[id(robot)] = (robot, tuple(getattr(legs, f.name) for f in fields(legs)))
    return entry[1]


@numba.njit(cache=True)
def play_rows(tables, activations, repetitions, coordinators, inhibitors, tail, count, totals, rows, traces, order,
               first, last):
    """Into ``totals[b]``, for each row ``b`` of ``order[first:last]``, the chromosome's movement over ``count``
    activations; its per-step movement into ``traces[rows[b]]`` where ``rows[b] >= 0``.

    One function with no calls taking arrays in its loops: numba counts references to each array handed to
    a function, atomically, and that cost more than the steps themselves (and, on arrays shared between
    threads, kept the second core waiting on the first).
    """
    (up, up_next, up_start, back, back_next, back_moved, back_start, foot_x, foot_y, body, support, base,
     stride) = tables
    genes = activations.shape[1]
    cycle = genes - tail
    words = np.empty(genes, dtype=np.int64)
    # The leg numbers (cga.legs): u vertical, h horizontal; as one row of 12 where the state is compared.
    u = np.empty(6, dtype=np.int64)
    h = np.empty(6, dtype=np.int64)
    ups = np.empty(6, dtype=np.int64)
    feet_x = np.empty(6, dtype=np.int64)
    before = np.empty(12, dtype=np.int64)
    # The state at each gene boundary of this pass and of the previous whole pass, and the movement so far
    # within the pass (double-buffered: pass n writes row n % 2 and reads the other), and where it began.
    marks = np.empty((2, max(cycle, 1), 12), dtype=np.int64)
    sums = np.empty((2, max(cycle, 1)), dtype=np.int64)
    start = np.empty(12, dtype=np.int64)
    tolerance, penalty, weight = body[TOLERANCE], SUBUNITS // 2 * body[PENALTY], body[WEIGHT]
    table = support.shape[0] > 0
    # Memo of gene plays, (state, word, repetitions) -> (state after, movement): offspring of one generation
    # share most of their genes and pass through the same states, so most plays repeat one made before.
    # A key is two int64: legs 0-2's numbers, and legs 3-5's with the word and the repetitions (where they
    # fit: up to 14 bits of numbers per leg); the state after is packed alike.
    up_bits = _bits(up.shape[1] - 1)
    back_bits = _bits(back.shape[1] - 1)
    memo = 3 * (up_bits + back_bits) + 12 + 8 <= 62 and last - first >= _MEMO_ROWS
    slots = _MEMO_SLOTS if memo else 1
    low_keys, high_keys = np.zeros(slots, dtype=np.int64), np.full(slots, -1, dtype=np.int64)
    low_ends, high_ends, gains = np.empty(slots, np.int64), np.empty(slots, np.int64), np.empty(slots, np.int64)
    for c in range(first, last):
        b = order[c]
        row = rows[b]
        record = row >= 0 and count > 0
        for g in range(genes):
            # The model reads only the 12 activation bits; the memo's keys hold no more.
            words[g] = _affect(activations[b, g], coordinators[b], inhibitors[b]) & 0xFFF
        period = 0
        for g in range(tail, genes):
            period += max(repetitions[b, g], 0)
        for i in range(6):
            u[i] = up_start[i]
            h[i] = back_start[i]
        total = moved = previous_total = 0
        t = start_t = passes = current = 0
        known = in_pass = False
        g = 0
        while t < count:
            if g == genes:                                  # a pass ends where it wrapped
                total += moved
                passes += 1
                in_pass = False
                known = t == start_t + period
                previous_total = moved
                g = tail
            if g >= tail:
                if period == 0:
                    break
                j = g - tail
                if not in_pass:
                    in_pass = True
                    start_t = t
                    moved = 0
                    current = passes % 2
                    for i in range(6):
                        start[i] = u[i]
                        start[6 + i] = h[i]
                if known and not record and start_t + period <= count:
                    same = True
                    for i in range(6):
                        same &= u[i] == marks[1 - current, j, i] and h[i] == marks[1 - current, j, 6 + i]
                    if same:
                        # From an equal state the rest of the pass repeats the previous pass's rest, and ends
                        # where the previous pass ended: where this one began. So every later pass is this one.
                        moved += previous_total - sums[1 - current, j]
                        t = start_t + period
                        for i in range(6):
                            u[i] = start[i]
                            h[i] = start[6 + i]
                        whole = (count - t) // period
                        total += (whole + 1) * moved
                        t += whole * period
                        moved = 0
                        passes += 1
                        known = in_pass = False     # what is left is less than a pass: simulated
                        g = tail
                        continue
                for i in range(6):
                    marks[current, j, i] = u[i]
                    marks[current, j, 6 + i] = h[i]
                sums[current, j] = moved
            word = words[g]
            left = max(min(repetitions[b, g], count - t), 0)     # as range(): a negative count plays nothing
            gained = 0
            store = False
            key_low = key_high = slot = 0
            if memo and not record and 0 < left < 256:
                for i in range(3):
                    key_low = (((key_low << up_bits) | u[i]) << back_bits) | h[i]
                    key_high = (((key_high << up_bits) | u[3 + i]) << back_bits) | h[3 + i]
                key_high = (((key_high << 12) | word) << 8) | left
                slot = ((((key_low * _MIX) ^ key_high) * _MIX) >> (64 - _MEMO_BITS)) & (_MEMO_SLOTS - 1)
                if high_keys[slot] == key_high and low_keys[slot] == key_low:
                    end_low, end_high = low_ends[slot], high_ends[slot]
                    for i in range(2, -1, -1):
                        h[i], h[3 + i] = end_low & ((1 << back_bits) - 1), end_high & ((1 << back_bits) - 1)
                        end_low, end_high = end_low >> back_bits, end_high >> back_bits
                        u[i], u[3 + i] = end_low & ((1 << up_bits) - 1), end_high & ((1 << up_bits) - 1)
                        end_low, end_high = end_low >> up_bits, end_high >> up_bits
                    gained = gains[slot]
                    t += left
                    left = 0
                else:
                    store = True
            while left:
                for i in range(6):
                    before[i] = u[i]
                    before[6 + i] = h[i]
                movement = 0
                for half in range(2):
                    # sim.model._half_step: 1) vertical moves; 2) the grounded legs and their balance, the feet
                    # where they stand before 3) the horizontal moves; 4-6) the movement credited.
                    low = np.int64(1) << 62
                    for i in range(6):
                        k = up_next[i, u[i], (word >> (11 - 2 * i)) & 1, half]
                        u[i] = k
                        ups[i] = up[i, k]
                        low = min(low, ups[i])
                    ceiling = low + tolerance
                    mask = count_right = count_left = 0
                    for i in range(6):
                        grounded = (ups[i] < 0) & (ups[i] <= ceiling)
                        mask |= np.int64(grounded) << i
                        if i % 2 == 0:
                            count_right += grounded
                        else:
                            count_left += grounded
                    grounded_count = count_right + count_left
                    balanced = False
                    if grounded_count >= 3:
                        if table:
                            s = base[mask]
                            for i in range(6):
                                s += h[i] * stride[mask, i]
                            balanced = support[s] != 0
                        else:
                            for i in range(6):
                                feet_x[i] = foot_x[i] - back[i, h[i]]
                            balanced = supported(feet_x, foot_y, mask, body[COM_X], body[COM_Y], body[MARGIN])
                    right = left_thrust = 0
                    for i in range(6):
                        bit = (word >> (10 - 2 * i)) & 1
                        thrust = back_moved[i, h[i], bit, half] * ((mask >> i) & 1)
                        h[i] = back_next[i, h[i], bit, half]
                        if i % 2 == 0:
                            right += thrust
                        else:
                            left_thrust += thrust
                    movement += _SHARE[grounded_count] * (right + left_thrust)
                    if not balanced:
                        movement -= penalty
                    if count_right and count_left:
                        movement -= weight * abs(_SHARE[count_right] * right - _SHARE[count_left] * left_thrust) // 2
                # Once a step leaves the state as it found it (every leg at a limit or at rest), the remaining
                # repetitions repeat that step exactly, so they are added without simulating.
                same = True
                for i in range(6):
                    same &= u[i] == before[i] and h[i] == before[6 + i]
                runs = left if same else 1
                if record:
                    traces[row, t:t + runs] = movement
                gained += runs * movement
                t += runs
                left -= runs
            if store:
                end_low = end_high = 0
                for i in range(3):
                    end_low = (((end_low << up_bits) | u[i]) << back_bits) | h[i]
                    end_high = (((end_high << up_bits) | u[3 + i]) << back_bits) | h[3 + i]
                low_keys[slot], high_keys[slot] = key_low, key_high
                low_ends[slot], high_ends[slot], gains[slot] = end_low, end_high, gained
            if g >= tail:
                moved += gained
            else:
                total += gained
            g += 1
        if in_pass:
            total += moved
        totals[b] = total


@numba.njit(cache=True)
def _interleaved(count, threads):
    """An order of ``count`` rows in which each thread's contiguous share takes every ``threads``-th row:
    stacked populations differ in cost (a population just restarted is all random chromosomes, slower to
    evaluate than a converged one), so contiguous shares would leave one core idle while the other finishes."""
    order = np.empty(count, dtype=np.int64)
    n = 0
    for thread in range(threads):
        for row in range(thread, count, threads):
            order[n] = row
            n += 1
    return order


@numba.njit(cache=True, parallel=True)
def _play_parallel(tables, activations, repetitions, coordinators, inhibitors, tail, count, totals, rows, traces, order,
                   threads):
    share = (activations.shape[0] + threads - 1) // threads
    for thread in numba.prange(threads):
        play_rows(tables, activations, repetitions, coordinators, inhibitors, tail, count, totals, rows, traces, order,
                  min(thread * share, activations.shape[0]), min((thread + 1) * share, activations.shape[0]))


#: Below this many activation steps a batch runs on one core: waking threads would cost more than it saves.
PARALLEL_STEPS = 20000


@numba.njit(cache=True)
def play_batch(tables, activations, repetitions, coordinators, inhibitors, tail, count, totals, rows, traces, threads):
    """:func:`play_rows` for every row, on ``threads`` threads when the batch is large enough."""
    batch = activations.shape[0]
    if threads > 1 and batch * count >= PARALLEL_STEPS:
        _play_parallel(tables, activations, repetitions, coordinators, inhibitors, tail, count, totals, rows, traces,
                       _interleaved(batch, threads), threads)
    else:
        play_rows(tables, activations, repetitions, coordinators, inhibitors, tail, count, totals, rows, traces,
                  np.arange(batch), 0, batch)


def evaluate(robot, genomes, count=FITNESS_ACTIVATIONS, trace=None):
    """Each chromosome's forward movement (subunits) over ``count`` activations from the start posture.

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
        play_batch(kernel_tables(robot), genomes.activations, genomes.repetitions, genomes.coordinators,
                   genomes.inhibitors, genomes.tail_length, count, totals, rows, traces, numba.get_num_threads())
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
