"""Fast batch fitness: the leg-state model of :mod:`sim.model`, compiled with numba, over many chromosomes.

A third implementation of one definition (after ``sim.model`` and ``sim.batch``); the tests check it agrees
with the scalar reference exactly, on random sequences, chromosomes and robots. It plays the genes directly
(no expanded arrays), runs chromosomes in parallel on every core, and skips what repeats exactly (the model is
deterministic, so from an equal state the same activations move the robot equally): once the state at a gene
boundary of a cycle pass equals the state at that boundary of the previous pass, the rest of the pass and every
remaining whole pass are added without simulating them, and once an activation leaves the state unchanged, so
are its remaining repetitions.
"""

import os
from functools import lru_cache

import numba
import numpy as np

from sim.model import FITNESS_ACTIVATIONS, PAIRS, SUBUNITS, half_rate

from .expansion import affect
from .population import Genomes

__all__ = ["evaluate", "evaluate_sequences", "robot_arrays"]

_LEG_FIELDS = ("foot_x", "foot_y", "max_up", "max_down", "max_back", "start_up", "start_back")
_RATES = ("rate_up", "rate_down", "rate_back", "rate_forward")
#: Then each rate's first half, then its second half (sim.model.half_rate): column _RATE_X + 4 * half.
(_FOOT_X, _FOOT_Y, _MAX_UP, _MAX_DOWN, _MAX_BACK, _START_UP, _START_BACK,
 _RATE_UP, _RATE_DOWN, _RATE_BACK, _RATE_FORWARD) = range(len(_LEG_FIELDS) + len(_RATES))
_COM_X, _COM_Y, _TOLERANCE, _PENALTY, _WEIGHT, _MARGIN = range(6)
#: SUBUNITS // n for n = 0..6 grounded legs (0 for none), so the kernel divides by table lookup.
_SHARE = np.array([0] + [SUBUNITS // n for n in range(1, 7)], dtype=np.int64)
#: For each set of grounded legs (bit i = leg i), the pairs among them (candidate edges), padded with -1.
_PAIRS = np.array(PAIRS, dtype=np.int64)
_PAIRS_OF = np.array([[k for k, (a, b) in enumerate(PAIRS) if mask >> a & 1 and mask >> b & 1]
                      + [-1] * sum(not (mask >> a & 1 and mask >> b & 1) for a, b in PAIRS)
                      for mask in range(64)], dtype=np.int64)

_affect = numba.njit(cache=True)(affect)

if "NUMBA_THREADING_LAYER" not in os.environ:
    # Numba's own thread pool: on a busy 2-core machine OpenMP's spinning workers cost several times more.
    numba.config.THREADING_LAYER = "workqueue"


@lru_cache(maxsize=64)
def robot_arrays(robot):
    """The robot as the kernel's two int64 arrays: legs (6, fields) and body (com x, com y, tolerance, ...)."""
    legs = np.array([[getattr(leg, f) for f in _LEG_FIELDS]
                     + [half_rate(getattr(leg, r), half) for half in (0, 1) for r in _RATES]
                     for leg in robot.legs], dtype=np.int64)
    body = np.array([robot.com_x, robot.com_y, robot.contact_tolerance, robot.balance_penalty,
                     robot.asymmetry_weight, robot.balance_margin], dtype=np.int64)
    return legs, body


@numba.njit(cache=True, inline="always")
def _supported(legs, body, feet_x, mask):
    """sim.model.support_contains_com: the CoM balance_margin inside a non-degenerate support polygon."""
    px, py, margin = body[_COM_X], body[_COM_Y], body[_MARGIN]
    collinear = True
    for slot in range(_PAIRS_OF.shape[1]):
        k = _PAIRS_OF[mask, slot]
        if k < 0:
            break
        a, b = _PAIRS[k, 0], _PAIRS[k, 1]
        ax, ay = feet_x[a], legs[a, _FOOT_Y]
        dx, dy = feet_x[b] - ax, legs[b, _FOOT_Y] - ay
        if dx == 0 and dy == 0:
            continue
        left = right = True
        for i in range(6):
            if (mask >> i) & 1:
                side = dx * (legs[i, _FOOT_Y] - ay) - dy * (feet_x[i] - ax)
                if side < 0:
                    left = False
                elif side > 0:
                    right = False
        if left and right:
            continue
        collinear = False
        if not (left or right):
            continue
        com = dx * (py - ay) - dy * (px - ax)
        if right:
            com = -com
        if com < 0 or com * com < margin * margin * (dx * dx + dy * dy):
            return False
    return not collinear


@numba.njit(cache=True, inline="always")
def _half_step(legs, body, word, half, up, back, grounded, feet_x):
    """Half an activation (sim.model._half_step); updates ``up`` and ``back`` in place, returns the movement."""
    low = np.int64(1) << 62
    for i in range(6):
        if (word >> (11 - 2 * i)) & 1:
            u = min(up[i] + legs[i, _RATE_UP + 4 * half], legs[i, _MAX_UP])
        else:
            u = max(up[i] - legs[i, _RATE_DOWN + 4 * half], legs[i, _MAX_DOWN])
        up[i] = u
        low = min(low, u)
    count = 0
    mask = 0
    for i in range(6):
        grounded[i] = low < 0 and up[i] < 0 and up[i] <= low + body[_TOLERANCE]
        count += grounded[i]
        mask |= grounded[i] << i
        feet_x[i] = legs[i, _FOOT_X] - back[i]
    balanced = count >= 3 and _supported(legs, body, feet_x, mask)
    pushed = right = left = right_count = left_count = 0
    for i in range(6):
        if (word >> (10 - 2 * i)) & 1:
            h = min(back[i] + legs[i, _RATE_BACK + 4 * half], legs[i, _MAX_BACK])
        else:
            h = max(back[i] - legs[i, _RATE_FORWARD + 4 * half], 0)
        if grounded[i]:
            pushed += h - back[i]
            if i % 2 == 0:
                right += h - back[i]
                right_count += 1
            else:
                left += h - back[i]
                left_count += 1
        back[i] = h
    movement = _SHARE[count] * pushed
    if not balanced:
        movement -= SUBUNITS // 2 * body[_PENALTY]
    if right_count and left_count:
        difference = _SHARE[right_count] * right - _SHARE[left_count] * left
        movement -= body[_WEIGHT] * abs(difference) // 2
    return movement


@numba.njit(cache=True, inline="always")
def _step(legs, body, word, up, back, grounded, feet_x):
    """One activation (sim.model.step): both halves; updates ``up`` and ``back`` in place."""
    return (_half_step(legs, body, word, 0, up, back, grounded, feet_x)
            + _half_step(legs, body, word, 1, up, back, grounded, feet_x))


@numba.njit(cache=True, inline="always")
def _gene(legs, body, word, repetitions, up, back, grounded, feet_x, before, t, count, trace, record):
    """Up to ``repetitions`` activations of ``word`` from step ``t`` (stopping at ``count``); returns the
    movement and the new ``t``. Once a step leaves the state as it found it (every leg at its limit or
    at rest), the remaining repetitions repeat that step exactly, so they are added without simulating."""
    moved = 0
    left = max(min(repetitions, count - t), 0)     # as range(): a negative count plays nothing
    while left:
        for i in range(6):
            before[i] = up[i]
            before[6 + i] = back[i]
        movement = _step(legs, body, word, up, back, grounded, feet_x)
        same = True
        for i in range(6):
            same &= up[i] == before[i] and back[i] == before[6 + i]
        runs = left if same else 1
        if record:
            trace[t:t + runs] = movement
        moved += runs * movement
        t += runs
        left -= runs
    return moved, t


@numba.njit(cache=True)
def _play(legs, body, activations, repetitions, coordinators, inhibitors, tail, count, trace):
    """Total movement of one chromosome over ``count`` activations; per-step movement into ``trace`` if sized."""
    record = trace.shape[0] == count and count > 0
    genes = activations.shape[0]
    words = np.empty(genes, dtype=np.int64)
    for k in range(genes):
        words[k] = _affect(activations[k], coordinators, inhibitors)
    up = legs[:, _START_UP].copy()
    back = legs[:, _START_BACK].copy()
    grounded = np.zeros(6, dtype=np.bool_)
    feet_x = np.empty(6, dtype=np.int64)
    before = np.empty(12, dtype=np.int64)
    total = 0
    t = 0
    for k in range(tail):
        if t == count:
            return total
        moved, t = _gene(legs, body, words[k], repetitions[k], up, back, grounded, feet_x, before, t, count, trace,
                         record)
        total += moved
    period = 0
    for k in range(tail, genes):
        period += repetitions[k]
    if period == 0:
        return total
    # The state at each gene boundary of this pass and of the previous whole pass, and the movement so far
    # within the pass (double-buffered: pass n writes row n % 2 and reads the other).
    cycle = genes - tail
    marks = np.empty((2, cycle, 12), dtype=np.int64)
    sums = np.empty((2, cycle), dtype=np.int64)
    start_up = np.empty(6, dtype=np.int64)
    start_back = np.empty(6, dtype=np.int64)
    previous_total = 0
    known = False
    passes = 0
    while t < count:
        start_t = t
        start_up[:] = up
        start_back[:] = back
        current, previous = passes % 2, 1 - passes % 2
        moved = 0
        repeating = False
        for j in range(cycle):
            if t == count:
                break
            if known and not record and start_t + period <= count:
                same = True
                for i in range(6):
                    same &= up[i] == marks[previous, j, i] and back[i] == marks[previous, j, 6 + i]
                if same:
                    # From an equal state the rest of the pass repeats the previous pass's rest, and ends
                    # where the previous pass ended: where this one began. So every later pass is this one.
                    moved += previous_total - sums[previous, j]
                    t = start_t + period
                    up[:] = start_up
                    back[:] = start_back
                    repeating = True
                    break
            for i in range(6):
                marks[current, j, i] = up[i]
                marks[current, j, 6 + i] = back[i]
            sums[current, j] = moved
            gained, t = _gene(legs, body, words[tail + j], repetitions[tail + j], up, back, grounded, feet_x, before,
                              t, count, trace, record)
            moved += gained
        total += moved
        passes += 1
        if repeating:
            whole = (count - t) // period
            total += whole * moved
            t += whole * period
            known = False           # what is left is less than a pass: simulated
        else:
            known = t == start_t + period
            previous_total = moved
    return total


@lru_cache(maxsize=16)
def _interleaved(count, threads):
    """An order of ``count`` rows in which each thread's contiguous share of a prange (numba splits the range
    statically) takes every ``threads``-th row: stacked populations differ in cost (a population just
    restarted is all random chromosomes, slower to evaluate than a converged one), so contiguous shares
    would leave one core idle while the other finishes."""
    return np.concatenate([np.arange(t, count, threads) for t in range(threads)])


@numba.njit(cache=True, parallel=True)
def _play_parallel(legs, body, activations, repetitions, coordinators, inhibitors, tail, count, totals, rows, traces,
                   order):
    for c in numba.prange(activations.shape[0]):
        b = order[c]
        trace = traces[rows[b]] if rows[b] >= 0 else traces[0, :0]
        totals[b] = _play(legs, body, activations[b], repetitions[b], coordinators[b], inhibitors[b], tail,
                          count, trace)


@numba.njit(cache=True)
def _play_serial(legs, body, activations, repetitions, coordinators, inhibitors, tail, count, totals, rows, traces):
    for b in range(activations.shape[0]):
        trace = traces[rows[b]] if rows[b] >= 0 else traces[0, :0]
        totals[b] = _play(legs, body, activations[b], repetitions[b], coordinators[b], inhibitors[b], tail,
                          count, trace)


#: Below this many activation steps a batch runs on one core: waking threads would cost more than it saves.
PARALLEL_STEPS = 20000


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
    legs, body = robot_arrays(robot)
    totals = np.empty(len(genomes), dtype=np.int64)
    rows = np.full(len(genomes), -1, dtype=np.int64)
    traced = np.arange(len(genomes)) if trace is True else np.asarray([] if trace is None else trace, dtype=np.int64)
    rows[traced] = np.arange(len(traced))
    traces = np.zeros((max(len(traced), 1), count if len(traced) else 0), dtype=np.int64)
    if len(genomes):
        arguments = (legs, body, genomes.activations, genomes.repetitions, genomes.coordinators, genomes.inhibitors,
                     genomes.tail_length, count, totals, rows, traces)
        if len(genomes) * count >= PARALLEL_STEPS:
            _play_parallel(*arguments, _interleaved(len(genomes), numba.get_num_threads()))
        else:
            _play_serial(*arguments)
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
