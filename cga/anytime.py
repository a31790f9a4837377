"""Anytime learning: the true robot walks the best gaits now and then, and the model is refitted to its walks.

Ours, after the paper authors' later "punctuated anytime learning" (Parker): the CGA evolves on the model as
always; every :attr:`Learner.every` generations a *round* takes the :attr:`Learner.tests` fittest distinct
gaits of the population (the champion first) that the true robot has not walked yet, has the true robot walk
each for :data:`WALK_ACTIVATIONS` (the fitness's length), and refits the model's rates to the last
:data:`WINDOW` walks with :func:`sim.calibration.fit`, warm-started from the previous round's fit (the prior
still pulls toward the robot file the run started from). The run goes on on the refitted model: the switch
takes effect at the start of the next chunk (:meth:`cga.run.Run.retarget`), so the state of a round's
generation, its statistics and its snapshot stay on the model they were evaluated on, and a checkpoint holds
state and round together.

The true robot is anything with ``walk(labelled, activations)`` returning one
:class:`~sim.measurements.Walk` per ``(label, sequence)``: the physics stand-in
(:class:`sim.physics.walker.PhysicsWalker`), a person with a tape measure (``gaitkit evolve --anytime-robot
ask``), a robot on a motion-capture floor.

Every random choice of a round (the fit's CMA-ES draws) comes from a Generator of its own seeded from the run's
seed, the stream :data:`STREAM` and the round's generation: the populations' own streams are untouched, and a
resumed run replays any round it had not finished exactly.
"""

import math
from dataclasses import dataclass

import numpy as np
from gaitkit.sim import calibration
from gaitkit.sim.errors import DeviceError, InputError
from gaitkit.sim.measurements import Walk, walk_problem
from gaitkit.sim.model import FITNESS_ACTIVATIONS
from gaitkit.sim.sequence import ActivationSequence

from .expansion import expand

__all__ = ["DEFAULT_EVERY", "DEFAULT_TESTS", "MAX_EVERY", "MAX_TESTS", "PRIOR", "REFIT_EVALUATIONS", "STREAM",
           "WALK_ACTIVATIONS", "WINDOW", "AnytimeError", "Learner", "Round"]

#: Generations between rounds, and gaits walked per round, by default: 10 true-robot walks per 100 generations.
DEFAULT_EVERY = 100
DEFAULT_TESTS = 10
#: The largest settings a learner takes: a round per 10^7 generations at the least, 1000 walks a round.
MAX_EVERY = 10_000_000
MAX_TESTS = 1000
#: The refit's budget of candidate models (it starts from the last fit: docs/calibration.md measures it).
REFIT_EVALUATIONS = 400
#: Walks the refit sees: the latest, since the population (and the model's errors that matter) moves on.
WINDOW = 60
#: The refit's prior weight (sim.calibration.fit's ``prior``): 25 times calibrate's. A round's walks are gaits
#: of one converged population, much alike, which determine few of the 24 rates; under calibrate's weak prior
#: the others wander, and evolution exploits the wandering (docs/calibration.md measures both).
PRIOR = 100.0
#: Activations each gait is walked for: the fitness's, so a walk measures what the CGA maximises.
WALK_ACTIVATIONS = FITNESS_ACTIVATIONS
#: The SeedSequence key of the rounds' random stream: ``[seed, STREAM, generation]``.
STREAM = 1501


class AnytimeError(ValueError):
    """A learner's settings or recorded rounds that cannot be used: ``field`` names which, ``problem`` why."""

    def __init__(self, field, problem):
        super().__init__(f"{field}: {problem}")
        self.field = field
        self.problem = problem


@dataclass(frozen=True)
class Round:
    """One round: what the true robot walked at ``generation``, what the model in force had predicted for each
    walk, and the model fitted after it."""

    generation: int
    walks: tuple            #: :class:`~sim.measurements.Walk` per gait walked, fittest first
    predicted: tuple        #: per walk, the model's (distance cm, lateral cm, heading deg) before the refit
    values: tuple           #: the fitted model's value of each of the learner's space's names
    fit_seed: int           #: the refit's CMA-ES seed (0: no walks, no refit)
    loss: float             #: the refit's loss on its window, prior term included (cm^2; NaN: no refit)

    def error_cm(self):
        """Mean |model - true| distance of this round's walks, predicted before they were walked (out of
        sample: the model had never seen them); None for a round that walked nothing."""
        return calibration.mean_distance_error(self.predicted, self.walks)

    def best_walk(self):
        """The walk that went farthest on the true robot, or None."""
        return max(self.walks, key=lambda w: w.distance_cm, default=None)


class Learner:
    """The anytime learner of one run: its settings, the true robot's walker and the rounds so far."""

    def __init__(self, start, walker, seed, every=DEFAULT_EVERY, tests=DEFAULT_TESTS,
                 evaluations=REFIT_EVALUATIONS, window=WINDOW, truth=None, rounds=(), prior=None,
                 activations=WALK_ACTIVATIONS):
        for name, value, low, high in (("seed", seed, 0, None), ("every", every, 1, MAX_EVERY),
                                       ("tests", tests, 1, MAX_TESTS), ("evaluations", evaluations, 1, None),
                                       ("window", window, 1, None), ("activations", activations, 1, None)):
            if isinstance(value, bool) or not isinstance(value, int) or value < low:
                raise AnytimeError(name, f"must be an integer of at least {low}, got {value!r}")
            if high is not None and value > high:
                raise AnytimeError(name, f"must be at most {high}, got {value!r}")
        if not callable(getattr(walker, "walk", None)):
            raise AnytimeError("walker", f"must have a walk(labelled, activations) method, got {walker!r}")
        if truth is not None and not isinstance(truth, dict):
            raise AnytimeError("truth", f"must be a dict, got {truth!r}")
        self.start = start          #: the robot file the run started from (the prior's centre)
        self.walker = walker
        self.seed = seed
        self.every, self.tests, self.evaluations, self.window = every, tests, evaluations, window
        self.activations = activations      #: each walk's length
        self.truth = truth or {}    #: what the true robot is, as output files record it
        if prior is not None and (isinstance(prior, bool) or not isinstance(prior, (int, float))
                                  or not math.isfinite(prior) or prior < 0):
            raise AnytimeError("prior", f"must be a finite number of at least 0, got {prior!r}")
        self.prior = PRIOR if prior is None else float(prior)
        self.space = calibration.Space.of(start, "rates")
        self.rounds = tuple(rounds)
        #: The walks of a round not finished yet, as ``(generation, walks)``: a checkpoint keeps them, so a
        #: person's measurements typed before a Ctrl-C are not asked for again.
        self.partial = None
        #: Called after each walk (the command line writes a checkpoint there), and with each finished round.
        self.on_walk = None
        self.on_round = None

    def model_at(self, generation):
        """The model the state of ``generation`` was evaluated on: the fit of the last round before it."""
        earlier = [r for r in self.rounds if r.generation < generation]
        return self.space.robot_with(earlier[-1].values) if earlier else self.start

    @property
    def robot(self):
        """The model after every round so far (the run's next chunks evolve on it)."""
        return self.space.robot_with(self.rounds[-1].values) if self.rounds else self.start

    def walks(self):
        """Every walk of the rounds so far, in order."""
        return [w for r in self.rounds for w in r.walks]

    def start_values(self):
        """The values of the robot file the run started from, in the learner's space."""
        return tuple(self.space.rounded(np.zeros(len(self.space.names))))

    def changed(self, k):
        """True if round ``k`` changed the model: a round that walked nothing, or whose refit came back to the
        values in force, leaves the run as it was (its stall counts too, so restarts still come)."""
        before = self.rounds[k - 1].values if k > 0 else self.start_values()
        return self.rounds[k].values != before

    def due(self, run):
        """True if ``run``'s generation is one of a round (every :attr:`every` and the last) not played yet."""
        g = run.generation
        return g > 0 and (g % self.every == 0 or run.done) and not (self.rounds and self.rounds[-1].generation >= g)

    def resume(self, run):
        """Point a run loaded at its checkpoint's generation at the model its next chunk evolves on, after
        checking that a round at that generation walked exactly the gaits :meth:`play` picks from its state
        (raises :class:`AnytimeError`)."""
        if self.rounds and self.rounds[-1].generation == run.generation:
            last = self.rounds[-1]
            picked = [s.activations(self.activations) for _, s in self._pick(run, self.rounds[:-1])]
            if [w.sequence.activations(self.activations) for w in last.walks] != picked:
                raise AnytimeError(f"anytime.rounds[{len(self.rounds) - 1}].walks",
                                   "are not the gaits the round picks from the checkpoint's population")
            if self.changed(len(self.rounds) - 1):
                run.retarget(self.robot)

    def pick(self, run):
        """``(label, sequence)`` of the up to :attr:`tests` fittest distinct gaits of population 0 not walked
        before: its champion first, then its individuals by fitness (the first of equals first)."""
        return self._pick(run, self.rounds)

    def _pick(self, run, rounds):
        state = run.state
        walked = {tuple(w.sequence.activations(self.activations)) for r in rounds for w in r.walks}
        order = np.argsort(-state.fitness[0], kind="stable")
        candidates = [("champion", state.champions.chromosome(0))]
        candidates += [(f"individual {int(i)}", state.genomes.chromosome(int(i))) for i in order]
        picked = []
        for name, chromosome in candidates:
            sequence = expand(chromosome)
            played = tuple(sequence.activations(self.activations))
            if played not in walked:
                walked.add(played)
                picked.append((f"generation {run.generation} {name}", sequence))
                if len(picked) == self.tests:
                    break
        return picked

    def play(self, run):
        """The round at ``run``'s generation: walk, predict, refit, and retarget the run."""
        picked = self.pick(run)
        done = list(self.partial[1]) if self.partial and self.partial[0] == run.generation else []
        # Only walks of the gaits this round picks (it picks the same ones again after a resume).
        if [w.sequence.activations(self.activations) for w in done] != \
                [s.activations(self.activations) for _, s in picked[:len(done)]]:
            done = []
        for label, sequence in picked[len(done):]:
            done.append(self._walked(label, sequence, self.walker.walk([(label, sequence)], self.activations)))
            self.partial = (run.generation, tuple(done))
            if self.on_walk is not None:
                self.on_walk()
        walks = tuple(done)
        predicted = calibration.predict(run.robot, list(walks)) if walks else np.zeros((0, 3))
        previous = self.rounds[-1].values if self.rounds else None
        if walks:
            result = self._fit(run.generation, self.walks() + list(walks), previous)
            values, fit_seed, loss = result.values, result.seed, result.loss
        else:
            values = previous or self.start_values()
            fit_seed, loss = 0, math.nan
        self.rounds += (Round(run.generation, walks, tuple(map(tuple, predicted.tolist())), tuple(values),
                              fit_seed, float(loss)),)
        self.partial = None
        if self.changed(len(self.rounds) - 1):
            run.retarget(self.robot)
        if self.on_round is not None:
            self.on_round(self.rounds[-1])

    def _walked(self, label, sequence, result):
        """The one :class:`Walk` the walker returned for ``sequence``; :class:`sim.errors.DeviceError` (the true
        robot misbehaved) for anything else: another count, gait or length, or values no tape measures."""
        if not isinstance(result, (list, tuple)) or len(result) != 1 or not isinstance(result[0], Walk):
            raise DeviceError(f"the true robot returned {result!r} for {label}, not one walk")
        walk = result[0]
        if walk.activations != self.activations or \
                walk.sequence.activations(self.activations) != sequence.activations(self.activations):
            raise DeviceError(f"the true robot returned a walk of another gait or length for {label}")
        problem = walk_problem(walk)
        if problem is not None:
            raise DeviceError(f"the true robot's walk of {label}: {problem}")
        return walk

    def summary(self):
        """Per round: its generation, walks so far, the model's distance error on its walks before the refit
        (out of sample) and after it (in sample), and each walk's measured and predicted values."""
        rounds, total = [], 0
        for r in self.rounds:
            total += len(r.walks)
            after = calibration.predict(self.space.robot_with(r.values), list(r.walks)) if r.walks else []
            rounds.append({
                "generation": r.generation, "walks_so_far": total, "model_error_cm": r.error_cm(),
                "refit_error_cm": calibration.mean_distance_error(after, r.walks),
                "best_true_cm": r.best_walk().distance_cm if r.walks else None,
                "walks": [{**_walk_json(w, p), "refitted": list(map(float, a))}
                          for w, p, a in zip(r.walks, r.predicted, after, strict=True)]})
        return rounds

    def fitted_changes(self):
        """``(name, start value, fitted value)`` of every parameter the last fit changed."""
        start = self.start_values()
        values = self.rounds[-1].values if self.rounds else start
        return [(n, a, b) for n, a, b in zip(self.space.names, start, values, strict=True) if a != b]

    # -- the checkpoint's section -------------------------------------------------------------------------

    def check(self, generation, final):
        """Raise :class:`AnytimeError` unless the rounds are what this learner would have played by
        ``generation`` of a run of ``final`` generations: each at a generation it is due at, walking at most
        :attr:`tests` gaits none walked before, with the predictions of the model then in force; and a round at
        ``generation`` itself (whose fit no state was scored on yet) fitted as :meth:`play` fits."""
        seen = set()
        for k, r in enumerate(self.rounds):
            field = f"anytime.rounds[{k}]"
            if r.generation % self.every and r.generation != final:
                raise AnytimeError(f"{field}.generation", f"no round is due at generation {r.generation}")
            if len(r.walks) > self.tests:
                raise AnytimeError(f"{field}.walks", f"holds {len(r.walks)} walks, more than the {self.tests} tests")
            for w in r.walks:
                played = tuple(w.sequence.activations(self.activations))
                if played in seen:
                    raise AnytimeError(f"{field}.walks", "walks a gait walked before")
                seen.add(played)
            if r.walks and not np.array_equal(np.array(r.predicted),
                                              calibration.predict(self.model_at(r.generation), list(r.walks))):
                raise AnytimeError(f"{field}.walks", "predicted is not what the model in force predicts")
            if not r.walks and (self.changed(k) or r.fit_seed != 0 or not math.isnan(r.loss)):
                raise AnytimeError(field, "walked nothing, so it must keep the model in force and hold no fit")
            if r.walks and not r.loss >= 0:
                raise AnytimeError(f"{field}.loss", f"must be a refit's loss (at least 0), got {r.loss!r}")
        if self.rounds and self.rounds[-1].generation == generation and self.rounds[-1].walks:
            last, earlier = self.rounds[-1], self.rounds[:-1]
            refit = self._fit(generation, [w for r in earlier for w in r.walks] + list(last.walks),
                              earlier[-1].values if earlier else None)
            if (tuple(refit.values), refit.seed, float(refit.loss)) != (last.values, last.fit_seed, last.loss):
                raise AnytimeError(f"anytime.rounds[{len(self.rounds) - 1}].values", "are not the round's fit")

    def _fit(self, generation, walks, previous):
        rng = np.random.default_rng([self.seed, STREAM, generation])
        return calibration.fit(self.start, walks[-self.window:], rng, evaluations=self.evaluations, start=previous,
                               prior=self.prior)

    def to_json(self):
        """The checkpoint's ``anytime`` section (:meth:`from_json` reads it back)."""
        data = {"truth": self.truth, "every": self.every, "tests": self.tests, "evaluations": self.evaluations,
                "window": self.window, "prior": self.prior, "activations": self.activations,
                "space": list(self.space.names),
                "rounds": [_round_json(r) for r in self.rounds]}
        if self.partial is not None:
            data["partial"] = {"generation": self.partial[0],
                               "walks": [_walk_json(w, None) for w in self.partial[1]]}
        return data

    @classmethod
    def from_json(cls, data, start, walker, seed, generation):
        """The learner a checkpoint recorded, its rounds checked (up to ``generation``, in order, each fitted
        value within the fit's range); raises :class:`AnytimeError` naming the field."""
        if not isinstance(data, dict):
            raise AnytimeError("anytime", "must be an object")
        settings = ("every", "tests", "evaluations", "window", "prior", "activations")
        missing = [k for k in settings if k not in data]
        if missing:
            raise AnytimeError(f"anytime.{missing[0]}", "is missing")
        try:
            learner = cls(start, walker, seed, **{k: data[k] for k in settings}, truth=data.get("truth"))
        except AnytimeError as exc:
            raise AnytimeError(f"anytime.{exc.field}", exc.problem) from None
        if data.get("space") != list(learner.space.names):
            raise AnytimeError("anytime.space", "names other parameters than this robot's rates")
        rounds, last = [], 0
        if not isinstance(data.get("rounds"), list):
            raise AnytimeError("anytime.rounds", "must be a list")
        for k, item in enumerate(data["rounds"]):
            rounds.append(_round(item, f"anytime.rounds[{k}]", learner.space, learner.activations))
            if not last < rounds[-1].generation <= generation:
                raise AnytimeError(f"anytime.rounds[{k}].generation", f"must lie in {last + 1}..{generation}, "
                                                                     f"got {rounds[-1].generation}")
            last = rounds[-1].generation
        learner.rounds = tuple(rounds)
        if "partial" in data:
            partial = data["partial"]
            if not isinstance(partial, dict) or partial.get("generation") != generation \
                    or not isinstance(partial.get("walks"), list):
                raise AnytimeError("anytime.partial", f"must be the walks of a round at generation {generation}")
            walks = [_walk(w, f"anytime.partial.walks[{k}]", learner.activations, predicted=False)[0]
                     for k, w in enumerate(partial["walks"])]
            learner.partial = (generation, tuple(walks))
        return learner


def _walk_json(walk, predicted):
    data = {"label": walk.label, "sequence": walk.sequence.marked(), "activations": walk.activations,
            "measured": list(walk.measured())}
    if predicted is not None:
        data["predicted"] = list(predicted)
    return data


def _round_json(r):
    return {"generation": r.generation, "walks": [_walk_json(w, p) for w, p in zip(r.walks, r.predicted, strict=True)],
            "values": list(r.values), "fit_seed": r.fit_seed, "loss": None if math.isnan(r.loss) else r.loss}


def _number(value, field, optional=False):
    if value is None and optional:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise AnytimeError(field, f"must be a finite number, got {value!r}")
    return float(value)


def _walk(item, name, activations, predicted=True):
    if not isinstance(item, dict) or item.get("activations") != activations:
        raise AnytimeError(name, f"must be an object of a walk of {activations} activations")
    try:
        sequence = ActivationSequence.from_marked(item.get("sequence"), "checkpoint", f"{name}.sequence")
    except InputError as exc:
        raise AnytimeError(exc.field or f"{name}.sequence", exc.problem) from None
    measured, model = item.get("measured"), item.get("predicted") if predicted else [0, 0, 0]
    if not (isinstance(measured, list) and len(measured) == 3 and isinstance(model, list) and len(model) == 3):
        raise AnytimeError(name, "measured and predicted must be lists of 3 numbers")
    if not isinstance(item.get("label", ""), str):
        raise AnytimeError(f"{name}.label", f"must be a string, got {item.get('label')!r}")
    d, lateral, heading = (_number(v, f"{name}.measured[{i}]", i > 0) for i, v in enumerate(measured))
    walk = Walk(sequence, activations, d, lateral, heading, item.get("label", ""))
    problem = walk_problem(walk)
    if problem is not None:
        raise AnytimeError(f"{name}.measured", problem)
    return walk, tuple(_number(v, f"{name}.predicted[{i}]") for i, v in enumerate(model))


def _round(item, field, space, activations):
    if not isinstance(item, dict):
        raise AnytimeError(field, "must be an object")
    generation = item.get("generation")
    if isinstance(generation, bool) or not isinstance(generation, int):
        raise AnytimeError(f"{field}.generation", f"must be an integer, got {generation!r}")
    walks, predicted = [], []
    if not isinstance(item.get("walks"), list):
        raise AnytimeError(f"{field}.walks", "must be a list")
    for k, w in enumerate(item["walks"]):
        walk, model = _walk(w, f"{field}.walks[{k}]", activations)
        walks.append(walk)
        predicted.append(model)
    values = item.get("values")
    if not isinstance(values, list) or len(values) != len(space.names) \
            or any(isinstance(v, bool) or not isinstance(v, int) or not 1 <= v <= 10 ** 9 for v in values):
        raise AnytimeError(f"{field}.values", f"must be {len(space.names)} integers of 1 to 10^9")
    if list(space.rounded(space.coordinates(values))) != values:
        raise AnytimeError(f"{field}.values", "lie outside the fit's range")
    fit_seed = item.get("fit_seed")
    if isinstance(fit_seed, bool) or not isinstance(fit_seed, int) or fit_seed < 0:
        raise AnytimeError(f"{field}.fit_seed", f"must be a non-negative integer, got {fit_seed!r}")
    loss = _number(item.get("loss"), f"{field}.loss", optional=True)
    return Round(generation, tuple(walks), tuple(predicted), tuple(values), fit_seed,
                 math.nan if loss is None else loss)
