"""Invariants of the selection, crossover, mutation, repair and Gene-by-Gene Evaluation operators."""

import numpy as np
import pytest
from gaitkit.cga import crossover, gene_evaluation, mutation, selection
from gaitkit.cga.chromosome import Layout
from gaitkit.cga.expansion import expand
from gaitkit.cga.population import Genomes, random_genomes, repair
from gaitkit.cga.streams import Streams

LAYOUT = Layout()


def pair(seed, count=200, layout=LAYOUT):
    rng = np.random.default_rng(seed)
    return random_genomes(layout, count, rng), random_genomes(layout, count, rng), rng


def members(genomes):
    return [genomes.activations, genomes.repetitions, genomes.coordinators, genomes.inhibitors]


def test_proportional_selection_follows_windowed_fitness():
    rng = np.random.default_rng(0)
    fitness = np.array([-100, 0, 100, 300])   # windowed weights 1, 101, 201, 401
    chosen = selection.proportional(fitness, 70000, rng, "window")
    frequencies = np.bincount(chosen, minlength=4) / len(chosen)
    assert np.allclose(frequencies, np.array([1, 101, 201, 401]) / 704, atol=0.01)
    assert chosen.min() >= 0 and chosen.max() <= 3
    assert set(selection.proportional(np.full(5, -7), 500, rng).tolist()) == set(range(5))


def test_universal_sampling_gives_each_its_expected_share_rounded():
    fitness = np.array([[-100, 0, 100, 300, 50, 7], [5, 5, 5, 5, 5, 5]])
    rng = np.random.default_rng(3)
    for _ in range(50):
        chosen = selection.universal(fitness, 60, rng, "window")
        for population, row in zip(fitness, chosen, strict=True):
            weights = population - population.min() + 1
            expected = 60 * weights / weights.sum()
            counts = np.bincount(row, minlength=6)
            assert (counts >= np.floor(expected - 1e-9)).all() and (counts <= np.ceil(expected + 1e-9)).all()
    shuffled = selection.universal(np.arange(8), 800, np.random.default_rng(4))
    assert (np.diff(shuffled) < 0).any()                    # the pointers' order is not the pairing order
    assert selection.universal(np.arange(8), 5, np.random.default_rng(5)).shape == (5,)


def test_sigma_scaling_ignores_how_bad_the_worst_is():
    # mean 0, sigma 1 for [-1, -1, 1, 1]: weights 0.5, 0.5, 1.5, 1.5 with factor 2.
    chosen = selection.proportional(np.array([-1, -1, 1, 1]) * 1000, 80000, np.random.default_rng(1),
                                    sigma_factor=2)
    assert np.allclose(np.bincount(chosen) / len(chosen), [0.125, 0.125, 0.375, 0.375], atol=0.01)
    floor = selection.proportional(np.array([-10**6] + [0] * 99), 100000, np.random.default_rng(2))
    assert 0 < (floor == 0).mean() < 0.01                  # the weight floor of 0.1 keeps a small chance


def test_proportional_selection_stacked_is_per_population():
    fitness = np.array([[5, 0, 0], [0, 0, 5]]) * 1000
    chosen = selection.proportional(fitness, 100, Streams([np.random.default_rng(1), np.random.default_rng(2)]),
                                    "window")
    assert chosen.shape == (2, 100)
    assert (chosen[0] == 0).mean() > 0.9 and (chosen[1] == 2).mean() > 0.9
    alone = selection.proportional(fitness[1], 100, Streams([np.random.default_rng(2)]), "window")
    assert alone.tolist() == chosen[1].tolist()


def test_tournament_winner_is_fittest_contender():
    fitness = np.arange(10)[::-1] * 3
    chosen = selection.tournament(fitness, 1000, np.random.default_rng(0), size=10)
    assert (chosen == 0).mean() > 0.6
    rng = np.random.default_rng(4)
    contenders = (np.random.default_rng(4).random((50, 3)) * 10).astype(np.int64)
    assert selection.tournament(fitness, 50, rng, size=3).tolist() == contenders.min(axis=1).tolist()


@pytest.mark.parametrize("operator", [crossover.circular, crossover.gene_by_gene])
def test_crossover_children_hold_exactly_the_parents_material(operator):
    a, b, rng = pair(1)
    child_a, child_b = operator(a, b, rng)
    for pa, pb, ca, cb in zip(members(a), members(b), members(child_a), members(child_b), strict=True):
        # Every bit of every member comes from one parent into one child and from the other into the other.
        assert ((ca ^ cb) == (pa ^ pb)).all()
        assert ((ca & cb) == (pa & pb)).all()


def test_circular_crossover_swaps_one_circular_section_and_a_tail_suffix():
    layout = Layout(tail_length=3, cycle_length=12)
    a, b, rng = pair(2, 500, layout)
    b = Genomes(a.activations ^ 0xFFF, a.repetitions, a.coordinators, a.inhibitors, 3)  # every gene differs
    child, _ = crossover.circular(a, b, rng)
    taken = child.activations != a.activations
    wraps = 0
    for row in taken:
        tail, cycle = row[:3], row[3:]
        assert tail.tolist() == sorted(tail.tolist())                      # a suffix of the tail
        assert 1 <= cycle.sum() <= 11
        edges = np.flatnonzero(cycle != np.roll(cycle, 1))                # a single arc on the circle
        assert len(edges) == 2
        wraps += bool(cycle[0] and cycle[-1])
    assert wraps > 0                                                      # sections do wrap around


def test_gene_by_gene_crossover_keeps_repetitions_whole():
    a, b, rng = pair(3)
    child, _ = crossover.gene_by_gene(a, b, rng)
    assert ((child.repetitions == a.repetitions) | (child.repetitions == b.repetitions)).all()
    mixed = (child.activations != a.activations) & (child.activations != b.activations)
    assert mixed.any()                                                    # some crossed within the bits


def test_mutation_stays_in_range_and_changes_at_most_one_bit_per_part():
    layout = Layout(max_repetitions=5)
    genomes = random_genomes(layout, 400, np.random.default_rng(4))
    flipped = mutation.flip_bits(genomes, layout, 0.5, np.random.default_rng(5))
    popcount = np.vectorize(lambda v: bin(int(v)).count("1"))
    assert (popcount(flipped.activations ^ genomes.activations) <= 1).all()
    assert (flipped.repetitions <= 5).all() and (flipped.repetitions >= 0).all()
    # At most one flip in each coordinator leg pair and each inhibitor group.
    coordinator_change = flipped.coordinators ^ genomes.coordinators
    for leg in range(6):
        assert (popcount(coordinator_change & (0b11 << (10 - 2 * leg))) <= 1).all()
    inhibitor_change = flipped.inhibitors ^ genomes.inhibitors
    for mask in (0x7C00, 0x03C0, 0x0038, 0x0006, 0x0001):
        assert (popcount(inhibitor_change & mask) <= 1).all()
    assert (inhibitor_change != 0).any() and (coordinator_change != 0).any()
    replaced = mutation.replace_genes(genomes, layout, 0.3, np.random.default_rng(6))
    assert (replaced.repetitions <= 5).all() and (replaced.activations <= 0xFFF).all()
    assert (replaced.coordinators == genomes.coordinators).all()


def test_zero_rate_mutation_is_identity():
    genomes = random_genomes(LAYOUT, 50, np.random.default_rng(7))
    same = mutation.mutate(genomes, LAYOUT, 0.0, np.random.default_rng(8))
    for x, y in zip(members(genomes), members(same), strict=True):
        assert (x == y).all()


def test_mutate_uses_one_type_per_child():
    genomes = random_genomes(LAYOUT, 300, np.random.default_rng(9))
    mutated = mutation.mutate(genomes, LAYOUT, 0.5, np.random.default_rng(10))
    affecters = (mutated.coordinators != genomes.coordinators) | (mutated.inhibitors != genomes.inhibitors)
    popcount = np.vectorize(lambda v: bin(int(v)).count("1"))
    whole_genes = (popcount(mutated.activations ^ genomes.activations) > 1).any(axis=1)
    assert not (affecters & whole_genes).any()        # replacement never touches the affecters ...
    assert affecters.any() and whole_genes.any()      # ... and both types occur


def test_repair_gives_empty_cycles_one_active_gene():
    genomes = random_genomes(LAYOUT, 30, np.random.default_rng(11))
    repetitions = genomes.repetitions.copy()
    repetitions[::3, 1:] = 0
    broken = Genomes(genomes.activations, repetitions, genomes.coordinators, genomes.inhibitors, 1)
    fixed = repair(broken, LAYOUT, np.random.default_rng(12))
    assert (fixed.cycle_repetitions.sum(axis=1) > 0).all()
    assert ((fixed.cycle_repetitions > 0).sum(axis=1)[::3] == 1).all()
    assert (fixed.repetitions[1::3] == broken.repetitions[1::3]).all()
    sparse = random_genomes(Layout(max_repetitions=1), 500, np.random.default_rng(13))
    assert (sparse.cycle_repetitions.sum(axis=1) > 0).all()


def test_compact_moves_idle_genes_out_without_changing_the_gait():
    genomes = random_genomes(LAYOUT, 100, np.random.default_rng(14))
    compacted = gene_evaluation.compact(genomes)
    for row in range(100):
        assert expand(compacted.chromosome(row)) == expand(genomes.chromosome(row))
        reps = compacted.cycle_repetitions[row]
        active = int((reps > 0).sum())
        assert (reps[:active] > 0).all() and (reps[active:] == 0).all()


def test_refine_cuts_dropping_repetitions_and_eliminates_losing_genes():
    # Cycle: 0x969 x5 (the 4th and 5th push nothing: cut to 3), 0xFFF x2 (all legs up, lose balance:
    # eliminated), 0x696 x3, idle gene.
    acts = np.array([[0x000, 0x969, 0xFFF, 0x696, 0x123]])
    reps = np.array([[0, 5, 2, 3, 0]])
    genomes = Genomes(acts, reps, np.zeros(1), np.zeros(1), 1)
    trace = np.array([[6000, 6000, 6000, 0, 0, -6000, -6000, 6000, 6000, 6000] * 10])
    refined = gene_evaluation.refine(genomes, trace)
    assert refined.activations.tolist() == [[0x000, 0x969, 0x696, 0xFFF, 0x123]]
    assert refined.repetitions.tolist() == [[0, 3, 3, 0, 0]]


def test_refine_never_empties_the_cycle():
    genomes = Genomes(np.array([[0, 0xFFF]]), np.array([[0, 2]]), np.zeros(1), np.zeros(1), 1)
    refined = gene_evaluation.refine(genomes, np.full((1, 100), -6000))
    assert refined.repetitions.tolist() == [[0, 2]]


def test_pick_chooses_one_or_two_distinct_individuals():
    picks, made = gene_evaluation.pick(4000, 63, np.random.default_rng(15))
    assert made[:, 0].all() and 0.45 < made[:, 1].mean() < 0.55
    assert (picks[:, 0] != picks[:, 1]).all() and picks.min() >= 0 and picks.max() <= 62


def test_streams_give_each_population_its_own_draws():
    together = Streams([np.random.default_rng(1), np.random.default_rng(2)])
    alone = Streams([np.random.default_rng(2)])
    for size in ((6, 3), (10,), (4, 5000)):
        draw = together.random(size)
        assert draw.shape == size
        assert draw[size[0] // 2:].tolist() == alone.random((size[0] // 2, *size[1:])).tolist()
    ints = together.integers(3, 9, (1000,))
    assert ints.min() == 3 and ints.max() == 8
    with pytest.raises(ValueError, match="split"):
        together.random((3,))


def test_affecter_rate_is_separate():
    genomes = random_genomes(LAYOUT, 200, np.random.default_rng(16))
    only_genes = mutation.flip_bits(genomes, LAYOUT, 0.5, np.random.default_rng(17), affecter_rate=0.0)
    assert (only_genes.coordinators == genomes.coordinators).all()
    assert (only_genes.inhibitors == genomes.inhibitors).all()
    only_affecters = mutation.flip_bits(genomes, LAYOUT, 0.0, np.random.default_rng(18), affecter_rate=0.5)
    assert (only_affecters.activations == genomes.activations).all()
    assert (only_affecters.inhibitors != genomes.inhibitors).any()
