import numpy as np
from gaitkit.cga.population import Genomes
from gaitkit.cga.state import State, crown


def test_crown_takes_the_best_now_only_if_strictly_fitter_and_counts_stalls():
    fitness = np.array([[3, 7, 7], [5, 5, 5], [1, 2, 9], [4, 8, 2]])
    champion_fitness = np.array([6, 5, 9, -10])
    stalled = np.array([4, 2, 0, 7])
    crowned = np.empty(4, dtype=np.int64)
    crown(fitness, champion_fitness, stalled, crowned)
    # The first of equals; an equal does not dethrone the champion.
    assert crowned.tolist() == [1, -1, -1, 1]
    assert champion_fitness.tolist() == [7, 5, 9, 8]
    assert stalled.tolist() == [0, 3, 1, 0]


def _genomes(rows):
    values = np.arange(rows, dtype=np.int64)
    return Genomes(np.stack([values, values], axis=1), np.ones((rows, 2), dtype=np.int64), values, values, 1)


def test_crowned_state_keeps_or_replaces_each_champion():
    first = State.crowned(0, _genomes(6), np.array([[1, 4, 4], [2, 0, 1]]))
    assert first.champions.coordinators.tolist() == [1, 3]            # rows 1 and 3: each population's first best
    assert first.champion_fitness.tolist() == [4, 2]
    assert first.stalled.tolist() == [0, 0] and first.restarts.tolist() == [0, 0]
    later = State.crowned(1, _genomes(6), np.array([[0, 4, 1], [1, 3, 2]]), first)
    assert later.champions.coordinators.tolist() == [1, 4]             # kept (an equal); crowned (row 3 + 1)
    assert later.champion_fitness.tolist() == [4, 3] and later.stalled.tolist() == [1, 0]
    assert first.stalled.tolist() == [0, 0]                            # the previous state is left as it was


def test_the_compiled_crown_is_crown():
    from gaitkit.cga.compiled import _crown

    rng = np.random.default_rng(8)
    for _ in range(20):
        fitness = rng.integers(-3, 4, size=(5, 7))
        champion_fitness, stalled = rng.integers(-3, 4, size=5), rng.integers(0, 9, size=5)
        results = []
        for rule in (crown, _crown):
            arrays = champion_fitness.copy(), stalled.copy(), np.empty(5, dtype=np.int64)
            rule(fitness, *arrays)
            results.append([a.tolist() for a in arrays])
        assert results[0] == results[1]
