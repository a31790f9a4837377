"""Random streams for populations evolved side by side: each population draws from its own Generator.

:class:`Streams` gives the operators ``random`` and ``integers`` like a ``numpy.random.Generator``. A draw of
``size=(S * n, ...)`` for ``S`` stacked populations gives each population the block it would get alone for
``size=(n, ...)``, so a population evolves identically alone or among others. Uniforms are drawn from each
Generator in fixed chunks and handed out in order (one slice for all populations, no per-population loop);
``integers`` are ``low + floor(u * (high - low))``.
"""

import math

import numpy as np

__all__ = ["CHUNK", "Streams"]

#: Uniforms drawn from each Generator at a time.
CHUNK = 2048


class Streams:
    """One ``numpy.random.Generator`` per stacked population; draws split the first axis among them."""

    def __init__(self, generators):
        self.generators = list(generators)
        if not self.generators or not all(isinstance(g, np.random.Generator) for g in self.generators):
            raise TypeError(f"expected a non-empty list of numpy Generators, got {generators!r}")
        self._buffer = np.empty((len(self.generators), 0))
        self._position = 0

    def __len__(self):
        return len(self.generators)

    def subset(self, indices):
        """Streams of the populations at ``indices`` alone, drawing from the same Generators (after whatever
        this one has buffered: every population's buffer holds equally many draws, so a population draws
        the same numbers alone or among others)."""
        return Streams([self.generators[i] for i in indices])

    def random(self, size):
        """Uniform floats in [0, 1) of shape ``size``; the first axis is split among the populations."""
        size = (size,) if isinstance(size, int | np.integer) else tuple(size)
        populations = len(self.generators)
        if not size or size[0] % populations:
            raise ValueError(f"the first axis must split among {populations} populations, got {size}")
        need = math.prod(size) // populations
        if self._position + need > self._buffer.shape[1]:
            left = self._buffer.shape[1] - self._position
            fresh = max(CHUNK, need)
            buffer = np.empty((populations, left + fresh))
            buffer[:, :left] = self._buffer[:, self._position:]
            for row, generator in zip(buffer, self.generators, strict=True):
                generator.random(out=row[left:])
            self._buffer = buffer
            self._position = 0
        out = self._buffer[:, self._position:self._position + need]
        self._position += need
        return out.reshape(size)

    def integers(self, low, high, size):
        """Integers in [low, high) of shape ``size`` (``low``, ``high`` scalars)."""
        return low + (self.random(size) * (high - low)).astype(np.int64)
