"""The ROM image: an expanded activation sequence laid out in 16-bit words, padded to the ROM depth."""

import hashlib
import operator
import struct
from dataclasses import dataclass

from gaitkit.sim.errors import InputError
from gaitkit.sim.sequence import ActivationSequence

from .layout import END, FORMAT_VERSION, LOOP, WORD_WIDTH, activation_word, header_word, runs, scan

__all__ = ["DEFAULT_DEPTH", "MAX_DEPTH", "RomImage", "annotations", "compile_sequence", "image_from_words",
           "plain_size"]

#: One iCE40 4-kbit block RAM as 256 x 16.
DEFAULT_DEPTH = 256
#: The deepest ROM an image may describe: 65536 words, all a 16-bit address reaches (and four times an
#: iCE40 UP5K's whole 30 block RAMs; its 128 KiB SPRAM holds 64 K words). Deeper is refused on reading.
MAX_DEPTH = 1 << 16


@dataclass(frozen=True)
class RomImage:
    """A ROM image: ``depth`` words (padded with 0x0000 after END), in the plain or run-length layout.

    ``used`` counts the words from the header through END, ``loop_start`` is the address of the first
    cycle word (the word after LOOP), ``cycle_end`` the address of END. The fields are checked against
    the words on construction.
    """

    words: tuple[int, ...]
    depth: int
    rle: bool
    used: int
    loop_start: int
    cycle_end: int
    source_digest: str = ""

    def __post_init__(self):
        object.__setattr__(self, "words", tuple(map(operator.index, self.words)))
        if not isinstance(self.depth, int) or isinstance(self.depth, bool) or self.depth < 1:
            raise ValueError(f"depth must be a positive integer, got {self.depth!r}")
        if len(self.words) != self.depth:
            raise ValueError(f"words must be exactly depth={self.depth} long, got {len(self.words)}")
        if not isinstance(self.source_digest, str):
            raise TypeError(f"source_digest must be a str, got {self.source_digest!r}")
        layout = scan(self.words)
        object.__setattr__(self, "_layout", layout)
        found = (layout.rle, layout.used, layout.loop_start, layout.cycle_end)
        if (self.rle, self.used, self.loop_start, self.cycle_end) != found:
            raise ValueError(f"(rle, used, loop_start, cycle_end) disagree with the words, which give {found!r}")

    @property
    def word_width(self):
        """Bits per word: 16."""
        return WORD_WIDTH

    @property
    def layout(self):
        """The :class:`~gait_compiler.layout.Layout` of the words (tail and cycle runs)."""
        return self._layout

    def save(self, path, fmt=None, *, version=None):
        """Write the image to ``path`` (atomically) in ``fmt``, by default from the suffix (.hex, .bin, .ihex,
        .json): :func:`gait_compiler.formats.write_image` with the image first. Returns the format."""
        from .formats import write_image

        return write_image(path, self, fmt, version=version)

    @property
    def digest(self):
        """SHA-256 of the padded image as big-endian 16-bit words."""
        return hashlib.sha256(struct.pack(f">{self.depth}H", *self.words)).hexdigest()


def _words(sequence, rle):
    return [header_word(rle),
            *(activation_word(a, n) for a, n in runs(sequence.tail, rle)),
            LOOP,
            *(activation_word(a, n) for a, n in runs(sequence.cycle, rle)),
            END]


def plain_size(sequence):
    """Words the plain layout needs for ``sequence``: header, tail, LOOP, cycle, END."""
    return len(sequence.tail) + len(sequence.cycle) + 3


def compile_sequence(sequence, *, depth=DEFAULT_DEPTH, rle=False, source_digest="", source="<sequence>"):
    """Lay out ``sequence`` (a :class:`sim.sequence.ActivationSequence`) as a :class:`RomImage` of
    ``depth`` words; :class:`InputError` (naming ``source``) if it does not fit, saying by how much."""
    if not isinstance(sequence, ActivationSequence):
        raise TypeError(f"sequence must be a sim.sequence.ActivationSequence, got {sequence!r}")
    if not isinstance(depth, int) or isinstance(depth, bool) or depth < 1:
        raise ValueError(f"depth must be a positive integer, got {depth!r}")
    if depth > MAX_DEPTH:
        raise InputError("--depth", None, f"must be at most {MAX_DEPTH} words, got {depth}")
    words = _words(sequence, bool(rle))
    if len(words) > depth:
        over = len(words) - depth
        layout = "RLE" if rle else "plain"
        raise InputError(source, "depth", f"the {layout} image needs {len(words)} words, "
                                          f"{over} word{'s' if over != 1 else ''} more than the depth of {depth}")
    used = len(words)
    padded = tuple(words) + (0,) * (depth - used)
    return RomImage(padded, depth, bool(rle), used, used - 1 - len(runs(sequence.cycle, rle)), used - 1,
                    source_digest)


def image_from_words(words, *, source="<image>", source_digest=""):
    """A :class:`RomImage` from words read back from a file (the depth is the word count);
    :class:`InputError` if they are not a valid image."""
    words = tuple(words)
    if len(words) > MAX_DEPTH:
        raise InputError(source, "depth", f"an image holds at most {MAX_DEPTH} words, got {len(words)}")
    layout = scan(words, source)
    return RomImage(words, len(words), layout.rle, layout.used, layout.loop_start, layout.cycle_end, source_digest)


def annotations(image):
    """One line per used word: ``header plain v1``, ``tail[0] 0x969``, ``LOOP``, ``cycle[3] 0x696 x3``,
    ``END``. The index is the position of the run's first activation in the expanded tail or cycle."""
    layout = image.layout
    notes = [f"header {'RLE' if image.rle else 'plain'} v{FORMAT_VERSION}"]
    for name, part in (("tail", layout.tail), ("cycle", layout.cycle)):
        if name == "cycle":
            notes.append("LOOP")
        position = 0
        for activation, count in part:
            suffix = f" x{count}" if image.rle else ""
            notes.append(f"{name}[{position}] 0x{activation:03X}{suffix}")
            position += count
    notes.append("END")
    return notes
