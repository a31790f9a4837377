"""Random activation sequences for the compiler tests, with runs (some longer than 15) and repeats."""

from gaitkit.sim.sequence import ActivationSequence


def random_activations(rng, length):
    """``length`` activations in runs of 1..40 drawn from a small alphabet, so equal runs meet often."""
    alphabet = rng.integers(0, 4096, size=int(rng.integers(1, 6))).tolist()
    out = []
    while len(out) < length:
        run = int(rng.integers(1, 41)) if rng.random() < 0.2 else int(rng.integers(1, 4))
        out.extend([alphabet[int(rng.integers(len(alphabet)))]] * run)
    return out[:length]


def random_sequence(rng, max_tail=30, max_cycle=60):
    """A random sequence; the tail is empty a quarter of the time, the cycle sometimes one activation."""
    tail = 0 if rng.random() < 0.25 else int(rng.integers(1, max_tail + 1))
    cycle = 1 if rng.random() < 0.1 else int(rng.integers(1, max_cycle + 1))
    return ActivationSequence(random_activations(rng, tail), random_activations(rng, cycle))
