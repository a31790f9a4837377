"""sim.legs: each leg's automaton, against the closure of the model's moves written out plainly here."""

import numpy as np
import pytest
from gaitkit.sim.legs import automaton
from gaitkit.sim.rules import GAITKIT, PAPER, move, rate_share


def closure(start, on, off, low, high, profile):
    """Every (position, bit, half) move from ``start``, activation by activation, as dicts and sets."""
    boundaries, moves, frontier = {start}, {}, [start]
    while frontier:
        position = frontier.pop()
        for bit in (0, 1):
            middle = moves[position, bit, 0] = move(position, bit, rate_share(on, profile, 0),
                                                    rate_share(off, profile, 0), low, high)
            end = moves[middle, bit, 1] = move(middle, bit, rate_share(on, profile, 1),
                                               rate_share(off, profile, 1), low, high)
            if end not in boundaries:
                boundaries.add(end)
                frontier.append(end)
    positions = sorted(boundaries | {p for p, _, _ in moves})
    number = {p: k for k, p in enumerate(positions)}
    jumps = [[[number[moves.get((p, bit, half), p)] for half in (0, 1)] for bit in (0, 1)] for p in positions]
    return tuple(positions), np.array(jumps, dtype=np.int64)


CASES = [(0, 100, 100, 0, 1000, GAITKIT), (400, 400, 400, -800, 800, GAITKIT), (0, 37, 91, 0, 1000, GAITKIT),
         (0, 100, 100, 0, 1000, PAPER), (-800, 333, 17, -800, 800, GAITKIT), (900, 1, 1, 850, 1000, GAITKIT),
         (0, 2000, 2000, 0, 1000, GAITKIT), (1200, 50, 50, 0, 1000, GAITKIT)]


@pytest.mark.parametrize("case", CASES)
def test_the_automaton_is_the_closure_of_the_moves(case):
    positions, jumps = automaton(*case)
    expected_positions, expected_jumps = closure(*case)
    assert positions == expected_positions
    assert np.array_equal(jumps, expected_jumps) and not jumps.flags.writeable


def test_random_rates_and_ranges():
    rng = np.random.default_rng(7)
    for _ in range(200):
        low = int(rng.integers(-1000, 500))
        high = low + int(rng.integers(1, 2000))
        case = (int(rng.integers(low, high + 1)), int(rng.integers(1, 900)), int(rng.integers(1, 900)), low, high,
                int(rng.integers(0, 2)))
        positions, jumps = automaton(*case)
        expected_positions, expected_jumps = closure(*case)
        assert positions == expected_positions and np.array_equal(jumps, expected_jumps), case
