"""Parent selection: fitness-proportional stochastic selection (roulette wheel or stochastic universal
sampling), and tournaments.

Both take the fitness of one population (P,) or of several stacked ones (S, P) and return indices into each
population, of shape (count,) or (S, count).
"""

import numpy as np

__all__ = ["proportional", "tournament", "universal"]


def _stacked(fitness):
    fitness = np.asarray(fitness, dtype=np.int64)
    if fitness.ndim not in (1, 2) or not fitness.shape[-1]:
        raise ValueError(f"fitness must be a non-empty (P,) or (S, P) array, got shape {fitness.shape}")
    return np.atleast_2d(fitness), fitness.ndim == 1


def _wheels(stacked, scaling, sigma_factor):
    """Each population's scaled-fitness wheel, cumulative and normalised to end at 1, shape (S, P)."""
    if scaling not in ("sigma", "window"):
        raise ValueError(f"scaling must be 'sigma' or 'window', got {scaling!r}")
    if scaling == "sigma":
        mean = stacked.mean(axis=1, keepdims=True)
        sigma = stacked.std(axis=1, keepdims=True)
        weights = np.maximum(1 + (stacked - mean) / np.where(sigma > 0, sigma_factor * sigma, 1), 0.1)
    else:
        weights = stacked - stacked.min(axis=1, keepdims=True) + 1
    wheel = np.cumsum(weights, axis=1)
    return wheel / wheel[:, -1:]


def _spin(wheels, points):
    """Indices where ``points`` (S, count) in [0, 1) fall on each population's wheel."""
    populations, size = wheels.shape
    # One search for all populations: population k's wheel, in (0, 1], is shifted to (k, k + 1].
    offsets = np.arange(populations)[:, None]
    chosen = np.searchsorted((wheels + offsets).ravel(), (points + offsets).ravel(), side="right")
    return np.clip(chosen.reshape(populations, -1) - offsets * size, 0, size - 1)


def proportional(fitness, count, rng, scaling="sigma", sigma_factor=1.0):
    """``count`` parent indices per population, drawn with probability proportional to scaled fitness.

    Fitness may be negative (a robot can move backwards), so it is scaled first. ``"sigma"`` (sigma scaling):
    weight ``max(1 + (f - mean) / (sigma_factor * sigma), 0.1)``, so the pressure does not depend on how bad
    the worst individual is. ``"window"``: weight ``f - min + 1``. A population of equals is drawn uniformly.
    """
    stacked, single = _stacked(fitness)
    wheels = _wheels(stacked, scaling, sigma_factor)
    chosen = _spin(wheels, rng.random((stacked.shape[0], count)))
    return chosen[0] if single else chosen


def universal(fitness, count, rng, scaling="sigma", sigma_factor=1.0):
    """Stochastic universal sampling (Baker 1987): the wheel of :func:`proportional` spun once with
    ``count`` equally spaced pointers, then the chosen parents shuffled.

    Each individual is chosen as often as its expected share of ``count``, rounded up or down: the same
    probabilities as the roulette wheel without its sampling noise (drift), which in a population of 64
    loses good material by chance.
    """
    stacked, single = _stacked(fitness)
    wheels = _wheels(stacked, scaling, sigma_factor)
    draws = rng.random((stacked.shape[0], count + 1))
    chosen = _spin(wheels, (draws[:, :1] + np.arange(count)) / count)
    order = np.argsort(draws[:, 1:], axis=1, kind="stable")
    chosen = np.take_along_axis(chosen, order, axis=1)
    return chosen[0] if single else chosen


def tournament(fitness, count, rng, size=2):
    """``count`` parent indices per population, each the fittest of ``size`` drawn uniformly (ties: first)."""
    if size < 1:
        raise ValueError(f"tournament size must be >= 1, got {size}")
    stacked, single = _stacked(fitness)
    contenders = rng.integers(0, stacked.shape[1], size=(stacked.shape[0], count, size))
    scores = np.take_along_axis(stacked[:, None, :], contenders.reshape(stacked.shape[0], 1, -1), axis=2)
    winners = np.take_along_axis(contenders, scores.reshape(contenders.shape).argmax(axis=2)[..., None], axis=2)
    return winners[0, :, 0] if single else winners[..., 0]
