"""Parent selection: fitness-proportional stochastic (roulette-wheel) selection, and tournaments.

Both take the fitness of one population (P,) or of several stacked ones (S, P) and return indices into each
population, of shape (count,) or (S, count).
"""

import numpy as np

__all__ = ["proportional", "tournament"]


def _stacked(fitness):
    fitness = np.asarray(fitness, dtype=np.int64)
    if fitness.ndim not in (1, 2) or not fitness.shape[-1]:
        raise ValueError(f"fitness must be a non-empty (P,) or (S, P) array, got shape {fitness.shape}")
    return np.atleast_2d(fitness), fitness.ndim == 1


def proportional(fitness, count, rng, scaling="sigma"):
    """``count`` parent indices per population, drawn with probability proportional to scaled fitness.

    Fitness may be negative (a robot can move backwards), so it is scaled first. ``"sigma"`` (Forrest's sigma
    scaling): weight ``max(1 + (f - mean) / (2 sigma), 0.1)``, so the pressure does not depend on how bad the
    worst individual is. ``"window"``: weight ``f - min + 1``. A population of equals is drawn uniformly.
    """
    stacked, single = _stacked(fitness)
    populations, size = stacked.shape
    if scaling not in ("sigma", "window"):
        raise ValueError(f"scaling must be 'sigma' or 'window', got {scaling!r}")
    if scaling == "sigma":
        mean = stacked.mean(axis=1, keepdims=True)
        sigma = stacked.std(axis=1, keepdims=True)
        weights = np.maximum(1 + (stacked - mean) / np.where(sigma > 0, 2 * sigma, 1), 0.1)
    else:
        weights = stacked - stacked.min(axis=1, keepdims=True) + 1
    wheel = np.cumsum(weights, axis=1)
    # One search for all populations: population k's wheel, scaled to (0, 1], is shifted to (k, k + 1].
    offsets = np.arange(populations)[:, None]
    wheels = (wheel / wheel[:, -1:] + offsets).ravel()
    spins = (rng.random((populations, count)) + offsets).ravel()
    chosen = np.searchsorted(wheels, spins, side="right").reshape(populations, count) - offsets * size
    chosen = np.clip(chosen, 0, size - 1)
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
