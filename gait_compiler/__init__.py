"""The gait compiler: expanded activation sequences lowered to the sequencer's ROM image.

``compile_sequence`` lays a :class:`sim.sequence.ActivationSequence` out as a :class:`RomImage`;
``play`` is the sequencer's reference player; ``decode`` turns words back into a sequence.
See ``docs/rom-format.md``.
"""

from .image import DEFAULT_DEPTH, RomImage, annotations, compile_sequence, image_from_words, plain_size
from .layout import END, HEADER_PLAIN, HEADER_RLE, LOOP, MAX_RUN, WORD_WIDTH
from .player import decode, play

__all__ = [
    "DEFAULT_DEPTH",
    "END",
    "HEADER_PLAIN",
    "HEADER_RLE",
    "LOOP",
    "MAX_RUN",
    "WORD_WIDTH",
    "RomImage",
    "annotations",
    "compile_sequence",
    "decode",
    "image_from_words",
    "play",
    "plain_size",
]
