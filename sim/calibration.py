"""Calibration: the model's parameters fitted to measured walks, so that it predicts *this* robot.

A robot file states what a robot should do; a real one has a weak servo, a bent leg, a slippery floor. Given
walks measured on it (:class:`~sim.measurements.Walk`: a gait, how long, how far, how much drift and turn), the
fit searches the model's parameters for those whose predictions match: per leg and direction the four rates
first (``"rates"``), optionally with the body's constants too (``"rates+body"``: centre of mass, contact
tolerance, balance margin, how much a tipped body moves). The optimiser is CMA-ES (the ``cma`` package), seeded
from the caller's numpy Generator, on the logarithm of each rate's ratio to the starting model's (so a halved
and a doubled rate are equally far) and on each body constant's share of its range.

The loss (docs/calibration.md) is the mean squared prediction error over the walks, in centimetres: distance,
lateral drift where measured, and :data:`HEADING_WEIGHT_CM` per degree of heading error where measured, plus a
prior that keeps parameters the walks do not determine where the starting model has them
(:data:`PRIOR_WEIGHT` per unit of squared log-ratio). The model is played by the compiled kernel without its
balance table (each candidate robot is played once); rates are integers, so candidates are rounded, and equal
rounded candidates are evaluated once.
"""

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from .model import heading_degrees, subunits_to_cm

__all__ = ["BODY_PARAMETERS", "FIT_SPACES", "HEADING_WEIGHT_CM", "PRIOR_WEIGHT", "RATE_FIELDS", "RATE_RANGE", "SIGMA",
           "WARM_SIGMA", "Fit", "Space", "errors", "fit", "mean_distance_error", "measured", "predict",
           "summarise"]

#: The per-leg rates fitted, in the robot file's names.
RATE_FIELDS = ("rate_up", "rate_down", "rate_back", "rate_forward")
#: A fitted rate lies within this factor of the starting model's: from a quarter to twice.
RATE_RANGE = (0.25, 2.0)
#: Body constants fitted in the ``"rates+body"`` space: (name, lowest, highest), in the robot file's units.
BODY_PARAMETERS = (("com_x", -400, 400), ("com_y", -400, 400), ("contact_tolerance", 0, 200),
                   ("balance_margin", 0, 400), ("tipped_percent", 0, 100))
FIT_SPACES = ("rates", "rates+body")
#: Centimetres of loss per degree of heading error: a 10-degree miss weighs like a 2 cm one, since a turn is
#: measured less precisely than a distance (and the model's heading is its least certain output).
HEADING_WEIGHT_CM = 0.2
#: The prior's weight (cm^2 per squared log-ratio): halving one rate costs what a 1.7 cm error on every walk does.
#: Stronger priors kept rates the walks do determine from moving (a half-rate leg fitted at 0.8 of nominal);
#: with none, rates the walks do not determine wander to the bounds.
PRIOR_WEIGHT = 4.0


@dataclass(frozen=True)
class Space:
    """The parameters a fit may change, as a vector ``x`` (0 everywhere: the starting robot)."""

    start: object           #: the starting :class:`~sim.robot.Robot`
    names: tuple            #: one name per coordinate, e.g. ``legs[2].rate_back`` or ``body.com_x``
    lower: np.ndarray
    upper: np.ndarray

    @classmethod
    def of(cls, robot, kind="rates"):
        if kind not in FIT_SPACES:
            raise ValueError(f"fit space must be one of {', '.join(FIT_SPACES)}, got {kind!r}")
        names = [f"legs[{leg}].{field}" for leg in range(len(robot.legs)) for field in RATE_FIELDS]
        lower = [math.log(RATE_RANGE[0])] * len(names)
        upper = [math.log(RATE_RANGE[1])] * len(names)
        if kind == "rates+body":
            for name, low, high in _body_ranges(robot):
                value = _body_value(robot, name)
                names.append(f"body.{name}")
                lower.append((low - value) / (high - low))
                upper.append((high - value) / (high - low))
        return cls(robot, tuple(names), np.array(lower), np.array(upper))

    def coordinates(self, values):
        """The ``x`` whose :meth:`rounded` values are ``values`` (a fit's result: where a later fit starts)."""
        x = []
        for name, value in zip(self.names, values, strict=True):
            if name.startswith("legs["):
                leg, field = _leg_field(name)
                x.append(math.log(value / getattr(self.start.legs[leg], field)))
            else:
                field = name.split(".", 1)[1]
                low, high = next((lo, hi) for n, lo, hi in _body_ranges(self.start) if n == field)
                x.append((value - _body_value(self.start, field)) / (high - low))
        return np.clip(np.array(x, dtype=float), self.lower, self.upper)

    def robot_with(self, values):
        """The robot whose parameters are ``values`` (:meth:`rounded`'s integers, one per name)."""
        return _robot_at(self.start, self.names, tuple(values))

    def robot_at(self, x):
        """The robot at ``x`` (rates rounded to integers, at least 1)."""
        return _robot_at(self.start, self.names, tuple(self.rounded(x)))

    def rounded(self, x):
        """``x`` as the integers the robot file holds: per coordinate the value it sets."""
        values = []
        for name, value in zip(self.names, np.clip(np.asarray(x, dtype=float), self.lower, self.upper), strict=True):
            if name.startswith("legs["):
                leg, field = _leg_field(name)
                values.append(max(1, round(getattr(self.start.legs[leg], field) * math.exp(value))))
            else:
                field = name.split(".", 1)[1]
                low, high = next((lo, hi) for n, lo, hi in _body_ranges(self.start) if n == field)
                values.append(round(min(high, max(low, _body_value(self.start, field) + value * (high - low)))))
        return values


def _body_ranges(robot):
    """:data:`BODY_PARAMETERS`, each range widened to hold the robot's own value (a file may hold any)."""
    return [(name, min(low, _body_value(robot, name)), max(high, _body_value(robot, name)))
            for name, low, high in BODY_PARAMETERS]


def _leg_field(name):
    leg, field = name.split(".", 1)
    return int(leg[5:-1]), field


def _body_value(robot, name):
    return getattr(robot, name)


def _robot_at(start, names, values):
    legs = [{} for _ in start.legs]
    body = {}
    for name, value in zip(names, values, strict=True):
        if name.startswith("legs["):
            leg, field = _leg_field(name)
            legs[leg][field] = value
        else:
            body[name.split(".", 1)[1]] = value
    robot = start
    for leg, changes in enumerate(legs):
        if changes:
            robot = robot.with_leg(leg, **changes)
    return dataclasses.replace(robot, digest="", **body) if body else robot


def predict(robot, walks, balance_table=False):
    """The model's (n, 3) distance (cm), lateral drift (cm) and heading change (degrees) of each walk."""
    from .batch import walks as play

    out = np.zeros((len(walks), 3))
    by_length = {}
    for index, walk in enumerate(walks):
        by_length.setdefault(walk.activations, []).append(index)
    for count, rows in by_length.items():
        played = play(robot, np.array([walks[i].sequence.activations(count) for i in rows], dtype=np.int64),
                      balance_table=balance_table)
        for row, (distance, lateral, heading) in zip(rows, played.tolist(), strict=True):
            out[row] = subunits_to_cm(distance), subunits_to_cm(lateral), heading_degrees(heading)
    return out


def measured(walks):
    """(n, 3) measurements with NaN where a walk's lateral drift or heading was not measured."""
    return np.array([[math.nan if v is None else v for v in walk.measured()] for walk in walks], dtype=float)


def errors(robot, walks):
    """(n, 3) model minus measured: distance, lateral (cm), heading (degrees); NaN where not measured."""
    return predict(robot, walks) - measured(walks)


def mean_distance_error(predicted, walks):
    """Mean |predicted - measured| distance (cm) of ``walks`` given their predictions (rows of distance, lateral,
    heading, as :func:`predict` gives them); None for no walks."""
    if not len(walks):
        return None
    return float(np.mean([abs(p[0] - w.distance_cm) for p, w in zip(predicted, walks, strict=True)]))


def summarise(robot, walks):
    """Mean absolute errors (distance, lateral, heading; each over the walks that measured it) and the distance's
    RMS error."""
    error = errors(robot, walks)
    result = {"walks": len(walks)}
    for column, name in enumerate(("distance_cm", "lateral_cm", "heading_deg")):
        values = error[:, column][~np.isnan(error[:, column])]
        result[f"mean_abs_{name}"] = float(np.abs(values).mean()) if len(values) else None
    result["rms_distance_cm"] = float(np.sqrt((error[:, 0] ** 2).mean())) if len(walks) else None
    return result


def _loss_terms(error):
    squared = np.nan_to_num(error, nan=0.0) ** 2
    return squared[:, 0] + squared[:, 1] + HEADING_WEIGHT_CM ** 2 * squared[:, 2]


@dataclass(frozen=True)
class Fit:
    """A finished fit: the fitted robot, where it started, and what the loss was at both."""

    robot: object           #: the fitted :class:`~sim.robot.Robot`
    space: Space
    values: tuple           #: the fitted integer value of each of ``space.names``
    loss_start: float       #: the loss (cm^2) of the starting robot on the fitted walks
    loss: float             #: ... of the fitted robot
    evaluations: int        #: distinct candidate robots played
    seed: int               #: CMA-ES's seed, drawn from the caller's Generator

    def changes(self):
        """``(name, start value, fitted value)`` of every coordinate."""
        start = self.space.rounded(np.zeros(len(self.space.names)))
        return [(n, a, b) for n, a, b in zip(self.space.names, start, self.values, strict=True)]


#: CMA-ES's initial step size, in the coordinates' units (a rate's log-ratio): from the starting robot, and from
#: an earlier fit (``fit(..., start=...)``), where the optimum is expected near.
SIGMA = 0.3
WARM_SIGMA = 0.15


def fit(robot, walks, rng, kind="rates", evaluations=3000, prior=PRIOR_WEIGHT, progress=None, start=None):
    """Fit ``robot``'s parameters (``kind``: one of :data:`FIT_SPACES`) to ``walks`` with CMA-ES.

    ``evaluations`` bounds the candidates CMA-ES asks for (it may finish the generation it is in, so a few more);
    ``progress(done, total, best_loss)`` is called after each of its generations. ``start`` (the ``values`` of an
    earlier :class:`Fit` in the same space) warm-starts the search there, with a smaller step; the prior still
    pulls toward ``robot``, and ``robot`` itself stays a candidate. Deterministic for a Generator's state."""
    import cma

    if not walks:
        raise ValueError("a fit needs at least one measured walk")
    if isinstance(evaluations, bool) or not isinstance(evaluations, int) or evaluations < 1:
        raise ValueError(f"evaluations must be a positive integer, got {evaluations!r}")
    space = Space.of(robot, kind)
    truth = measured(walks)
    cache = {}

    def loss(x):
        values = tuple(space.rounded(x))
        if values not in cache:
            error = predict(_robot_at(robot, space.names, values), walks) - truth
            cache[values] = float(_loss_terms(error).mean())
        return cache[values] + prior * float(np.square(np.clip(x, space.lower, space.upper)).sum())

    seed = int(rng.integers(1, 2 ** 31 - 1))
    draws = np.random.default_rng(seed)
    start_loss = loss(np.zeros(len(space.names)))
    x0 = np.zeros(len(space.names)) if start is None else space.coordinates(start)
    # CMA-ES's normal draws come from a Generator of its own seed: given "seed", cma would reseed numpy's
    # global state (and change every later global draw of the caller).
    strategy = cma.CMAEvolutionStrategy(x0, SIGMA if start is None else WARM_SIGMA, {
        "bounds": [space.lower.tolist(), space.upper.tolist()], "seed": float("nan"),
        "randn": lambda *shape: draws.standard_normal(shape), "maxfevals": evaluations,
        "verbose": -9, "verb_log": 0, "verb_disp": 0})
    best_x, best = np.zeros(len(space.names)), start_loss
    if start is not None and loss(x0) < best:
        best_x, best = x0, loss(x0)
    while not strategy.stop():
        candidates = strategy.ask()
        losses = [loss(x) for x in candidates]
        strategy.tell(candidates, losses)
        # One best-so-far rule: the lowest loss seen, the starting robot included (CMA-ES's own record may be
        # a rounded twin).
        k = int(np.argmin(losses))
        if losses[k] < best:
            best_x, best = np.array(candidates[k]), losses[k]
        if progress is not None:
            progress(min(strategy.countevals, evaluations), evaluations, best)
    values = tuple(space.rounded(best_x))
    return Fit(robot=_robot_at(robot, space.names, values), space=space, values=values, loss_start=start_loss,
               loss=best, evaluations=len(cache), seed=seed)
