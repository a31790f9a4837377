"""Many expanded activation sequences through the model at once: a thin layer over the compiled kernel.

Each row of a (B, N) activation array is played from the start posture (one gene per activation, each once) by
:func:`sim.kernel.play_rows`, which runs the same rules as the scalar reference :mod:`sim.model`.
"""

import numpy as np

__all__ = ["expand", "movements", "total_movement", "walks"]


def walks(robot, activations, balance_table=True):
    """The (B, 3) distance, lateral drift (subunits) and heading turned (``sim.rules.HEADING_UNITS``) of each
    row of a (B, N) activation array (``balance_table``: see :func:`sim.kernel.kernel_tables`)."""
    from .kernel import play_words

    activations = np.asarray(activations, dtype=np.int64)
    if activations.ndim != 2:
        raise ValueError(f"activations must be a (sequences, activations) array, got shape {activations.shape}")
    batch, count = activations.shape
    # Every activation a tail gene played once; the one-gene cycle after them is never reached.
    words = np.concatenate([activations, np.zeros((batch, 1), dtype=np.int64)], axis=1)
    repetitions = np.ones_like(words)
    return play_words(robot, words, repetitions, count, count, balance_table)


def movements(robot, activations):
    """The (B, N) movement (subunits) along the initial heading in each activation of each row."""
    from .kernel import call_memo, kernel_tables, play_batch

    activations = np.asarray(activations, dtype=np.int64)
    if activations.ndim != 2:
        raise ValueError(f"activations must be a (sequences, activations) array, got shape {activations.shape}")
    batch, count = activations.shape
    words = np.concatenate([activations, np.zeros((batch, 1), dtype=np.int64)], axis=1)
    traces = np.zeros((max(batch, 1), count), dtype=np.int64)
    if batch:
        play_batch(kernel_tables(robot), call_memo(batch), words, np.ones_like(words), count, count,
                   np.zeros(batch, dtype=np.int64), np.zeros((0, 2), dtype=np.int64), np.arange(batch), traces, 1)
    return traces[:batch]


def total_movement(robot, activations):
    """Movement (subunits) along the initial heading over each row of a (B, N) activation array."""
    return walks(robot, activations)[:, 0]


def expand(sequences, count):
    """A (len(sequences), count) array of the first ``count`` activations each sequence plays."""
    out = np.empty((len(sequences), count), dtype=np.int64)
    for row, sequence in enumerate(sequences):
        out[row] = sequence.activations(count)
    return out
