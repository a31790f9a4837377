import numpy as np
import pytest

from cga import checkpoint
from cga.evolution import Config, init, step
from cga.run import Run
from cga.streams import Streams
from sim.robot import default_robot
from tests.robots import random_robot

SMALL = Config(population=12, generations=25, snapshots=(5, 25))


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
])
def test_config_rejects_bad_values(change, words):
    with pytest.raises(ValueError, match=words.replace("(", r"\(").replace(")", r"\)")):
        Config(**change)


def test_config_json_round_trip():
    config = Config(population=10, generations=30, snapshots=(10, 30), selection="tournament")
    assert Config.from_json(config.to_json()) == config
    with pytest.raises(ValueError, match="unknown"):
        Config.from_json({**config.to_json(), "colour": 1})


def test_same_seed_same_run_and_populations_independent_of_company():
    robot = random_robot(np.random.default_rng(5))
    alone = Run.start(robot, SMALL, [8]).run()
    again = Run.start(robot, SMALL, [8]).run()
    together = Run.start(robot, SMALL, [7, 8, 9]).run()
    assert alone.populations[0].stats == again.populations[0].stats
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


def test_checkpoint_resume_continues_identically():
    robot = default_robot()
    whole = Run.start(robot, SMALL, [2, 3]).run()
    part = Run.start(robot, SMALL, [2, 3])
    for _ in range(11):
        part.advance()
    resumed, _ = checkpoint.loads(checkpoint.dumps(part), robot)
    resumed.run()
    assert checkpoint.dumps(resumed) == checkpoint.dumps(whole)
