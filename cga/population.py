"""Many chromosomes of one layout as arrays: what the operators transform and the kernel evaluates."""

from dataclasses import dataclass

import numba
import numpy as np
from gaitkit.sim.activation import ACTIVATION_MASK

from .chromosome import COORDINATOR_MASK, INHIBITOR_MASK, Chromosome

__all__ = ["REPAIR_UNIFORMS", "Genomes", "random_genomes", "repair", "repair_rows"]

#: Uniforms :func:`repair` draws per chromosome, needed or not: the cycle gene, its repetitions.
REPAIR_UNIFORMS = 2


@dataclass(frozen=True)
class Genomes:
    """``N`` chromosomes: gene arrays of shape (N, genes), tail genes first, and the affecters (N,)."""

    activations: np.ndarray
    repetitions: np.ndarray
    coordinators: np.ndarray
    inhibitors: np.ndarray
    tail_length: int

    def __post_init__(self):
        for name in ("activations", "repetitions", "coordinators", "inhibitors"):
            value = getattr(self, name)
            if not (isinstance(value, np.ndarray) and value.dtype == np.int64 and value.flags.c_contiguous):
                object.__setattr__(self, name, np.ascontiguousarray(value, dtype=np.int64))
        if self.activations.ndim != 2 or self.activations.shape != self.repetitions.shape:
            raise ValueError(f"activations and repetitions must share an (N, genes) shape, got "
                             f"{self.activations.shape} and {self.repetitions.shape}")
        if self.coordinators.shape != (len(self),) or self.inhibitors.shape != (len(self),):
            raise ValueError(f"coordinators and inhibitors must have shape ({len(self)},), got "
                             f"{self.coordinators.shape} and {self.inhibitors.shape}")
        if not 0 <= self.tail_length < self.activations.shape[1]:
            raise ValueError(f"tail_length must leave at least one cycle gene, got {self.tail_length}")

    def __len__(self):
        return self.activations.shape[0]

    @property
    def cycle_repetitions(self):
        """(N, cycle genes) repetitions of the cycle genes."""
        return self.repetitions[:, self.tail_length:]

    def take(self, indices):
        """The chromosomes at ``indices`` (any integer index array), as new arrays."""
        indices = np.asarray(indices)
        return Genomes(self.activations[indices], self.repetitions[indices], self.coordinators[indices],
                       self.inhibitors[indices], self.tail_length)

    def chromosome(self, index):
        """Chromosome ``index`` as a :class:`Chromosome`."""
        genes = list(zip(self.activations[index].tolist(), self.repetitions[index].tolist(), strict=True))
        return Chromosome(genes[:self.tail_length], genes[self.tail_length:], int(self.coordinators[index]),
                          int(self.inhibitors[index]))

    def key(self, index):
        """A hashable identity of chromosome ``index`` (equal keys, equal chromosomes)."""
        return (self.activations[index].tobytes(), self.repetitions[index].tobytes(),
                int(self.coordinators[index]), int(self.inhibitors[index]))

    @classmethod
    def from_chromosomes(cls, chromosomes):
        """Stack chromosomes of equal tail and cycle lengths."""
        chromosomes = list(chromosomes)
        tail = len(chromosomes[0].tail)
        genes = [c.tail + c.cycle for c in chromosomes]
        if any(len(c.tail) != tail or len(g) != len(genes[0]) for c, g in zip(chromosomes, genes, strict=True)):
            raise ValueError("chromosomes must share tail and cycle lengths")
        return cls(np.array([[a for a, _ in g] for g in genes]), np.array([[r for _, r in g] for g in genes]),
                   np.array([c.coordinators for c in chromosomes]), np.array([c.inhibitors for c in chromosomes]),
                   tail)

    @staticmethod
    def concatenate(parts):
        """One :class:`Genomes` holding ``parts`` in order (same layout)."""
        return Genomes(np.concatenate([p.activations for p in parts]), np.concatenate([p.repetitions for p in parts]),
                       np.concatenate([p.coordinators for p in parts]), np.concatenate([p.inhibitors for p in parts]),
                       parts[0].tail_length)


def random_genomes(layout, count, rng):
    """``count`` chromosomes with every field uniformly random in its range, repaired (see :func:`repair`)."""
    genes = (count, layout.genes)
    activations = rng.integers(0, ACTIVATION_MASK + 1, size=genes)
    repetitions = rng.integers(0, layout.max_repetitions + 1, size=genes)
    coordinators = rng.integers(0, COORDINATOR_MASK + 1, size=count)
    inhibitors = rng.integers(0, INHIBITOR_MASK + 1, size=count)
    return repair(Genomes(activations, repetitions, coordinators, inhibitors, layout.tail_length), layout, rng)


@numba.njit(cache=True)
def repair_rows(repetitions, draws, tail, cycle_length, max_repetitions):
    """In place: each row whose cycle repetitions sum to 0 gets, from its uniforms ``draws[row]``, one cycle
    gene with 1..``max_repetitions`` repetitions; True if any row needed it."""
    repaired = False
    for row in range(repetitions.shape[0]):
        played = 0
        for g in range(tail, repetitions.shape[1]):
            played += repetitions[row, g]
        if played == 0:
            position = tail + min(np.int64(draws[row, 0] * cycle_length), cycle_length - 1)
            repetitions[row, position] = 1 + min(np.int64(draws[row, 1] * max_repetitions), max_repetitions - 1)
            repaired = True
    return repaired


def repair(genomes, layout, rng):
    """Give every chromosome whose cycle expands to nothing one random cycle gene with 1..max repetitions.

    Repair rather than resampling: the rest of the chromosome is kept. Two uniforms are drawn per
    chromosome whether it needs them or not, so every population consumes its stream alike.
    """
    draws = rng.random((len(genomes), REPAIR_UNIFORMS))
    repetitions = genomes.repetitions.copy()
    if not repair_rows(repetitions, draws, layout.tail_length, layout.cycle_length, layout.max_repetitions):
        return genomes
    return Genomes(genomes.activations, repetitions, genomes.coordinators, genomes.inhibitors, genomes.tail_length)
