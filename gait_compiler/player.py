"""The sequencer's reference semantics: play an image word by word, or decode it back to a sequence."""

from gaitkit.sim.sequence import ActivationSequence

from .image import RomImage
from .layout import END, LOOP, scan, split_word

__all__ = ["decode", "play"]


def play(image, count):
    """The first ``count`` activations the sequencer plays from ``image`` (a :class:`RomImage`, or its
    words).

    Walks the words as the hardware does: start at word 1, play each activation word (``count`` times
    in the run-length layout), remember the address after LOOP, and on END jump back to it.
    """
    if not isinstance(count, int) or isinstance(count, bool) or count < 0:
        raise ValueError(f"count must be a non-negative integer, got {count!r}")
    words = image.words if isinstance(image, RomImage) else tuple(image)
    rle = scan(words).rle  # a hand-built word list without a played cycle would otherwise never return
    played = []
    address = 1
    loop_start = None
    while len(played) < count:
        word = words[address]
        if word == LOOP:
            loop_start = address + 1
            address += 1
        elif word == END:
            address = loop_start
        else:
            activation, repeat = split_word(word, rle)
            played.extend([activation] * min(repeat, count - len(played)))
            address += 1
    return played


def decode(words, source="<image>"):
    """The :class:`~sim.sequence.ActivationSequence` stored in ``words`` (runs expanded);
    :class:`~sim.errors.InputError` if the words are not a valid image."""
    layout = scan(tuple(words), source)
    return ActivationSequence(layout.expanded(layout.tail), layout.expanded(layout.cycle))
