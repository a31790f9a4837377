"""Anytime learning (cga.anytime): rounds, the model switch, determinism, checkpoints and resume.

The true robot here is the *model* of a robot with leg R2 swinging at half rate (exact and fast); the physics
stand-in is the command line's (tests/gaitkit/test_evolve_anytime.py).
"""

import json

import numpy as np
import pytest
from gaitkit.cga import checkpoint
from gaitkit.cga.anytime import WALK_ACTIVATIONS, Learner
from gaitkit.cga.config import Config
from gaitkit.cga.fitness import evaluate
from gaitkit.cga.run import Run
from gaitkit.sim import calibration
from gaitkit.sim.measurements import Walk
from gaitkit.sim.robot import default_robot

NOMINAL = default_robot()
HALF_R2 = NOMINAL.with_leg(2, rate_back=50, rate_forward=50)
CONFIG = Config(population=16, generations=60, restart_after=0)


class ModelWalker:
    """Walks on the model of ``robot`` and counts what it was asked."""

    def __init__(self, robot=HALF_R2):
        self.robot, self.asked = robot, []

    def walk(self, labelled, activations):
        labelled = list(labelled)
        self.asked.append((activations, [label for label, _ in labelled]))
        stub = [Walk(s, activations, 0.0, label=label) for label, s in labelled]
        predicted = calibration.predict(self.robot, stub)
        return [Walk(w.sequence, activations, *map(float, p), w.label) for w, p in zip(stub, predicted, strict=True)]


def learning_run(seed=3, every=20, tests=4, walker=None, config=CONFIG, evaluations=60):
    run = Run.start(NOMINAL, config, [seed])
    run.learner = Learner(NOMINAL, walker or ModelWalker(), seed, every=every, tests=tests,
                          evaluations=evaluations)
    return run


def test_rounds_come_every_n_generations_and_at_the_end_each_walking_new_gaits():
    walker = ModelWalker()
    run = learning_run(every=25, walker=walker).run()
    assert [r.generation for r in run.learner.rounds] == [25, 50, 60]
    walked = [tuple(w.sequence.activations(WALK_ACTIVATIONS)) for r in run.learner.rounds for w in r.walks]
    assert len(walked) == len(set(walked)) and all(len(r.walks) <= 4 for r in run.learner.rounds)
    assert all(activations == WALK_ACTIVATIONS for activations, _ in walker.asked)
    first = run.learner.rounds[0]
    assert first.walks[0].label == "generation 25 champion"
    # Each walk's prediction is the model in force before its round (the first round's: the nominal model).
    assert np.allclose(first.predicted, calibration.predict(NOMINAL, list(first.walks)))


def test_the_run_evolves_on_the_refitted_model_after_each_round():
    run = learning_run(every=20)
    run.advance(20)
    run.learner.play(run)
    fitted = run.learner.robot
    assert fitted != NOMINAL and run.robot is NOMINAL and run.pending_robot == fitted
    before = run.state
    run.advance(1)
    assert run.robot == fitted and run.pending_robot is None
    assert (run.state.fitness == evaluate(fitted, run.state.genomes).reshape(run.state.fitness.shape)).all()
    # The state of generation 20 (and its statistics) stayed on the model it was evaluated on.
    assert (before.fitness == evaluate(NOMINAL, before.genomes).reshape(before.fitness.shape)).all()
    assert run.learner.model_at(20) is NOMINAL and run.learner.model_at(21) == fitted


def test_refits_move_the_model_toward_the_true_robot():
    run = learning_run(every=20, tests=8, evaluations=300).run()
    walks = [w for r in run.learner.rounds for w in r.walks]
    error = [float(np.abs(calibration.errors(robot, walks)[:, 0]).mean()) for robot in (NOMINAL, run.learner.robot)]
    assert error[1] < 0.5 * error[0], error


def test_a_run_is_deterministic_and_leaves_the_populations_streams_alone():
    first, second = learning_run().run(), learning_run().run()
    assert checkpoint.dumps(first) == checkpoint.dumps(second)
    # The rounds draw from their own stream: generation 0..20 equal a run without learning.
    plain = Run.start(NOMINAL, CONFIG, [3])
    plain.advance(20)
    assert first.populations[0].stats[:21] == plain.populations[0].stats


class _Stop(Exception):
    pass


def _interrupted(run, hook, generation):
    """``run`` run until ``hook`` ("progress": after the chunk that ends at ``generation``, before its round;
    "checkpoint": after that round) stops it there."""
    def stop(current):
        if current.generation == generation and (hook == "progress" or current.learner.rounds[-1:] and
                                                 current.learner.rounds[-1].generation == generation):
            raise _Stop

    with pytest.raises(_Stop):
        run.run(progress=stop if hook == "progress" else None, every=1 if hook == "checkpoint" else None,
                on_checkpoint=stop if hook == "checkpoint" else None)
    return run


@pytest.mark.parametrize(("hook", "generation"), [("progress", 20), ("checkpoint", 20), ("progress", 40),
                                                  ("checkpoint", 60)])
def test_a_resumed_run_ends_as_the_uninterrupted_one(hook, generation):
    whole = learning_run().run()
    part = _interrupted(learning_run(), hook, generation)
    assert part.generation == generation
    text = checkpoint.dumps(part)
    resumed, _ = checkpoint.loads(text, NOMINAL, walker=ModelWalker())
    assert checkpoint.dumps(resumed) == text
    assert checkpoint.dumps(resumed.run()) == checkpoint.dumps(whole)


def test_walks_of_an_unfinished_round_are_kept_and_not_asked_again():
    class Interrupting(ModelWalker):
        def walk(self, labelled, activations):
            if len(self.asked) == 2:
                raise KeyboardInterrupt
            return super().walk(labelled, activations)

    whole = learning_run().run()
    part = learning_run(walker=Interrupting())
    part.advance(20)
    with pytest.raises(KeyboardInterrupt):
        part.learner.play(part)
    assert part.learner.partial[0] == 20 and len(part.learner.partial[1]) == 2 and not part.learner.rounds
    walker = ModelWalker()
    resumed, _ = checkpoint.loads(checkpoint.dumps(part), NOMINAL, walker=walker)
    assert checkpoint.dumps(resumed.run()) == checkpoint.dumps(whole)
    # Only the gaits not walked yet: the round goes on from its third.
    assert walker.asked[0] == (WALK_ACTIVATIONS, [whole.learner.rounds[0].walks[2].label])
    assert sum(len(labels) for _, labels in walker.asked) == sum(len(r.walks) for r in whole.learner.rounds) - 2


def _edited(text, change):
    document = json.loads(text)
    change(document)
    del document["digest"]
    document["digest"] = checkpoint.digest(document)
    return json.dumps(document)


def test_a_checkpoint_of_a_learning_run_is_checked():
    run = learning_run().run()
    text = checkpoint.dumps(run)
    with pytest.raises(checkpoint.CheckpointError, match="needs its true robot"):
        checkpoint.loads(text, NOMINAL)

    def value(document):
        document["anytime"]["rounds"][0]["values"][0] = 10 ** 6

    with pytest.raises(checkpoint.CheckpointError) as error:
        checkpoint.loads(_edited(text, value), NOMINAL, walker=ModelWalker())
    assert error.value.field == "anytime.rounds[0].values"

    def order(document):
        document["anytime"]["rounds"][1]["generation"] = 5

    with pytest.raises(checkpoint.CheckpointError) as error:
        checkpoint.loads(_edited(text, order), NOMINAL, walker=ModelWalker())
    assert error.value.field == "anytime.rounds[1].generation"

    def fitted(document):
        # Another fit in the round before the last: the state's fitness is no longer its model's.
        assert document["anytime"]["rounds"][-2]["values"] != [400, 400, 100, 100] * 6
        document["anytime"]["rounds"][-2]["values"] = [400, 400, 100, 100] * 6

    # (The next round's predictions, made on that model, give it away first; the state's fitness would too.)
    with pytest.raises(checkpoint.CheckpointError, match="predicted is not|fitness"):
        checkpoint.loads(_edited(text, fitted), NOMINAL, walker=ModelWalker())


@pytest.mark.parametrize(("change", "field", "problem"), [
    # The last round's fit, which no state was scored on yet, is fitted again.
    (lambda d: d["anytime"]["rounds"][-1]["values"].__setitem__(0, d["anytime"]["rounds"][-1]["values"][0] + 7),
     "anytime.rounds[2].values", "are not the round's fit"),
    (lambda d: d["anytime"]["rounds"][0]["walks"][0]["predicted"].__setitem__(0, 99.0),
     "anytime.rounds[0].walks", "predicted is not what the model in force predicts"),
    (lambda d: d["anytime"]["rounds"][1]["walks"].extend(d["anytime"]["rounds"][1]["walks"]),
     "anytime.rounds[1].walks", "more than the 4 tests"),
    (lambda d: d["anytime"]["rounds"][1]["walks"].__setitem__(0, d["anytime"]["rounds"][0]["walks"][0]),
     "anytime.rounds[1].walks", "walks a gait walked before"),
    (lambda d: d["anytime"]["rounds"][0].__setitem__("generation", 21), "anytime.rounds[0].generation",
     "no round is due at generation 21"),
    (lambda d: d["anytime"]["rounds"][0]["values"].__setitem__(3, 0), "anytime.rounds[0].values",
     "must be 24 integers of 1 to 10^9"),
    (lambda d: d["anytime"].__setitem__("rounds", 5), "anytime.rounds", "must be a list"),
    (lambda d: d["anytime"]["rounds"][0].__setitem__("walks", None), "anytime.rounds[0].walks", "must be a list"),
])
def test_a_tampered_round_is_named(change, field, problem):
    text = checkpoint.dumps(learning_run().run())
    with pytest.raises(checkpoint.CheckpointError) as error:
        checkpoint.loads(_edited(text, change), NOMINAL, walker=ModelWalker())
    assert (error.value.field, problem in error.value.problem) == (field, True), error.value


def test_a_warm_started_fit_is_never_worse_than_where_it_starts():
    run = learning_run(every=20).run()
    walks = [w for r in run.learner.rounds for w in r.walks]
    start = run.learner.rounds[-1].values
    space = calibration.Space.of(NOMINAL)
    at_start = calibration.fit(NOMINAL, walks, np.random.default_rng(1), evaluations=1, start=start)
    assert tuple(space.rounded(space.coordinates(start))) == tuple(start)
    warm = calibration.fit(NOMINAL, walks, np.random.default_rng(1), evaluations=100, start=start)
    assert warm.loss <= at_start.loss


def test_settings_are_checked_eagerly():
    from gaitkit.cga.anytime import AnytimeError

    with pytest.raises(AnytimeError, match="every: must be an integer of at least 1, got 0"):
        Learner(NOMINAL, ModelWalker(), 0, every=0)
    with pytest.raises(AnytimeError, match="tests: must be at most 1000, got 1001"):
        Learner(NOMINAL, ModelWalker(), 0, tests=1001)


def test_a_round_that_leaves_the_model_as_it_was_leaves_restarts_alone():
    # The true robot is the model itself: no refit changes anything, so the run must restart as a plain run does
    # (a round rescoring an unchanged model used to reset every stall count, and with --every below
    # --restart-after no population ever restarted).
    config = Config(population=16, generations=400, restart_after=60)
    plain = Run.start(NOMINAL, config, [0]).run()
    learning = learning_run(seed=0, every=50, tests=3, walker=ModelWalker(NOMINAL), config=config).run()
    assert not any(learning.learner.changed(k) for k in range(len(learning.learner.rounds)))
    assert plain.state.restarts[0] > 0
    assert learning.state.restarts[0] == plain.state.restarts[0]
    assert (learning.state.genomes.chromosome(0) == plain.state.genomes.chromosome(0))


def _forged(document):
    # A round at the checkpoint's generation that claims to have walked nothing, with a model of its own.
    last = document["anytime"]["rounds"][-1]
    last.update(walks=[], values=[100, 100, 25, 25] * 6, fit_seed=0, loss=None)


@pytest.mark.parametrize(("change", "field", "problem"), [
    (_forged, "anytime.rounds[2]", "walked nothing, so it must keep the model in force"),
    (lambda d: d["anytime"]["rounds"][-1].update(walks=[], fit_seed=0, loss=None), "anytime.rounds[2].walks",
     "are not the gaits the round picks"),
    (lambda d: d["anytime"]["rounds"][0].__setitem__("loss", -5.0), "anytime.rounds[0].loss",
     "must be a refit's loss"),
    (lambda d: d["anytime"]["rounds"][-1].__setitem__("loss", d["anytime"]["rounds"][-1]["loss"] + 1.0),
     "anytime.rounds[2].values", "are not the round's fit"),
    (lambda d: d["anytime"].pop("prior"), "anytime.prior", "is missing"),
    (lambda d: d["anytime"].__setitem__("every", "x"), "anytime.every", "must be an integer"),
    (lambda d: d["anytime"]["rounds"][0]["walks"][0].__setitem__("label", {"a": 1}),
     "anytime.rounds[0].walks[0].label", "must be a string"),
    (lambda d: d["anytime"]["rounds"][0]["walks"][0]["measured"].__setitem__(0, 1e300),
     "anytime.rounds[0].walks[0].measured", "distance_cm must be finite and within"),
    (lambda d: d["anytime"]["rounds"][0]["walks"][0].__setitem__("sequence", ["x"]),
     "anytime.rounds[0].walks[0].sequence", ""),
])
def test_more_tampering_is_named(change, field, problem):
    text = checkpoint.dumps(learning_run().run())
    with pytest.raises(checkpoint.CheckpointError) as error:
        checkpoint.loads(_edited(text, change), NOMINAL, walker=ModelWalker())
    assert (error.value.field, problem in error.value.problem) == (field, True), error.value


class _Returning(ModelWalker):
    def __init__(self, change):
        super().__init__()
        self.change = change

    def walk(self, labelled, activations):
        return self.change(super().walk(labelled, activations), labelled)


@pytest.mark.parametrize(("change", "problem"), [
    (lambda walks, _: [Walk(w.sequence, w.activations, float("nan"), label=w.label) for w in walks],
     "distance_cm must be finite"),
    (lambda walks, _: walks + walks, "not one walk"),
    (lambda walks, _: [], "not one walk"),
    (lambda walks, _: [Walk(w.sequence, w.activations + 1, w.distance_cm, label=w.label) for w in walks],
     "another gait or length"),
    (lambda walks, _: [Walk(type(w.sequence)((), (0x696,)), w.activations, 1.0, label=w.label) for w in walks],
     "another gait or length"),
    (lambda walks, _: [Walk(w.sequence, w.activations, 1.0, 5e9, label=w.label) for w in walks],
     "lateral_cm must be finite and within"),
])
def test_a_true_robot_that_returns_no_measurement_is_a_device_error(change, problem):
    from gaitkit.sim.errors import DeviceError

    run = learning_run(walker=_Returning(change))
    run.advance(20)
    with pytest.raises(DeviceError, match=problem):
        run.learner.play(run)
    assert not run.learner.rounds
