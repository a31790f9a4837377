"""The gait compiler: expanded activation sequences lowered to the sequencer's ROM image.

``compile_sequence`` lays a :class:`sim.sequence.ActivationSequence` out as a :class:`RomImage`;
``play`` is the sequencer's reference player; ``decode`` turns words back into a sequence;
``write_image`` and ``read_image`` handle the file formats ($readmemh hex, raw big-endian binary,
Intel HEX, JSON manifest).
See ``docs/rom-format.md``.
"""

from .formats import FORMATS, decode_image, detect_format, encode_image, format_for_path, read_image, write_image
from .image import DEFAULT_DEPTH, MAX_DEPTH, RomImage, annotations, compile_sequence, image_from_words, plain_size
from .layout import CONTROL_NIBBLE, END, HEADER_PLAIN, HEADER_RLE, LOOP, MAX_RUN, WORD_WIDTH
from .player import decode, play

__all__ = [
    "CONTROL_NIBBLE",
    "DEFAULT_DEPTH",
    "FORMATS",
    "END",
    "HEADER_PLAIN",
    "HEADER_RLE",
    "LOOP",
    "MAX_DEPTH",
    "MAX_RUN",
    "WORD_WIDTH",
    "RomImage",
    "annotations",
    "compile_sequence",
    "decode",
    "decode_image",
    "detect_format",
    "encode_image",
    "format_for_path",
    "image_from_words",
    "play",
    "plain_size",
    "read_image",
    "write_image",
]
