import numpy as np
import pytest

from cga import checkpoint
from cga.evolution import Config, State, init, restart, step
from cga.run import Run
from cga.streams import Streams
from sim.robot import default_robot
from tests.robots import random_robot

SMALL = Config(population=12, generations=25, snapshots=(5, 25))
#: Restarts after a few generations without a new champion, so that a short run restarts several times.
RESTLESS = Config(population=12, generations=40, snapshots=(5, 40), restart_after=3)


@pytest.mark.parametrize(("change", "words"), [
    ({"population": 1}, "population must be at least 2, got 1"),
    ({"generations": 0}, "generations must be at least 1, got 0"),
    ({"generations": 50}, "snapshot generation beyond the run of 50 generations, got 100"),
    ({"snapshots": (200, 100)}, "must increase"),
    ({"snapshots": (0,)}, "integers >= 1, got 0"),
    ({"selection": "best"}, "got 'best'"),
    ({"elite": 64}, "elite must lie in 0..population-1, got 64"),
    ({"mutation_rate": 1.5}, "got 1.5"),
    ({"max_repetitions": 0}, "got 0"),
    ({"restart_after": -1}, "restart_after must be 0 (never) or a generation count, got -1"),
])
def test_config_rejects_bad_values(change, words):
    with pytest.raises(ValueError, match=words.replace("(", r"\(").replace(")", r"\)")):
        Config(**change)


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
        from cga.fitness import evaluate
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
    resumed, _ = checkpoint.loads(json.dumps(document), robot)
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
    from cga.fitness import evaluate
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
    from cga.fitness import evaluate
    assert evaluate(robot, state.champions).tolist() == state.champion_fitness.tolist()
    assert state.restarts.sum() >= 2
