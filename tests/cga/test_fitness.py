"""The compiled kernel agrees exactly with the scalar reference model, on random sequences, chromosomes and robots."""

import numpy as np
import pytest
from gaitkit.cga.chromosome import Layout
from gaitkit.cga.expansion import expand
from gaitkit.cga.fitness import evaluate, evaluate_sequences
from gaitkit.cga.population import Genomes, random_genomes
from gaitkit.sim.model import fitness, simulate
from gaitkit.sim.robot import default_robot
from gaitkit.sim.sequence import ActivationSequence

from tests.robots import random_robot


def random_sequences(rng, count):
    sequences = []
    for _ in range(count):
        palette = rng.integers(0, 4096, size=int(rng.integers(1, 5)))
        mostly_down = palette & ~np.int64(0xAAA) if rng.random() < 0.4 else palette
        pick = rng.integers(0, len(palette), size=int(rng.integers(1, 14)))
        tail = rng.integers(0, 4096, size=int(rng.integers(0, 4)))
        sequences.append(ActivationSequence(tail.tolist(), mostly_down[pick].tolist()))
    return sequences


@pytest.mark.parametrize("seed", range(12))
def test_sequences_agree_with_model(seed):
    rng = np.random.default_rng(seed)
    robot = default_robot() if seed == 0 else random_robot(rng)
    sequences = random_sequences(rng, 250)
    count = int(rng.integers(1, 120))
    expected = [sum(s.movement for s in simulate(robot, seq.activations(count))) for seq in sequences]
    assert evaluate_sequences(robot, sequences, count).tolist() == expected


@pytest.mark.parametrize("seed", range(6))
def test_chromosomes_agree_with_model(seed):
    rng = np.random.default_rng(100 + seed)
    robot = default_robot() if seed == 0 else random_robot(rng)
    layout = Layout(tail_length=int(rng.integers(0, 3)), cycle_length=int(rng.integers(1, 13)),
                    max_repetitions=int(rng.integers(1, 8)))
    genomes = random_genomes(layout, 200, rng)
    expected = [fitness(robot, expand(genomes.chromosome(i))) for i in range(len(genomes))]
    assert evaluate(robot, genomes).tolist() == expected


@pytest.mark.parametrize("seed", range(4))
def test_shortcuts_are_exact_for_every_count(seed):
    # Repeated genes reach a fixed point (the repetition shortcut) and passes meet the previous pass's state
    # at some gene boundary (the pass shortcut); counts that end mid-gene and mid-pass test the edges of both.
    rng = np.random.default_rng(200 + seed)
    robot = default_robot() if seed == 0 else random_robot(rng)
    genomes = random_genomes(Layout(tail_length=seed % 2, cycle_length=4 + seed), 60, rng)
    for count in (1, 2, 9, 37, 100, 241, 300):
        expected = [sum(s.movement for s in simulate(robot, expand(genomes.chromosome(i)).activations(count)))
                    for i in range(len(genomes))]
        assert evaluate(robot, genomes, count).tolist() == expected, count


def test_traces_are_the_per_activation_movements():
    rng = np.random.default_rng(7)
    robot = random_robot(rng)
    genomes = random_genomes(Layout(), 40, rng)
    rows = np.array([3, 0, 17])
    totals, traces = evaluate(robot, genomes, 60, trace=rows)
    assert traces.shape == (3, 60)
    for row, trace in zip(rows, traces, strict=True):
        steps = simulate(robot, expand(genomes.chromosome(row)).activations(60))
        assert trace.tolist() == [s.movement for s in steps]
        assert totals[row] == trace.sum()


def test_whole_pass_shortcut_is_exact_on_short_cycles():
    # Short cycles reach a repeating state quickly, so most of the run is added without simulation.
    robot = default_robot()
    sequences = [ActivationSequence([], [0x969, 0x969, 0x969, 0x696, 0x696, 0x696]),
                 ActivationSequence([0x555], [0x969, 0x696]), ActivationSequence([], [0x000]),
                 ActivationSequence([0xFFF, 0x123], [0x555, 0x969, 0x696, 0x999])]
    for count in (1, 5, 6, 7, 100, 299, 300, 1001):
        expected = [sum(s.movement for s in simulate(robot, seq.activations(count))) for seq in sequences]
        assert evaluate_sequences(robot, sequences, count).tolist() == expected
    # The tripod as worked out by hand in tests/sim/test_model.py::test_tripod_distance_by_hand (its turned
    # phases cost it 16 subunits of the 1,503,000 it would walk straight).
    assert evaluate_sequences(robot, sequences[:1], 300)[0] == 1_503_000 - 16


def test_parallel_and_serial_kernels_agree():
    rng = np.random.default_rng(11)
    robot = random_robot(rng)
    genomes = random_genomes(Layout(), 300, rng)
    whole = evaluate(robot, genomes)
    pieces = np.concatenate([evaluate(robot, genomes.take(np.arange(i, min(i + 7, 300)))) for i in range(0, 300, 7)])
    assert whole.tolist() == pieces.tolist()


def test_rejects_empty_cycles_and_bad_counts():
    robot = default_robot()
    genomes = Genomes(np.zeros((1, 2)), np.array([[1, 0]]), np.zeros(1), np.zeros(1), 1)
    with pytest.raises(ValueError, match="expands to no activation"):
        evaluate(robot, genomes)
    with pytest.raises(ValueError, match="got 0"):
        evaluate(robot, genomes, 0)


def _uneven_robot(rng):
    """The default robot with measured-looking legs: throws a few mm apart, so rates do not halve evenly
    and the legs' automata differ in size, yet stay small enough for the balance table."""
    from gaitkit.sim.robot import parse_robot

    from tests.robots import default_robot_dict

    data = default_robot_dict()
    for leg in data["legs"]:
        leg["max_back"] = int(rng.choice([300, 300, 290, 310, 280, 330]))
    data["body"]["com"] = [int(rng.integers(-100, 100)), int(rng.integers(-50, 50))]
    return parse_robot(data, "<uneven robot>")


def _odd_rates_robot():
    """The default robot with rates that halve unevenly and differ leg by leg: 100-300 throw positions."""
    from gaitkit.sim.robot import parse_robot

    from tests.robots import default_robot_dict

    data = default_robot_dict()
    for i, leg in enumerate(data["legs"]):
        leg["rate_back"], leg["rate_forward"] = 97 + i, 89 + 2 * i
    return parse_robot(data, "<odd rates>")


@pytest.mark.parametrize("seed", range(3))
def test_balance_table_on_uneven_legs_agrees_with_model(seed):
    from gaitkit.sim.legs import compile_robot

    rng = np.random.default_rng(300 + seed)
    robot = _uneven_robot(rng)
    legs = compile_robot(robot)
    assert len(legs.support) and len({len(set(row)) for row in legs.back}) > 1
    genomes = random_genomes(Layout(), 150, rng)
    expected = [fitness(robot, expand(genomes.chromosome(i))) for i in range(len(genomes))]
    assert evaluate(robot, genomes).tolist() == expected


def test_balance_decided_case_by_case_agrees_with_the_table(monkeypatch):
    from gaitkit.sim import kernel as fitness_module
    from gaitkit.sim import legs

    robot = default_robot()
    genomes = random_genomes(Layout(), 300, np.random.default_rng(9))
    with_table = evaluate(robot, genomes)
    assert len(legs.compile_robot(robot).support)
    monkeypatch.setattr(legs, "SUPPORT_TABLE_LIMIT", 0)
    monkeypatch.setattr(fitness_module, "_TABLES", {})
    legs._compiled.cache_clear()
    assert not len(legs.compile_robot(robot).support)
    assert evaluate(robot, genomes).tolist() == with_table.tolist()
    expected = [fitness(robot, expand(genomes.chromosome(i))) for i in range(40)]
    assert with_table[:40].tolist() == expected
    legs._compiled.cache_clear()


@pytest.mark.parametrize("seed", range(3))
def test_memo_of_gene_plays_is_exact_on_a_family_of_chromosomes(seed):
    # Offspring of one generation share most genes and states; the kernel's memo replays a gene from an
    # equal state instead of simulating it. A family of mutants of a few chromosomes makes it replay often.
    from gaitkit.cga import mutation
    from gaitkit.sim.legs import compile_robot

    rng = np.random.default_rng(400 + seed)
    robot = (default_robot, lambda: _uneven_robot(rng), _odd_rates_robot)[seed]()
    legs = compile_robot(robot)
    bits = [int(n - 1).bit_length() for n in (legs.up.shape[1], legs.back.shape[1])]
    assert 3 * sum(bits) + 20 <= 62            # the memo's keys fit: it is in use
    assert seed < 2 or not len(legs.support)   # the odd rates: hundreds of positions, no balance table
    layout = Layout()
    family = random_genomes(layout, 4, rng).take(np.repeat(np.arange(4), 60))
    family = mutation.mutate(family, layout, 0.05, rng)
    count = (100, 37, 300)[seed]
    expected = [sum(s.movement for s in simulate(robot, expand(family.chromosome(i)).activations(count)))
                for i in range(len(family))]
    assert evaluate(robot, family, count).tolist() == expected


def test_legs_with_thousands_of_positions_fall_back_without_overflow():
    # Six legs of 1501 throw positions would need 10**19 verdicts, more than an int64 counts.
    from gaitkit.sim.legs import compile_robot
    from gaitkit.sim.robot import parse_robot

    from tests.robots import default_robot_dict

    data = default_robot_dict()
    for key in ("activations_back", "activations_forward"):
        data["defaults"].pop(key)
    data["defaults"].update(max_back=1500, rate_back=1, rate_forward=1)
    data.setdefault("physics", {})["leg_reach_mm"] = 400
    robot = parse_robot(data, "<long throws>")
    assert not len(compile_robot(robot).support)
    genomes = random_genomes(Layout(), 30, np.random.default_rng(5))
    assert evaluate(robot, genomes).tolist() == [fitness(robot, expand(genomes.chromosome(i))) for i in range(30)]


def test_activation_bits_above_twelve_are_ignored_as_by_the_model():
    from gaitkit.cga import mutation

    rng = np.random.default_rng(3)
    robot = default_robot()
    family = mutation.mutate(random_genomes(Layout(), 4, rng).take(np.repeat(np.arange(4), 60)), Layout(), 0.05, rng)
    noisy = Genomes(family.activations | (rng.integers(0, 1 << 10, family.activations.shape) << 12),
                    family.repetitions, family.coordinators, family.inhibitors, family.tail_length)
    assert evaluate(robot, noisy).tolist() == evaluate(robot, family).tolist()


def test_straight_fitness_is_the_reference_walk_penalised():
    # The kernel's straight fitness is sim.rules.straight_fitness of the reference walk, row by row, on
    # chromosomes that turn and drift (a random robot's random chromosomes).
    rng = np.random.default_rng(23)
    robot = random_robot(rng)
    genomes = random_genomes(Layout(), 40, rng)
    straight = evaluate(robot, genomes, straight=True)
    plain = evaluate(robot, genomes)
    for row in range(len(genomes)):
        sequence = expand(genomes.chromosome(row))
        assert straight[row] == fitness(robot, sequence, straight=True)
        assert plain[row] == fitness(robot, sequence)
    assert (straight <= np.abs(plain)).all() and (straight < plain).any()


def test_straight_fitness_formula():
    from gaitkit.sim.rules import HEADING_UNITS, straight_fitness

    assert straight_fitness(1000, 0, 0) == 1000
    assert straight_fitness(1000, -30, 0) == 970
    # A tenth of a radian forfeits a tenth of the distance (rounded down), a whole turn 2 pi times it.
    tenth = round(0.1 * HEADING_UNITS / (2 * np.pi))
    assert straight_fitness(1000, 0, tenth) == 1000 - 100
    assert straight_fitness(-1000, 0, -tenth) == -1000 - 100
    assert straight_fitness(1000, 0, HEADING_UNITS) == 1000 - 6283


def test_entry_points_compile_once():
    """The CGA's compiled generations hand the kernels constants (counts, lanes, a bool); with declared
    signatures numba holds one compiled version of each entry point, not one per constant (seven of
    sim.kernel.play_rows once, which doubled a cold start)."""
    from gaitkit.cga import fitness
    from gaitkit.cga.run import warm_up
    from gaitkit.sim import kernel

    warm_up()
    for entry in (kernel.play_rows, kernel.play_batch, fitness.play_rows, fitness.play_batch):
        assert len(entry.overloads) == 1, entry.py_func.__qualname__
