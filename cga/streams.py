"""Random streams for populations evolved side by side: each population draws from its own Generator.

:class:`Streams` gives the operators ``random`` and ``integers`` like a ``numpy.random.Generator``. A draw of
``size=(S * n, ...)`` for ``S`` stacked populations gives each population the block it would get alone for
``size=(n, ...)``, so a population evolves identically alone or among others. Each draw takes exactly its
uniforms from each Generator, so a Generator's state after a generation says how far its stream was used;
``integers`` are ``low + floor(u * (high - low))``.
"""

import math

import numpy as np

__all__ = ["Streams"]


class Streams:
    """One ``numpy.random.Generator`` per stacked population; draws split the first axis among them."""

    def __init__(self, generators):
        self.generators = list(generators)
        if not self.generators or not all(isinstance(g, np.random.Generator) for g in self.generators):
            raise TypeError(f"expected a non-empty list of numpy Generators, got {generators!r}")

    def __len__(self):
        return len(self.generators)

    def subset(self, indices):
        """Streams of the populations at ``indices`` alone, drawing from the same Generators."""
        return Streams([self.generators[i] for i in indices])

    def random(self, size):
        """Uniform floats in [0, 1) of shape ``size``; the first axis is split among the populations."""
        size = (size,) if isinstance(size, int | np.integer) else tuple(size)
        populations = len(self.generators)
        if not size or size[0] % populations:
            raise ValueError(f"the first axis must split among {populations} populations, got {size}")
        out = np.empty((populations, math.prod(size) // populations))
        for row, generator in zip(out, self.generators, strict=True):
            generator.random(out=row)
        return out.reshape(size)

    def integers(self, low, high, size):
        """Integers in [low, high) of shape ``size`` (``low``, ``high`` scalars)."""
        return low + (self.random(size) * (high - low)).astype(np.int64)
