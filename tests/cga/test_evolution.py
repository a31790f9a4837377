import re
import subprocess
import sys

import numpy as np
import pytest
from gaitkit.cga import checkpoint, compiled
from gaitkit.cga.config import DEFAULT_SNAPSHOTS, Config, ConfigError
from gaitkit.cga.evolution import ask, distances, init, restart, step
from gaitkit.cga.run import Run
from gaitkit.cga.state import State
from gaitkit.cga.streams import Streams
from gaitkit.sim.robot import default_robot

from tests.robots import random_robot

SMALL = Config(population=12, generations=25, snapshots=(5, 25))
#: Restarts after a few generations without a new champion, so that a short run restarts several times.
RESTLESS = Config(population=12, generations=40, snapshots=(5, 40), restart_after=3)


@pytest.mark.parametrize(("change", "field", "words"), [
    ({"population": 1}, "population", "population must be at least 2, got 1"),
    ({"generations": 0}, "generations", "generations must be at least 1, got 0"),
    ({"generations": 50, "snapshots": (10, 60)}, "snapshots", "snapshot generation outside the run's 1..50, got 60"),
    ({"snapshots": (200, 100)}, "snapshots", "snapshot generations must increase, got [200, 100]"),
    ({"snapshots": (0,)}, "snapshots", "snapshot generation outside the run's 1..2000, got 0"),
    ({"selection": "best"}, "selection", "selection must be one of proportional, universal, tournament, got 'best'"),
    ({"elite": 64}, "elite", "elite must lie in 0..population-1, got 64"),
    ({"mutation_rate": 1.5}, "mutation_rate", "mutation_rate must lie in [0, 1], got 1.5"),
    ({"restart_after": -1}, "restart_after", "restart_after must be 0 (never) or a generation count, got -1"),
])
def test_config_rejects_bad_values_naming_the_field(change, field, words):
    with pytest.raises(ConfigError, match=f"^{re.escape(words)}$") as caught:
        Config(**change)
    assert caught.value.field == field and words.endswith(caught.value.problem)


def test_config_rejects_bad_kinds_and_layouts():
    with pytest.raises(TypeError, match=r"^population must be an integer, got 2\.0$"):
        Config(population=2.0)
    with pytest.raises(ValueError, match=r"^max_repetitions must be an integer in 1\.\.255, got 0$"):
        Config(max_repetitions=0)


def test_config_snapshots_default_to_the_papers_within_the_run_and_the_last():
    assert Config().snapshots == DEFAULT_SNAPSHOTS == (100, 200, 500, 1000, 2000)
    assert Config(generations=700).snapshots == (100, 200, 500, 700)
    assert Config(generations=50).snapshots == (50,)
    assert Config(generations=50) == Config(generations=50, snapshots=[50])


def test_config_imports_without_numba_or_numpy():
    # The command line reads its defaults and checks from cga.config; importing the compiled code (numba,
    # about a second) for that would slow every command's start.
    code = "import sys, gaitkit.cga.config; print(sorted(m for m in ('numba', 'numpy') if m in sys.modules))"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert result.stdout.strip() == "[]", result.stderr


def test_config_json_round_trip():
    config = Config(population=10, generations=30, snapshots=(10, 30), selection="tournament")
    assert Config.from_json(config.to_json()) == config
    with pytest.raises(ValueError, match="unknown"):
        Config.from_json({**config.to_json(), "colour": 1})


@pytest.mark.parametrize("config", [SMALL, RESTLESS], ids=["small", "restless"])
def test_same_seed_same_run_and_populations_independent_of_company(config):
    robot = random_robot(np.random.default_rng(5))
    alone = Run.start(robot, config, [8]).run()
    again = Run.start(robot, config, [8]).run()
    together = Run.start(robot, config, [7, 8, 9]).run()
    assert alone.populations[0].stats == again.populations[0].stats
    assert (alone.populations[0].stats[-1].restarts > 0) == (config is RESTLESS)    # 150 is beyond SMALL's 25
    assert alone.populations[0].stats == together.populations[1].stats
    assert alone.populations[0].snapshots == together.populations[1].snapshots
    assert together.populations[0].stats != together.populations[1].stats
    assert (alone.state.genomes.activations == together.state.population(1).genomes.activations).all()


def test_elitism_and_gene_evaluation_keep_the_population_valid():
    robot = default_robot()
    config = Config(population=16, generations=40, snapshots=(40,))
    for variant in (config, Config(**{**config.to_json(), "selection": "tournament", "gene_evaluation": False,
                                      "elite": 0})):
        generators = [np.random.default_rng(1), np.random.default_rng(2)]
        state = init(robot, variant, Streams(generators))
        best = state.fitness.max(axis=1)
        for _ in range(variant.generations):
            state = step(robot, variant, state, Streams(generators))
            assert state.fitness.shape == (2, 16)
            assert (state.genomes.cycle_repetitions.sum(axis=1) > 0).all()
            assert (state.genomes.repetitions <= variant.max_repetitions).all()
            if variant.elite:
                assert (state.fitness.max(axis=1) >= best).all()
            best = state.fitness.max(axis=1)
        from gaitkit.cga.fitness import evaluate
        assert evaluate(robot, state.genomes).reshape(2, 16).tolist() == state.fitness.tolist()


@pytest.mark.parametrize("config", [SMALL, RESTLESS], ids=["small", "restless"])
def test_checkpoint_resume_continues_identically(config):
    robot = default_robot()
    whole = Run.start(robot, config, [2, 3]).run()
    part = Run.start(robot, config, [2, 3])
    for _ in range(11):
        part.advance()
    resumed, _ = checkpoint.loads(checkpoint.dumps(part), robot)
    resumed.run()
    assert checkpoint.dumps(resumed) == checkpoint.dumps(whole)


def test_version_1_checkpoints_resume_without_restarts():
    import json

    robot = default_robot()
    config = Config(population=12, generations=25, snapshots=(5, 25), restart_after=0)
    whole = Run.start(robot, config, [2, 3]).run()
    part = Run.start(robot, config, [2, 3])
    for _ in range(11):
        part.advance()
    document = json.loads(checkpoint.dumps(part))
    document["version"] = 1
    del document["config"]["restart_after"]
    for name in ("champions", "champion_fitness", "stalled", "restarts"):
        del document["state"][name]
    for population in document["populations"]:
        population["stats"] = [row[:5] for row in population["stats"]]
    with pytest.raises(checkpoint.CheckpointError, match=r"^version: 1 has no digest"):
        checkpoint.loads(json.dumps(document), robot)        # unsealed: only on the caller's word
    resumed, _ = checkpoint.loads(json.dumps(document), robot, unsealed=True)
    assert resumed.config == config
    assert checkpoint.dumps(resumed.run()) == checkpoint.dumps(whole)


@pytest.mark.parametrize(("change", "words"), [
    (lambda s: s["repetitions"][0].__setitem__(1, 8), "state.repetitions: values must lie in 0..7"),
    (lambda s: s["repetitions"][0].__setitem__(1, -1), "state.repetitions: values must lie in 0..7"),
    (lambda s: s["champions"]["inhibitors"].__setitem__(0, 1 << 15), "state.champions.inhibitors"),
    (lambda s: [row.append(1) for row in s["activations"] + s["repetitions"]], "state: 14 genes"),
])
def test_checkpoint_rejects_values_out_of_range(change, words):
    import json

    robot = default_robot()
    document = json.loads(checkpoint.dumps(Run.start(robot, SMALL, [2])))
    change(document["state"])
    document["digest"] = checkpoint.digest(document)     # past the digest, to the range checks
    with pytest.raises(ValueError, match=words.replace(".", r"\.")):
        checkpoint.loads(json.dumps(document), robot)


def _same(a, b):
    return all((getattr(a, n) == getattr(b, n)).all() for n in ("activations", "repetitions", "coordinators",
                                                                  "inhibitors"))


def test_restart_replaces_only_stalled_populations_and_keeps_their_champions():
    robot = default_robot()
    config = Config(population=12, generations=10, snapshots=(10,), restart_after=4)
    generators = [np.random.default_rng(s) for s in (1, 2, 3)]
    state = init(robot, config, Streams(generators))
    state = State(state.generation, state.genomes, state.fitness, state.champions, state.champion_fitness,
                  np.array([4, 3, 9]), state.restarts)
    untouched = generators[1].bit_generator.state
    after = restart(robot, config, state, Streams(generators))
    assert after.restarts.tolist() == [1, 0, 1] and after.stalled.tolist() == [0, 3, 0]
    assert generators[1].bit_generator.state == untouched          # a population not restarted draws nothing
    # Each champion is kept, unless a restarted population's random start holds a fitter individual.
    for k in range(3):
        fresh = after.fitness[k].max() if k != 1 else state.champion_fitness[k]
        assert after.champion_fitness[k] == max(state.champion_fitness[k], fresh)
        if after.champion_fitness[k] == state.champion_fitness[k]:
            assert _same(after.champions.take([k]), state.champions.take([k]))
    assert _same(after.population(1).genomes, state.population(1).genomes)
    for k in (0, 2):
        assert not _same(after.population(k).genomes, state.population(k).genomes)
    from gaitkit.cga.fitness import evaluate
    assert evaluate(robot, after.genomes).reshape(3, 12).tolist() == after.fitness.tolist()
    assert (after.genomes.cycle_repetitions.sum(axis=1) > 0).all()
    assert restart(robot, Config(**{**config.to_json(), "restart_after": 0}), state, Streams(generators)) is state
    # A restarted population whose random start holds a fitter individual crowns it (it could be lost with no elite).
    weak = State(state.generation, state.genomes, state.fitness, state.champions, state.champion_fitness * 0 - 10**9,
                 np.array([4, 0, 0]), state.restarts)
    after = restart(robot, config, weak, Streams([np.random.default_rng(s) for s in (1, 2, 3)]))
    assert after.champion_fitness[0] == after.fitness[0].max()
    assert (after.champion_fitness[1:] == -10**9).all()


def test_champion_is_the_best_ever_seen_through_restarts():
    robot = default_robot()
    generators = [np.random.default_rng(4), np.random.default_rng(6)]
    state = init(robot, RESTLESS, Streams(generators))
    best_ever = state.fitness.max(axis=1)
    stalled = np.zeros(2, dtype=np.int64)
    for _ in range(RESTLESS.generations):
        state = step(robot, RESTLESS, state, Streams(generators))
        now = state.fitness.max(axis=1)
        stalled = np.where(now > best_ever, 0, stalled + 1)
        best_ever = np.maximum(best_ever, now)
        assert state.champion_fitness.tolist() == best_ever.tolist()
        assert state.stalled.tolist() == stalled.tolist()
        stalled = np.where(stalled >= RESTLESS.restart_after, 0, stalled)
    from gaitkit.cga.fitness import evaluate
    assert evaluate(robot, state.champions).tolist() == state.champion_fitness.tolist()
    assert state.restarts.sum() >= 2


def _twins(seeds):
    """Two lists of Generators, one per seed, in the same states: one for each side of a comparison."""
    return [np.random.default_rng(s) for s in seeds], [np.random.default_rng(s) for s in seeds]


def _same_state(actual, expected):
    for name in ("generation", "fitness", "champion_fitness", "stalled", "restarts"):
        assert np.array_equal(getattr(actual, name), getattr(expected, name)), name
    for part in ("genomes", "champions"):
        for name in ("activations", "repetitions", "coordinators", "inhibitors"):
            assert np.array_equal(getattr(getattr(actual, part), name), getattr(getattr(expected, part), name)), \
                (part, name)


@pytest.mark.parametrize("change", [{}, {"selection": "universal", "scaling": "window"},
                                    {"selection": "tournament", "tournament_size": 3, "elite": 3},
                                    {"elite": 0, "gene_crossover": 0.7, "crossover_rate": 0.6},
                                    {"elite": 0, "scaling": "window", "gene_evaluation_guard": False},
                                    {"straight": True}])
def test_step_is_the_operators_in_order(change):
    # One compiled generation (cga.compiled) against the readable one (evolution.step: the public operators
    # composed), generation after generation, statistics, genomes and Generators.
    robot = random_robot(np.random.default_rng(31))
    config = Config(population=11, generations=10, snapshots=(10,), restart_after=0, **change)
    state = init(robot, config, Streams([np.random.default_rng(s) for s in (5, 6, 7)]))
    for _ in range(4):
        readable, fast = _twins(range(3))
        expected = step(robot, config, state, Streams(readable))
        actual, _ = compiled.advance(robot, config, state, fast, 1, distances(robot, state))
        _same_state(actual, expected)
        assert [g.bit_generator.state for g in fast] == [g.bit_generator.state for g in readable]
        state = actual


class _Recording(Streams):
    """Streams that note how many uniforms each draw takes per population."""

    def __init__(self, generators):
        super().__init__(generators)
        self.widths = []

    def random(self, size):
        out = super().random(size)
        self.widths.append(out.size // len(self))
        return out


@pytest.mark.parametrize("change", [{}, {"selection": "universal"}, {"selection": "tournament", "tournament_size": 3},
                                    {"gene_evaluation": False, "elite": 0}, {"population": 7, "elite": 2},
                                    {"tail_length": 0, "cycle_length": 4}])
def test_the_compiled_draws_are_the_operators_draws_in_order(change):
    robot = default_robot()
    config = Config(**{"population": 12, "generations": 10, **change})
    state = init(robot, config, Streams([np.random.default_rng(1), np.random.default_rng(2)]))
    rng = _Recording([np.random.default_rng(3), np.random.default_rng(4)])
    ask(state, config, rng)
    draws = compiled.Draws.layout(config, config.layout.genes)
    assert draws._fields == ("selection", "kind", "ring", "genes", "affecters", "mutation", "repair", "picks")
    assert [stop - start for start, stop in draws if stop > start] == rng.widths
    assert [start for start, _ in draws] == [0] + [stop for _, stop in draws][:-1]
    assert draws.size == sum(rng.widths)


@pytest.mark.parametrize("change", [
    {},
    {"restart_after": 3},
    {"elite": 0, "restart_after": 2},
    {"gene_evaluation": False, "restart_after": 4},
    {"selection": "universal", "scaling": "window", "restart_after": 5},
    {"selection": "tournament", "tournament_size": 3, "elite": 4},
    {"population": 2, "elite": 0, "restart_after": 3},
    {"population": 3, "tail_length": 0, "cycle_length": 5, "max_repetitions": 3, "restart_after": 4},
    {"crossover_rate": 0.5, "gene_crossover": 1.0, "mutation_rate": 0.3, "affecter_rate": 0.0, "sigma_factor": 0.5},
    {"elite": 0, "scaling": "window", "gene_evaluation_guard": False, "restart_after": 6},
    {"straight": True, "restart_after": 4},
], ids=lambda change: ",".join(f"{k}={v}" for k, v in change.items()) or "defaults")
def test_compiled_generations_are_step_after_step(change):
    # cga.compiled.advance draws a stretch's uniforms ahead and splits its work at restarts; the reference is
    # evolution.step, one generation at a time, drawing as it goes.
    robot = random_robot(np.random.default_rng(17))
    config = Config(**{"population": 11, "generations": 30, "restart_after": 0, **change})
    readable, fast = _twins((3, 1, 4))
    state = init(robot, config, Streams(readable))
    start = init(robot, config, Streams(fast))
    rows = []
    for _ in range(config.generations):
        state = step(robot, config, state, Streams(readable))
        rows.append((state.champion_fitness.tolist(), state.fitness.mean(axis=1).tolist(),
                     state.fitness.min(axis=1).tolist(), distances(robot, state).tolist(), state.restarts.tolist()))
    middle, first = compiled.advance(robot, config, start, fast, 12, distances(robot, start))
    end, second = compiled.advance(robot, config, middle, fast, config.generations - 12, first.distance[-1])
    history = [np.concatenate([getattr(first, n), getattr(second, n)]).tolist()
               for n in ("best", "mean", "least", "distance", "restarts")]
    assert list(zip(*history, strict=True)) == rows
    assert [g.bit_generator.state for g in fast] == [g.bit_generator.state for g in readable]
    _same_state(end, state)
    assert (state.restarts.sum() > 0) == (config.restart_after > 0)


@pytest.mark.parametrize("config", [SMALL, RESTLESS], ids=["small", "restless"])
def test_a_run_in_chunks_is_step_after_step(config):
    # Run.run advances in compiled chunks of generations on uniforms drawn ahead, set back at each restart;
    # the reference is evolution.step, one generation at a time, drawing as it goes.
    from gaitkit.cga.fitness import evaluate

    robot = random_robot(np.random.default_rng(12))
    run = Run.start(robot, config, [4, 5, 6]).run()
    generators = [np.random.default_rng(s) for s in (4, 5, 6)]
    state = init(robot, config, Streams(generators))
    rows = []
    for _ in range(config.generations):
        state = step(robot, config, state, Streams(generators))
        rows.append((state.champion_fitness.tolist(), state.fitness.mean(axis=1).tolist(),
                     state.fitness.min(axis=1).tolist(), evaluate(robot, state.champions, 300).tolist(),
                     state.restarts.tolist()))
    for k, population in enumerate(run.populations):
        recorded = [(s.best_fitness, s.mean_fitness, s.min_fitness, s.best_distance, s.restarts)
                    for s in population.stats[1:]]
        assert recorded == [tuple(column[k] for column in row) for row in rows]
        assert population.rng_state == generators[k].bit_generator.state
    assert sum(run.state.restarts) > 0 if config is RESTLESS else not run.state.restarts.any()
    assert _same(run.state.genomes, state.genomes) and _same(run.state.champions, state.champions)


def test_advancing_many_generations_keeps_every_snapshot_and_an_interrupt_keeps_the_work_done():
    import os
    import signal
    import threading

    robot = default_robot()
    config = Config(population=12, generations=25, snapshots=(5, 25))
    stepwise = Run.start(robot, config, [1])
    for _ in range(10):
        stepwise.advance()
    at_once = Run.start(robot, config, [1])
    at_once.advance(10)
    assert sorted(at_once.populations[0].snapshots) == [5]
    assert checkpoint.dumps(at_once) == checkpoint.dumps(stepwise)
    # A Ctrl-C during a chunk stops the run after that chunk, committed, not before it.
    run = Run.start(robot, Config(population=600, generations=25, snapshots=(25,)), [1])   # ~0.5 s a chunk
    timer = threading.Timer(0.05, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        run.advance(20)
        timer.join()
    assert run.generation == 20
