"""Parent selection: fitness-proportional stochastic selection (roulette wheel or stochastic universal
sampling), and tournaments.

Each takes the fitness of one population (P,) or of several stacked ones (S, P) and returns indices into each
population, of shape (count,) or (S, count). Each draws its uniforms with one call and selects in a compiled
loop, :func:`select`, which the compiled generations (:mod:`cga.compiled`) also call on a block of uniforms
drawn ahead.
"""

import numba
import numpy as np

from .config import SCALINGS, SELECTIONS

__all__ = ["METHODS", "SCALINGS", "proportional", "select", "tournament", "uniforms_needed", "universal"]

#: Selection methods and proportional scalings (:mod:`cga.config` names them); :func:`select` numbers the
#: methods by their place in :data:`METHODS`.
METHODS = SELECTIONS


def uniforms_needed(method, count, tournament_size=2):
    """How many uniforms per population :func:`select` takes for ``count`` parents."""
    return {"proportional": count, "universal": count + 1, "tournament": count * tournament_size}[method]


@numba.njit(cache=True)
def _wheel(fitness, sigma, sigma_factor):
    """The scaled-fitness wheel of one population, cumulative and normalised to end at 1."""
    size = fitness.shape[0]
    weights = np.empty(size)
    if sigma:
        mean = 0.0
        for f in fitness:
            mean += f
        mean /= size
        spread = 0.0
        for f in fitness:
            spread += (f - mean) ** 2
        spread = np.sqrt(spread / size)
        scale = sigma_factor * spread if spread > 0 else 1.0
        for i in range(size):
            weights[i] = max(1 + (fitness[i] - mean) / scale, 0.1)
    else:
        least = fitness.min()
        for i in range(size):
            weights[i] = fitness[i] - least + 1
    wheel = np.cumsum(weights)
    return wheel / wheel[-1]


@numba.njit(cache=True)
def _spin(wheel, point):
    """The individual whose slice of ``wheel`` holds ``point`` in [0, 1)."""
    return min(np.searchsorted(wheel, point, side="right"), wheel.shape[0] - 1)


@numba.njit(cache=True)
def select(fitness, uniforms, count, method, sigma, sigma_factor, tournament_size, out):
    """``count`` parents of one population into ``out`` from its ``uniforms`` (:func:`uniforms_needed`);
    ``method`` indexes :data:`METHODS`, ``sigma`` chooses sigma scaling (else window)."""
    size = fitness.shape[0]
    if method == 2:
        for n in range(count):
            best = -1
            for k in range(tournament_size):
                contender = min(np.int64(uniforms[n * tournament_size + k] * size), size - 1)
                if best < 0 or fitness[contender] > fitness[best]:
                    best = contender
            out[n] = best
        return out
    wheel = _wheel(fitness, sigma, sigma_factor)
    if method == 0:
        for n in range(count):
            out[n] = _spin(wheel, uniforms[n])
        return out
    chosen = np.empty(count, dtype=np.int64)
    for n in range(count):
        chosen[n] = _spin(wheel, (uniforms[0] + n) / count)
    order = np.argsort(uniforms[1:count + 1], kind="mergesort")
    for n in range(count):
        out[n] = chosen[order[n]]
    return out


def _selected(method, fitness, count, rng, scaling="sigma", sigma_factor=1.0, tournament_size=2):
    fitness = np.asarray(fitness, dtype=np.int64)
    if fitness.ndim not in (1, 2) or not fitness.shape[-1]:
        raise ValueError(f"fitness must be a non-empty (P,) or (S, P) array, got shape {fitness.shape}")
    if scaling not in SCALINGS:
        raise ValueError(f"scaling must be 'sigma' or 'window', got {scaling!r}")
    stacked = np.atleast_2d(fitness)
    uniforms = rng.random((stacked.shape[0], uniforms_needed(method, count, tournament_size)))
    out = np.empty((stacked.shape[0], count), dtype=np.int64)
    for k in range(stacked.shape[0]):
        select(stacked[k], uniforms[k], count, METHODS.index(method), scaling == "sigma", float(sigma_factor),
               tournament_size, out[k])
    return out[0] if fitness.ndim == 1 else out


def proportional(fitness, count, rng, scaling="sigma", sigma_factor=1.0):
    """``count`` parent indices per population, drawn with probability proportional to scaled fitness.

    Fitness may be negative (a robot can move backwards), so it is scaled first. ``"sigma"`` (sigma scaling):
    weight ``max(1 + (f - mean) / (sigma_factor * sigma), 0.1)``, so the pressure does not depend on how bad
    the worst individual is. ``"window"``: weight ``f - min + 1``. A population of equals is drawn uniformly.
    """
    return _selected("proportional", fitness, count, rng, scaling, sigma_factor)


def universal(fitness, count, rng, scaling="sigma", sigma_factor=1.0):
    """Stochastic universal sampling (Baker 1987): the wheel of :func:`proportional` spun once with
    ``count`` equally spaced pointers, then the chosen parents shuffled.

    Each individual is chosen as often as its expected share of ``count``, rounded up or down: the same
    probabilities as the roulette wheel without its sampling noise (drift), which in a population of 64
    loses good material by chance.
    """
    return _selected("universal", fitness, count, rng, scaling, sigma_factor)


def tournament(fitness, count, rng, size=2):
    """``count`` parent indices per population, each the fittest of ``size`` drawn uniformly (ties: first)."""
    if size < 1:
        raise ValueError(f"tournament size must be >= 1, got {size}")
    return _selected("tournament", fitness, count, rng, tournament_size=size)
