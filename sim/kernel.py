"""The leg-state model compiled with numba: many activation sequences at once, on every core.

It runs the rules of :mod:`sim.rules` compiled as they are (the scalar reference :mod:`sim.model` runs the same
functions), so the tests check it equals the reference exactly, on random sequences, chromosomes and robots.
A sequence arrives as genes: 12-bit words, each played ``repetitions`` times, a tail of ``tail`` genes once and
the rest cyclically. The kernel plays them on the robot compiled to leg-position automata and a balance table
(:mod:`sim.legs`), runs rows in parallel, and skips what repeats exactly (the model is deterministic, and the
body's motion in a step depends only on the legs' state and, for where it lands, on the heading):

* once the legs' state and the heading at a gene boundary of a cycle pass equal those at that boundary of the
  previous pass, the rest of the pass and every remaining whole pass are added without simulating them; with
  the same state facing another way, the previous pass's plays from there are replayed, turned;
* once an activation leaves the state unchanged without turning the body, so are its remaining repetitions;
* a step, or a gene play that turns the body in its first step at most, made from a state it was made from
  before (in this call, or in any call given the same memo) is taken from a memo, in the body frame.
"""

import os

import numba
import numpy as np

from . import rules
from .legs import (
    BELLY_FRONT,
    BELLY_HALF_Y,
    BELLY_REAR,
    COM_X,
    COM_Y,
    HOLDS,
    INSIDE,
    PENALTY,
    PROFILE,
    TIPPED,
    TOLERANCE,
    WEIGHT,
    compile_robot,
    verdict,
)
from .rules import HEADING_UNITS, PAPER, POSITION_BITS

__all__ = ["MEMO_TYPE", "PARALLEL_STEPS", "RUN_MEMO_BITS", "TABLES_TYPE", "call_memo", "int_array", "kernel_tables",
           "new_memo", "play_batch", "play_rows", "play_words"]

if "NUMBA_THREADING_LAYER" not in os.environ:
    # OpenMP where it loads: a run makes thousands of short parallel calls, and waking numba's own workqueue
    # pool costs about 165 us a call on a 2-core machine against OpenMP's 10 (its workers spin briefly).
    numba.config.THREADING_LAYER = "default"
    numba.config.THREADING_LAYER_PRIORITY = ["omp", "workqueue", "tbb"]

# The rules, compiled as they are. Those that take arrays are inlined into the kernel's loop (no call, no
# reference counting); the scalar ones are plain calls, which LLVM inlines as it sees fit: numba's own
# inlining of a dozen call sites more tripled the kernels' compile time.
_contact = numba.njit(cache=True, inline="always")(rules.contact)
_credited = numba.njit(cache=True, inline="always")(rules.credited_movement)
_motion = numba.njit(cache=True, inline="always")(rules.body_motion)
_rocking = numba.njit(cache=True, inline="always")(rules.rocking_support)
_rocked = numba.njit(cache=True)(rules.rocked_motion)
_landing = numba.njit(cache=True, inline="always")(rules.landing_point)
_step_motion = numba.njit(cache=True)(rules.step_motion)
_displacement = numba.njit(cache=True)(rules.displacement)
_trig = numba.njit(cache=True)(rules.trig)
_subunits = numba.njit(cache=True)(rules.subunits)

# The kernel's argument types, declared so that each entry point compiles once. Called from compiled code, a
# function is compiled anew for every constant it is handed (numba types a literal 100 apart from an int64)
# and for a prange index (uint64): play_rows was compiled seven times in one run, two thirds of a cold start.
_INT = numba.types.int64


def int_array(ndim):
    """The numba type of a C-contiguous int64 array of ``ndim`` dimensions (for declared signatures)."""
    return numba.types.Array(_INT, ndim, "C")


_ints = int_array


#: :func:`kernel_tables`' tuple: :class:`sim.legs.Legs`' fields in order (``support`` holds int8 verdicts);
#: a test checks it is the type of every robot's tables.
TABLES_TYPE = numba.types.Tuple((_ints(2), _ints(4), _ints(1), _ints(2), _ints(4), _ints(4), _ints(1), _ints(1),
                                 _ints(1), _ints(1), numba.types.Array(numba.types.int8, 1, "C"), _ints(1),
                                 _ints(2)))
#: :func:`new_memo`'s pair: steps and gene plays, (lanes, slots, entry).
MEMO_TYPE = numba.types.UniTuple(_ints(3), 2)
_PLAY_ROWS = numba.void(TABLES_TYPE, MEMO_TYPE, _INT, _ints(2), _ints(2), _INT, _INT, _ints(1), _ints(2), _ints(1),
                        _ints(2), _ints(1), _INT, _INT)
_PLAY_BATCH = numba.void(TABLES_TYPE, MEMO_TYPE, _ints(2), _ints(2), _INT, _INT, _ints(1), _ints(2), _ints(1),
                         _ints(2), _INT)
_PLAY_PARALLEL = numba.void(TABLES_TYPE, MEMO_TYPE, _ints(2), _ints(2), _INT, _INT, _ints(1), _ints(2), _ints(1),
                            _ints(2), _ints(1), _INT)

#: Slots of a run's memos (:func:`new_memo`): a generation's offspring make a few thousand distinct plays, and
#: a memo kept over a run keeps the plays of every generation before; an entry is one cache line.
RUN_MEMO_BITS = 15
#: Slots per row played, for a memo made for one call (a memo much larger than its plays costs more to
#: allocate than it saves), and their most.
_MEMO_SLOTS_PER_ROW = 256
_CALL_MEMO_BITS = 14
#: A memo entry: key (two words), state after (two), and the body-frame motion: forward, left, turn for a step;
#: for a gene play, its first step's forward, left and turn, then the rest's forward and left.
_STEP_ENTRY, _GENE_ENTRY = 7, 9
#: Fibonacci hashing's multiplier (2**64 / golden ratio, as a wrapping int64).
_MIX = np.int64(-7046029254386353131)
#: Headings equal modulo a revolution face the same way (sim.rules.trig reads the heading's low bits).
_REVOLUTION = HEADING_UNITS - 1


@numba.njit(cache=True)
def _bits(largest):
    """Bits that hold 0..largest."""
    bits = 0
    while largest >> bits:
        bits += 1
    return bits


@numba.njit(cache=True)
def _pack(u, h, first, up_bits, back_bits):
    """Legs ``first`` to ``first + 2``'s numbers as one integer (half of a memo key or of a state after)."""
    key = 0
    for i in range(first, first + 3):
        key = (((key << up_bits) | u[i]) << back_bits) | h[i]
    return key


@numba.njit(cache=True)
def _unpack(key, u, h, first, up_bits, back_bits):
    """:func:`_pack` undone, into ``u`` and ``h``."""
    for i in range(first + 2, first - 1, -1):
        h[i] = key & ((1 << back_bits) - 1)
        key >>= back_bits
        u[i] = key & ((1 << up_bits) - 1)
        key >>= up_bits


@numba.njit(cache=True)
def new_memo(lanes, bits):
    """Memos of steps and of gene plays for :func:`play_rows`: ``lanes`` of them (one per thread, so
    no two threads write one), of ``2**bits`` slots each. They hold exact results of the model on one robot's
    tables, so a caller may keep them over many calls with those tables (the CGA keeps them over a run): they
    change how fast, never what, play_rows computes."""
    steps = np.zeros((lanes, 1 << bits, _STEP_ENTRY), dtype=np.int64)
    genes = np.zeros((lanes, 1 << bits, _GENE_ENTRY), dtype=np.int64)
    steps[:, :, 1] = -1                     # no key: packed keys are never negative
    genes[:, :, 1] = -1
    return steps, genes


def call_memo(rows, lanes=1):
    """A memo sized for one call that plays ``rows`` rows."""
    return new_memo(lanes, max(min(_bits(rows * _MEMO_SLOTS_PER_ROW - 1), _CALL_MEMO_BITS), 1))


@numba.njit(cache=True)
def _slot(low, high, bits):
    return ((((low * _MIX) ^ high) * _MIX) >> (64 - bits)) & ((1 << bits) - 1)


#: id(robot) -> (robot, its kernel tables): by identity, because hashing a robot (every leg's every field) on
#: each of the thousands of calls in a run costs more than some evaluations.
_TABLES = {}


def kernel_tables(robot, balance_table=True):
    """The robot as the kernel's tuple of arrays (:class:`sim.legs.Legs`' fields, in order).

    ``balance_table=False`` leaves out the balance table (the kernel then decides balance case by case): for a
    robot played only a few times, such as a calibration's candidates, building the table costs 20-50 times
    what playing a few dozen walks does."""
    from dataclasses import fields

    entry = _TABLES.get((id(robot), balance_table))
    if entry is None or entry[0] is not robot:
        if len(_TABLES) >= 64:
            _TABLES.clear()
        legs = compile_robot(robot, None if balance_table else 0)
        entry = _TABLES[id(robot), balance_table] = (robot, tuple(getattr(legs, f.name) for f in fields(legs)))
    return entry[1]


@numba.njit(_PLAY_ROWS, cache=True)
def play_rows(tables, memo, lane, words, repetitions, tail, count, totals, ends, rows, traces, order, first, last):
    """With lane ``lane`` of ``memo`` (:func:`new_memo`), into ``totals[b]``, for each row ``b`` of
    ``order[first:last]``, the distance (subunits, along the initial heading) of the genes ``words[b]`` x
    ``repetitions[b]`` over ``count`` activations; into ``ends[b]`` (when ``ends`` has rows) the lateral drift
    and the heading turned; into ``traces[rows[b]]`` where ``rows[b] >= 0`` each activation's movement along
    the initial heading.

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
    # The state (and heading) at each gene boundary of this pass and of the previous whole pass, and the
    # world displacement so far within the pass (double-buffered: pass n writes row n % 2 and reads the other).
    marks = np.empty((2, max(cycle, 1), 13), dtype=np.int64)
    sums = np.empty((2, max(cycle, 1), 2), dtype=np.int64)
    start = np.empty(13, dtype=np.int64)
    # Each pass's plays in the body frame, in order (forward, left, turn after, activations), and where each
    # gene boundary falls among them: a pass that comes back to the legs' state of a boundary of the pass before,
    # facing another way, repeats that pass's plays from there, turned; they are replayed, not simulated.
    longest = 0
    for c in range(first, last):
        period = 0
        for g in range(tail, genes):
            period += max(repetitions[order[c], g], 0)
        if period <= count:
            longest = max(longest, period)
    plays = np.empty((2, longest + 1, 4), dtype=np.int64)
    play_count = np.zeros(2, dtype=np.int64)
    play_marks = np.empty((2, max(cycle, 1)), dtype=np.int64)
    tolerance, penalty, weight = body[TOLERANCE], body[PENALTY], body[WEIGHT]
    profile, tipped = body[PROFILE], body[TIPPED]
    halves = 1 if profile == PAPER else 2
    table = support.shape[0] > 0
    report = ends.shape[0] > 0
    # Two memos, both in the body frame, so a play found in one moves the body wherever it faces:
    # * steps, (state, word) -> (state after, forward, left, turn): the expensive part of the model, and
    #   offspring of one generation pass through the same states with the same words;
    # * gene plays, (state, word, repetitions) -> (state after, first step's forward, left and turn, the rest's
    #   forward and left), of plays whose later steps do not turn the body: those all face one heading, so
    #   their world displacements add up to that of their sum (sim.rules.displacement is linear).
    # A key is two int64: legs 0-2's numbers, and legs 3-5's with the word and the repetitions (where they
    # fit: the leg numbers take few bits); the state after is packed alike.
    up_bits = _bits(up.shape[1] - 1)
    back_bits = _bits(back.shape[1] - 1)
    memoise = 3 * (up_bits + back_bits) + 12 + 8 <= 62
    steps, plays_memo = memo[0][lane], memo[1][lane]
    memo_bits = _bits(steps.shape[0] - 1)
    one = 1 << POSITION_BITS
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
        # The pose: world positions (sim.rules.POSITION_BITS) and the heading, with its cos and sin.
        x = y = heading = 0
        cos, sin = one, 0
        moved_x = moved_y = previous_x = previous_y = 0
        t = start_t = passes = current = 0
        known = in_pass = False
        keep = not record and period <= count
        n = 0
        g = 0
        while t < count:
            if g == genes:                                  # a pass ends where it wrapped
                play_count[current] = n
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
                    n = 0
                    for i in range(6):
                        start[i] = u[i]
                        start[6 + i] = h[i]
                    start[12] = heading
                play_marks[current, j] = n
                if known and keep and start_t + period <= count:
                    same = True
                    for i in range(6):
                        same &= u[i] == marks[1 - current, j, i] and h[i] == marks[1 - current, j, 6 + i]
                    if same and (heading - marks[1 - current, j, 12]) & _REVOLUTION != 0:
                        # The same state facing another way: from here the plays since this boundary of the
                        # previous pass repeat, each turned by where the body faces; replayed whole.
                        previous = 1 - current
                        while t + period <= count:
                            for k in range(play_marks[previous, j], play_count[previous] + play_marks[current, j]):
                                p, e = previous, k
                                if k >= play_count[previous]:
                                    p, e = current, k - play_count[previous]
                                dx, dy = _displacement(plays[p, e, 0], plays[p, e, 1], cos, sin)
                                x += dx
                                y += dy
                                if plays[p, e, 2] != 0:
                                    heading += plays[p, e, 2]
                                    cos, sin = _trig(heading)
                            t += period
                        # What is left is less than a pass: simulated, with no more shortcuts.
                        known = keep = False
                    elif same:
                        # From an equal state and heading the rest of the pass repeats the previous pass's rest,
                        # and ends as the previous pass ended: as this one began (the heading a whole number of
                        # revolutions on). So every later pass repeats this one, in the world too.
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
                        cos, sin = _trig(heading)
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
            store = False
            gene_key_low = gene_key_high = gene_slot = 0
            if memoise and not record and 0 < left < 256:
                gene_key_low = _pack(u, h, 0, up_bits, back_bits)
                gene_key_high = (((_pack(u, h, 3, up_bits, back_bits) << 12) | word) << 8) | left
                gene_slot = _slot(gene_key_low, gene_key_high, memo_bits)
                entry = plays_memo[gene_slot]
                if entry[1] == gene_key_high and entry[0] == gene_key_low:
                    _unpack(entry[2], u, h, 0, up_bits, back_bits)
                    _unpack(entry[3], u, h, 3, up_bits, back_bits)
                    gained_x, gained_y = _displacement(entry[4], entry[5], cos, sin)
                    if keep and g >= tail:
                        plays[current, n, 0], plays[current, n, 1] = entry[4], entry[5]
                        plays[current, n, 2], plays[current, n, 3] = entry[6], 1
                        n += 1
                    if entry[6] != 0:
                        heading += entry[6]
                        cos, sin = _trig(heading)
                    dx, dy = _displacement(entry[7], entry[8], cos, sin)
                    gained_x += dx
                    gained_y += dy
                    if keep and g >= tail and left > 1:
                        plays[current, n, 0], plays[current, n, 1] = entry[7], entry[8]
                        plays[current, n, 2], plays[current, n, 3] = 0, left - 1
                        n += 1
                    t += left
                    left = 0
                else:
                    store = True
            # A gene play's first step may turn the body (a tripod's swap does), its later steps must not for
            # the play to be kept: they are then added facing one heading, at once.
            first_forward = first_left = first_turn = rest_forward = rest_left = 0
            first = True
            while left:
                key_low = key_high = slot = 0
                found = False
                if memoise:
                    key_low = _pack(u, h, 0, up_bits, back_bits)
                    key_high = (_pack(u, h, 3, up_bits, back_bits) << 12) | word
                    slot = _slot(key_low, key_high, memo_bits)
                    found = steps[slot, 1] == key_high and steps[slot, 0] == key_low
                if found:
                    end_low, end_high = steps[slot, 2], steps[slot, 3]
                    _unpack(end_low, u, h, 0, up_bits, back_bits)
                    _unpack(end_high, u, h, 3, up_bits, back_bits)
                    forward, lateral, turn = steps[slot, 4], steps[slot, 5], steps[slot, 6]
                    unchanged = end_low == key_low and end_high == key_high >> 12
                else:
                    unchanged = True
                    forward = lateral = turn = forward_0 = lateral_0 = turn_0 = 0
                    for half in range(halves):
                        # sim.model._half_step: 1) vertical moves; 2) the legs on the ground and their balance,
                        # the feet where they stand before 3) the horizontal moves; 4-6) the body's motion.
                        for i in range(6):
                            k = up_next[i, u[i], (word >> (11 - 2 * i)) & 1, half]
                            unchanged &= k == u[i]
                            u[i] = k
                            ups[i] = up[i, k]
                        mask, below = _contact(ups, tolerance)
                        for i in range(6):
                            feet_x[i] = foot_x[i] - back[i, h[i]]
                        balanced = False
                        held = 0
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
                                held = 0
                            elif table:
                                s = base[mask]
                                for i in range(6):
                                    s += h[i] * stride[mask, i]
                                held = support[s]
                            else:
                                held = verdict(feet_x, foot_y, mask, body)
                            balanced = held == HOLDS
                        for i in range(6):
                            bit = (word >> (10 - 2 * i)) & 1
                            delta[i] = back_moved[i, h[i], bit, half]
                            k = back_next[i, h[i], bit, half]
                            unchanged &= k == h[i]
                            h[i] = k
                        if profile == PAPER:
                            forward = _credited(delta, mask, balanced, penalty, weight)
                            continue
                        edge_a = edge_b = landing = -1
                        if held == INSIDE:
                            # Inside the support but nearer than the margin to its weakest edge: it rocks over it.
                            edge_a, edge_b, landing = _rocking(feet_x, foot_y, ups, mask, body[COM_X], body[COM_Y],
                                                               body[BELLY_FRONT], body[BELLY_REAR],
                                                               body[BELLY_HALF_Y])
                        if edge_a >= 0:
                            x_m, y_m, d_m = _landing(landing, feet_x, foot_y, delta, body[BELLY_FRONT],
                                                     body[BELLY_REAR], body[BELLY_HALF_Y])
                            forward_1, lateral_1, turn_1 = _rocked(feet_x[edge_a], foot_y[edge_a], delta[edge_a],
                                                                   feet_x[edge_b], foot_y[edge_b], delta[edge_b],
                                                                   x_m, y_m, d_m)
                        else:
                            # One call site: numba inlines the rule wherever it is called.
                            forward_1, lateral_1, turn_1 = _motion(feet_x, foot_y, delta, mask, balanced,
                                                                   body[COM_X], body[COM_Y], tipped, loads)
                        if half == 0:
                            forward_0, lateral_0, turn_0 = forward_1, lateral_1, turn_1
                        else:
                            cos_0, sin_0 = _trig(turn_0)
                            forward, lateral, turn = _step_motion(forward_0, lateral_0, turn_0, forward_1,
                                                                  lateral_1, turn_1, cos_0, sin_0)
                    if memoise:
                        steps[slot, 0], steps[slot, 1] = key_low, key_high
                        steps[slot, 2] = _pack(u, h, 0, up_bits, back_bits)
                        steps[slot, 3] = _pack(u, h, 3, up_bits, back_bits)
                        steps[slot, 4], steps[slot, 5], steps[slot, 6] = forward, lateral, turn
                # Once a step leaves the state as it found it (every leg at a limit or at rest) and the body
                # facing as it did, the remaining repetitions repeat that step exactly: added without simulating.
                runs = left if unchanged and turn == 0 else 1
                dx, dy = _displacement(forward, lateral, cos, sin)
                if record:
                    for r in range(runs):
                        before = _subunits(x + gained_x)
                        gained_x += dx
                        gained_y += dy
                        traces[row, t + r] = _subunits(x + gained_x) - before
                else:
                    gained_x += runs * dx
                    gained_y += runs * dy
                if first:
                    first_forward, first_left, first_turn = forward, lateral, turn
                    rest_forward, rest_left = (runs - 1) * forward, (runs - 1) * lateral   # runs > 1: no turn
                    first = False
                else:
                    store &= turn == 0
                    rest_forward += runs * forward
                    rest_left += runs * lateral
                if keep and g >= tail:
                    plays[current, n, 0], plays[current, n, 1] = runs * forward, runs * lateral
                    plays[current, n, 2], plays[current, n, 3] = turn, runs
                    n += 1
                if turn != 0:
                    heading += turn
                    cos, sin = _trig(heading)
                t += runs
                left -= runs
            if store:
                entry = plays_memo[gene_slot]
                entry[0], entry[1] = gene_key_low, gene_key_high
                entry[2] = _pack(u, h, 0, up_bits, back_bits)
                entry[3] = _pack(u, h, 3, up_bits, back_bits)
                entry[4], entry[5], entry[6] = first_forward, first_left, first_turn
                entry[7], entry[8] = rest_forward, rest_left
            if g >= tail:
                moved_x += gained_x
                moved_y += gained_y
            x += gained_x
            y += gained_y
            g += 1
        totals[b] = _subunits(x)
        if report:
            ends[b, 0] = _subunits(y)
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


@numba.njit(_PLAY_PARALLEL, cache=True, parallel=True)
def _play_parallel(tables, memo, words, repetitions, tail, count, totals, ends, rows, traces, order, threads):
    share = (words.shape[0] + threads - 1) // threads
    for thread in numba.prange(threads):
        play_rows(tables, memo, thread, words, repetitions, tail, count, totals, ends, rows, traces, order,
                  min(thread * share, words.shape[0]), min((thread + 1) * share, words.shape[0]))


#: Below this many activation steps a batch runs on one core: waking threads would cost more than it saves.
PARALLEL_STEPS = 20000


@numba.njit(_PLAY_BATCH, cache=True)
def play_batch(tables, memo, words, repetitions, tail, count, totals, ends, rows, traces, threads):
    """:func:`play_rows` for every row, on ``threads`` threads (at most the memo's lanes) when the batch is
    large enough; thread k uses lane k."""
    batch = words.shape[0]
    threads = min(threads, memo[0].shape[0])
    if threads > 1 and batch * count >= PARALLEL_STEPS:
        _play_parallel(tables, memo, words, repetitions, tail, count, totals, ends, rows, traces,
                       _interleaved(batch, threads), threads)
    else:
        play_rows(tables, memo, 0, words, repetitions, tail, count, totals, ends, rows, traces, np.arange(batch), 0,
                  batch)


def play_words(robot, words, repetitions, tail, count, balance_table=True):
    """The (B, 3) distance, lateral drift (subunits) and heading turned (:data:`~sim.rules.HEADING_UNITS`) of
    each row of genes ``words`` x ``repetitions`` (tail genes first) over ``count`` activations
    (``balance_table``: see :func:`kernel_tables`)."""
    words = np.ascontiguousarray(words, dtype=np.int64)
    repetitions = np.ascontiguousarray(repetitions, dtype=np.int64)
    batch = words.shape[0]
    totals = np.zeros(batch, dtype=np.int64)
    ends = np.zeros((batch, 2), dtype=np.int64)
    if batch:
        threads = numba.get_num_threads()
        play_batch(kernel_tables(robot, balance_table), call_memo(batch, threads), words, repetitions, tail, count,
                   totals, ends, np.full(batch, -1, dtype=np.int64), np.zeros((1, 0), dtype=np.int64), threads)
    return np.column_stack([totals, ends])
