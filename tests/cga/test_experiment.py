"""The paper's experiment itself: 5 populations x 64 x 2000 generations on the default robot (a few seconds)."""

import pytest
from gaitkit.cga.expansion import expand
from gaitkit.cga.experiment import experiment_document, run_paper_experiment
from gaitkit.sim.model import distance, fitness
from gaitkit.sim.robot import default_robot
from gaitkit.sim.sequence import ActivationSequence


@pytest.fixture(scope="module")
def paper():
    return run_paper_experiment(default_robot())


def test_figure_4_is_computed_from_the_snapshots(paper):
    robot = default_robot()
    assert [p.seed for p in paper.populations] == [0, 1, 2, 3, 4]
    means = paper.mean_distance_cm()
    assert list(means) == [100, 200, 500, 1000, 2000]
    for generation, mean in means.items():
        snapshots = [p.snapshots[generation] for p in paper.populations]
        for snapshot in snapshots:
            sequence = expand(snapshot.chromosome)
            assert snapshot.fitness == fitness(robot, sequence)
            assert snapshot.distance == distance(robot, sequence)
        assert mean == pytest.approx(sum(s.distance for s in snapshots) / 5 / 6000)
    for population in paper.populations:
        best = [s.best_fitness for s in population.stats]
        assert len(best) == 2001 and best == sorted(best)   # the champion's: never lost, also over restarts
    # Every population improves on its random start and ends within 1 % of the tripod's 250.5 cm, or beyond.
    tripod = distance(robot, ActivationSequence((), (0x969,) * 3 + (0x696,) * 3))
    assert all(p.snapshots[2000].distance > p.stats[0].best_distance for p in paper.populations)
    assert all(p.snapshots[2000].distance >= 0.99 * tripod for p in paper.populations)
    document = experiment_document(paper, "test")
    assert [p["tripod"] for p in document["populations"]] == paper.tripods_in_nature()
    assert [p["class"] for p in document["populations"]] == paper.classes()
    assert [p["restarts"] for p in document["populations"]] == [p.stats[-1].restarts for p in paper.populations]


def test_four_of_five_populations_end_in_a_tripod_in_nature(paper):
    # The paper: five of five. On gaitkit's model, population 2 ends in a 252.0 cm gait whose support triples do
    # not alternate as the paper's tripod's do (docs/cga.md).
    assert sum(paper.tripods_in_nature()) >= 4
    assert all(p.stats[-1].restarts > 0 for p in paper.populations)
    # Every tripod in nature is of gait class tripod or "other" (a tripod whose halves stand unequally long),
    # never a ripple or a wave; most are of both.
    classes = paper.classes()
    assert set(classes) <= {"tripod", "other"} and classes.count("tripod") >= 3
