"""The leg-state model compiled with numba: many activation sequences at once, on every core.

It runs the rules of :mod:`sim.rules` compiled as they are (the scalar reference :mod:`sim.model` runs the same
functions), so the tests check it equals the reference exactly, on random sequences, chromosomes and robots.
A sequence arrives as genes: 12-bit words, each played ``repetitions`` times, a tail of ``tail`` genes once and
the rest cyclically. The kernel plays them on the robot compiled to leg-position automata and a balance table
(:mod:`sim.legs`), runs rows in parallel, and skips what repeats exactly (the model is deterministic, and the
body's motion in a step depends only on the legs' state and, for where it lands, on the heading):

* once the legs' state and the heading at a gene boundary of a cycle pass equal those at that boundary of the
  previous pass, the rest of the pass and every remaining whole pass are added without simulating them;
* once an activation leaves the state unchanged without turning the body, so are its remaining repetitions;
* a gene played from a state and heading it was played from before in the same call is replayed from a memo.
"""

import os

import numba
import numpy as np

from . import rules
from .legs import COM_X, COM_Y, MARGIN, PENALTY, PROFILE, TIPPED, TOLERANCE, WEIGHT, compile_robot, supported
from .rules import HEADING_UNITS, PAPER

__all__ = ["PARALLEL_STEPS", "kernel_tables", "play_batch", "play_rows", "play_words"]

if "NUMBA_THREADING_LAYER" not in os.environ:
    # OpenMP where it loads: a run makes thousands of short parallel calls, and waking numba's own workqueue
    # pool costs about 165 us a call on a 2-core machine against OpenMP's 10 (its workers spin briefly).
    numba.config.THREADING_LAYER = "default"
    numba.config.THREADING_LAYER_PRIORITY = ["omp", "workqueue", "tbb"]

# The rules, compiled as they are, inlined into the kernel's loop (no call, no reference counting).
_contact = numba.njit(cache=True, inline="always")(rules.contact)
_credited = numba.njit(cache=True, inline="always")(rules.credited_movement)
_motion = numba.njit(cache=True, inline="always")(rules.body_motion)
_rotate = numba.njit(cache=True, inline="always")(rules.rotate)

#: Slots of play_rows' memo of gene plays (a generation's offspring make about 1,500 distinct plays), and the
#: fewest rows a call must play to keep one (allocating it costs more than a few rows gain from it).
_MEMO_BITS = 14
_MEMO_SLOTS = 1 << _MEMO_BITS
_MEMO_ROWS = 16
#: Fibonacci hashing's multiplier (2**64 / golden ratio, as a wrapping int64).
_MIX = np.int64(-7046029254386353131)
#: Bits of a heading kept in a memo key: headings are equal for the model modulo a revolution.
_HEADING_BITS = HEADING_UNITS.bit_length() - 1


@numba.njit(cache=True)
def _bits(largest):
    """Bits that hold 0..largest."""
    bits = 0
    while largest >> bits:
        bits += 1
    return bits


#: id(robot) -> (robot, its kernel tables): by identity, because hashing a robot (every leg's every field) on
#: each of the thousands of calls in a run costs more than some evaluations.
_TABLES = {}


def kernel_tables(robot):
    """The robot as the kernel's tuple of arrays (:class:`sim.legs.Legs`' fields, in order)."""
    from dataclasses import fields

    entry = _TABLES.get(id(robot))
    if entry is None or entry[0] is not robot:
        if len(_TABLES) >= 64:
            _TABLES.clear()
        legs = compile_robot(robot)
        entry = _TABLES[id(robot)] = (robot, tuple(getattr(legs, f.name) for f in fields(legs)))
    return entry[1]


@numba.njit(cache=True)
def play_rows(tables, words, repetitions, tail, count, totals, ends, rows, traces, order, first, last):
    """Into ``totals[b]``, for each row ``b`` of ``order[first:last]``, the distance (subunits, along the initial
    heading) of the genes ``words[b]`` x ``repetitions[b]`` over ``count`` activations; into ``ends[b]`` (when
    ``ends`` has rows) the lateral drift and the heading turned; into ``traces[rows[b]]`` where ``rows[b] >= 0``
    each activation's movement along the initial heading.

    One function, the rules inlined: numba counts references to each array handed to a function, atomically,
    and that cost more than the steps themselves (and, on arrays shared between threads, kept the second core
    waiting on the first).
    """
    (up, up_next, up_start, back, back_next, back_moved, back_start, foot_x, foot_y, body, support, base,
     stride) = tables
    genes = words.shape[1]
    cycle = genes - tail
    # The leg numbers (sim.legs): u vertical, h horizontal; as one row of 12 where the state is compared.
    u = np.empty(6, dtype=np.int64)
    h = np.empty(6, dtype=np.int64)
    ups = np.empty(6, dtype=np.int64)
    feet_x = np.empty(6, dtype=np.int64)
    delta = np.empty(6, dtype=np.int64)
    loads = np.empty(6, dtype=np.float64)
    before = np.empty(12, dtype=np.int64)
    # The state (and heading) at each gene boundary of this pass and of the previous whole pass, and the
    # movement so far within the pass (double-buffered: pass n writes row n % 2 and reads the other).
    marks = np.empty((2, max(cycle, 1), 13), dtype=np.int64)
    sums = np.empty((2, max(cycle, 1), 2), dtype=np.int64)
    start = np.empty(13, dtype=np.int64)
    tolerance, penalty, weight = body[TOLERANCE], body[PENALTY], body[WEIGHT]
    profile, tipped = body[PROFILE], body[TIPPED]
    halves = 1 if profile == PAPER else 2
    table = support.shape[0] > 0
    report = ends.shape[0] > 0
    # Memo of gene plays, (state, heading, word, repetitions) -> (state after, movement, turn): offspring of one
    # generation share most of their genes and pass through the same states, so most plays repeat one made
    # before. A key is two int64: legs 0-2's numbers with the heading, and legs 3-5's with the word and the
    # repetitions (where they fit: the leg numbers take few bits); the state after is packed alike.
    up_bits = _bits(up.shape[1] - 1)
    back_bits = _bits(back.shape[1] - 1)
    memo = (3 * (up_bits + back_bits) + _HEADING_BITS <= 62 and 3 * (up_bits + back_bits) + 12 + 8 <= 62
            and last - first >= _MEMO_ROWS)
    slots = _MEMO_SLOTS if memo else 1
    low_keys, high_keys = np.zeros(slots, dtype=np.int64), np.full(slots, -1, dtype=np.int64)
    low_ends, high_ends = np.empty(slots, np.int64), np.empty(slots, np.int64)
    gains_x, gains_y, gains_turn = np.empty(slots, np.int64), np.empty(slots, np.int64), np.empty(slots, np.int64)
    heading_mask = (np.int64(1) << _HEADING_BITS) - 1
    for c in range(first, last):
        b = order[c]
        row = rows[b]
        record = row >= 0 and count > 0
        period = 0
        for g in range(tail, genes):
            period += max(repetitions[b, g], 0)
        for i in range(6):
            u[i] = up_start[i]
            h[i] = back_start[i]
        x = y = heading = 0
        moved_x = moved_y = previous_x = previous_y = 0
        t = start_t = passes = current = 0
        known = in_pass = False
        g = 0
        while t < count:
            if g == genes:                                  # a pass ends where it wrapped
                passes += 1
                in_pass = False
                known = t == start_t + period
                previous_x, previous_y = moved_x, moved_y
                g = tail
            if g >= tail:
                if period == 0:
                    break
                j = g - tail
                if not in_pass:
                    in_pass = True
                    start_t = t
                    moved_x = moved_y = 0
                    current = passes % 2
                    for i in range(6):
                        start[i] = u[i]
                        start[6 + i] = h[i]
                    start[12] = heading
                if known and not record and start_t + period <= count:
                    same = (heading - marks[1 - current, j, 12]) & heading_mask == 0
                    for i in range(6):
                        same &= u[i] == marks[1 - current, j, i] and h[i] == marks[1 - current, j, 6 + i]
                    if same:
                        # From an equal state and heading the rest of the pass repeats the previous pass's rest,
                        # and ends as the previous pass ended: as this one began (the heading a whole number of
                        # revolutions on). So every later pass repeats this one.
                        rest_x = previous_x - sums[1 - current, j, 0]
                        rest_y = previous_y - sums[1 - current, j, 1]
                        turned = heading - marks[1 - current, j, 12]
                        t = start_t + period
                        for i in range(6):
                            u[i] = start[i]
                            h[i] = start[6 + i]
                        whole = (count - t) // period
                        # x and y hold the pass so far; add its rest and the whole passes after it.
                        x += rest_x + whole * (moved_x + rest_x)
                        y += rest_y + whole * (moved_y + rest_y)
                        heading = start[12] + (whole + 1) * turned
                        t += whole * period
                        moved_x = moved_y = 0
                        passes += 1
                        known = in_pass = False     # what is left is less than a pass: simulated
                        g = tail
                        continue
                for i in range(6):
                    marks[current, j, i] = u[i]
                    marks[current, j, 6 + i] = h[i]
                marks[current, j, 12] = heading
                sums[current, j, 0] = moved_x
                sums[current, j, 1] = moved_y
            word = words[b, g] & 0xFFF
            left = max(min(repetitions[b, g], count - t), 0)     # as range(): a negative count plays nothing
            gained_x = gained_y = 0
            start_heading = heading
            store = False
            key_low = key_high = slot = 0
            if memo and not record and 0 < left < 256:
                key_low = heading & heading_mask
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
                    gained_x, gained_y = gains_x[slot], gains_y[slot]
                    heading += gains_turn[slot]
                    t += left
                    left = 0
                else:
                    store = True
            while left:
                for i in range(6):
                    before[i] = u[i]
                    before[6 + i] = h[i]
                step_x = step_y = 0
                step_heading = heading
                for half in range(halves):
                    # sim.model._half_step: 1) vertical moves; 2) the legs on the ground and their balance, the
                    # feet where they stand before 3) the horizontal moves; 4-6) the body's movement.
                    for i in range(6):
                        k = up_next[i, u[i], (word >> (11 - 2 * i)) & 1, half]
                        u[i] = k
                        ups[i] = up[i, k]
                    mask, below = _contact(ups, tolerance)
                    for i in range(6):
                        feet_x[i] = foot_x[i] - back[i, h[i]]
                    balanced = False
                    for attempt in range(2):
                        if attempt == 1:
                            # A body that cannot stand on its lowest feet tips onto every foot below the belly.
                            if balanced or profile == PAPER or below == mask:
                                break
                            mask = below
                        legs = 0
                        for i in range(6):
                            legs += (mask >> i) & 1
                        if legs < 3:
                            balanced = False
                        elif table:
                            s = base[mask]
                            for i in range(6):
                                s += h[i] * stride[mask, i]
                            balanced = support[s] != 0
                        else:
                            balanced = supported(feet_x, foot_y, mask, body[COM_X], body[COM_Y], body[MARGIN])
                    for i in range(6):
                        bit = (word >> (10 - 2 * i)) & 1
                        delta[i] = back_moved[i, h[i], bit, half]
                        h[i] = back_next[i, h[i], bit, half]
                    if profile == PAPER:
                        step_x += _credited(delta, mask, balanced, penalty, weight)
                    else:
                        forward, lateral, turn = _motion(feet_x, foot_y, delta, mask, balanced, body[COM_X],
                                                         body[COM_Y], tipped, loads)
                        dx, dy = _rotate(forward, lateral, heading)
                        step_x += dx
                        step_y += dy
                        heading += turn
                # Once a step leaves the state as it found it (every leg at a limit or at rest) and the body
                # facing as it did, the remaining repetitions repeat that step exactly: added without simulating.
                same = heading == step_heading
                for i in range(6):
                    same &= u[i] == before[i] and h[i] == before[6 + i]
                runs = left if same else 1
                if record:
                    traces[row, t:t + runs] = step_x
                gained_x += runs * step_x
                gained_y += runs * step_y
                t += runs
                left -= runs
            if store:
                end_low = end_high = 0
                for i in range(3):
                    end_low = (((end_low << up_bits) | u[i]) << back_bits) | h[i]
                    end_high = (((end_high << up_bits) | u[3 + i]) << back_bits) | h[3 + i]
                low_keys[slot], high_keys[slot] = key_low, key_high
                low_ends[slot], high_ends[slot] = end_low, end_high
                gains_x[slot], gains_y[slot], gains_turn[slot] = gained_x, gained_y, heading - start_heading
            if g >= tail:
                moved_x += gained_x
                moved_y += gained_y
            x += gained_x
            y += gained_y
            g += 1
        totals[b] = x
        if report:
            ends[b, 0] = y
            ends[b, 1] = heading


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
def _play_parallel(tables, words, repetitions, tail, count, totals, ends, rows, traces, order, threads):
    share = (words.shape[0] + threads - 1) // threads
    for thread in numba.prange(threads):
        play_rows(tables, words, repetitions, tail, count, totals, ends, rows, traces, order,
                  min(thread * share, words.shape[0]), min((thread + 1) * share, words.shape[0]))


#: Below this many activation steps a batch runs on one core: waking threads would cost more than it saves.
PARALLEL_STEPS = 20000


@numba.njit(cache=True)
def play_batch(tables, words, repetitions, tail, count, totals, ends, rows, traces, threads):
    """:func:`play_rows` for every row, on ``threads`` threads when the batch is large enough."""
    batch = words.shape[0]
    if threads > 1 and batch * count >= PARALLEL_STEPS:
        _play_parallel(tables, words, repetitions, tail, count, totals, ends, rows, traces,
                       _interleaved(batch, threads), threads)
    else:
        play_rows(tables, words, repetitions, tail, count, totals, ends, rows, traces, np.arange(batch), 0, batch)


def play_words(robot, words, repetitions, tail, count):
    """The (B, 3) distance, lateral drift (subunits) and heading turned (:data:`~sim.rules.HEADING_UNITS`) of
    each row of genes ``words`` x ``repetitions`` (tail genes first) over ``count`` activations."""
    words = np.ascontiguousarray(words, dtype=np.int64)
    repetitions = np.ascontiguousarray(repetitions, dtype=np.int64)
    batch = words.shape[0]
    totals = np.zeros(batch, dtype=np.int64)
    ends = np.zeros((batch, 2), dtype=np.int64)
    if batch:
        play_batch(kernel_tables(robot), words, repetitions, tail, count, totals, ends,
                   np.full(batch, -1, dtype=np.int64), np.zeros((1, 0), dtype=np.int64), numba.get_num_threads())
    return np.column_stack([totals, ends])
