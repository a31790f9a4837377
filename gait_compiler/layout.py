"""The ROM's 16-bit words: the header, the LOOP and END control words, activation words, and the
validating scan that splits a word list into tail and cycle runs.

See ``docs/rom-format.md``. A word whose top nibble is 0xF is a control word; only LOOP and END are
defined (and the header, at address 0 only). In the plain layout an activation word is the 12-bit
activation itself; in the run-length layout it is ``(count - 1) << 12 | activation``, count 1..15.
"""

import operator
from dataclasses import dataclass

from gaitkit.sim.activation import ACTIVATION_BITS, ACTIVATION_MASK
from gaitkit.sim.errors import InputError

__all__ = [
    "CONTROL_NIBBLE",
    "END",
    "FORMAT_VERSION",
    "HEADER_PLAIN",
    "HEADER_RLE",
    "LOOP",
    "MAX_RUN",
    "WORD_MASK",
    "WORD_WIDTH",
    "Layout",
    "activation_word",
    "header_word",
    "runs",
    "scan",
    "split_word",
]

WORD_WIDTH = 16
WORD_MASK = (1 << WORD_WIDTH) - 1
FORMAT_VERSION = 1
HEADER_PLAIN = 0xFA00 | FORMAT_VERSION << 4
HEADER_RLE = HEADER_PLAIN | 1
LOOP = 0xFFFF
END = 0xFFFE
#: The longest run one RLE word holds: the count nibble stores count - 1 and 0xF marks control words.
MAX_RUN = 15
#: The top nibble (the bits above the activation's) of every control word; never an activation word's.
CONTROL_NIBBLE = 0xF
_CONTROL = CONTROL_NIBBLE << ACTIVATION_BITS


def header_word(rle):
    """Word 0 of an image in the plain (``rle=False``) or run-length layout."""
    return HEADER_RLE if rle else HEADER_PLAIN


def activation_word(activation, count=1):
    """The word playing ``activation`` ``count`` times (count > 1 only in the run-length layout)."""
    if not 0 <= activation <= ACTIVATION_MASK:
        raise ValueError(f"activation outside 12 bits (0..0xFFF): {activation!r}")
    if not 1 <= count <= MAX_RUN:
        raise ValueError(f"run count must be 1..{MAX_RUN}, got {count!r}")
    return (count - 1) << ACTIVATION_BITS | activation


def split_word(word, rle):
    """``(activation, count)`` of an activation word; ``None`` for a control word (top nibble 0xF)."""
    if word & _CONTROL == _CONTROL:
        return None
    if rle:
        return word & ACTIVATION_MASK, (word >> ACTIVATION_BITS) + 1
    return word, 1


def runs(activations, rle):
    """The ``(activation, count)`` pairs storing ``activations``: one per activation in the plain
    layout; equal neighbours merged and split into runs of at most 15 in the run-length layout."""
    if not rle:
        return [(a, 1) for a in activations]
    out = []
    for activation in activations:
        if out and out[-1][0] == activation and out[-1][1] < MAX_RUN:
            out[-1] = (activation, out[-1][1] + 1)
        else:
            out.append((activation, 1))
    return out


@dataclass(frozen=True)
class Layout:
    """What :func:`scan` found: the layout, the runs on each side of LOOP, and the control addresses."""

    rle: bool
    tail: tuple
    cycle: tuple
    loop_start: int
    cycle_end: int

    @property
    def used(self):
        """Words from the header through END."""
        return self.cycle_end + 1

    def expanded(self, part):
        """The activations of ``part`` (``self.tail`` or ``self.cycle``) with runs expanded."""
        return tuple(a for a, count in part for _ in range(count))


def scan(words, source="<image>"):
    """Validate an image's words and return its :class:`Layout`; :class:`InputError` names the address
    and the problem (bad header, missing or duplicate LOOP, missing END, reserved control word, empty
    cycle, a plain-layout word above 0xFFF). Words after END are never played: activation words there
    are ignored, control words there are rejected as corruption."""
    try:
        words = tuple(map(operator.index, words))
    except TypeError as exc:
        raise InputError(source, None, f"image words must be integers: {exc}") from None
    if not words:
        raise InputError(source, None, "empty image: no header word")
    if min(words) < 0 or max(words) > WORD_MASK:
        address = next(a for a, w in enumerate(words) if not 0 <= w <= WORD_MASK)
        raise InputError(source, f"word {address}", f"not a 16-bit word: {words[address]!r}")
    header = words[0]
    if header not in (HEADER_PLAIN, HEADER_RLE):
        if header & 0xFF00 == 0xFA00:
            problem = (f"unsupported header 0x{header:04X} (format version {header >> 4 & 0xF}, "
                       "expected 0xFA10 or 0xFA11)")
        else:
            problem = f"bad header 0x{header:04X}, expected 0xFA10 (plain) or 0xFA11 (RLE)"
        raise InputError(source, "word 0", problem)
    rle = header == HEADER_RLE
    parts = ([], [])
    loop_at = None
    for address in range(1, len(words)):
        word = words[address]
        run = split_word(word, rle)
        if run is not None:
            if not rle and word > ACTIVATION_MASK:
                raise InputError(source, f"word {address}",
                                 f"0x{word:04X} is not a plain-layout activation (top nibble must be 0)")
            parts[loop_at is not None].append(run)
        elif word == LOOP:
            if loop_at is not None:
                raise InputError(source, f"word {address}", f"duplicate LOOP (the first is at word {loop_at})")
            loop_at = address
        elif word == END:
            if loop_at is None:
                raise InputError(source, f"word {address}", "END before any LOOP")
            if not parts[1]:
                raise InputError(source, f"word {address}", "empty cycle: END right after LOOP")
            _check_after_end(words, address, source)
            return Layout(rle, tuple(parts[0]), tuple(parts[1]), loop_at + 1, address)
        else:
            raise InputError(source, f"word {address}", f"reserved control word 0x{word:04X}")
    if loop_at is None:
        raise InputError(source, None, f"truncated image: no LOOP and no END in {len(words)} words")
    raise InputError(source, None, f"truncated image: no END after the LOOP at word {loop_at}")


def _check_after_end(words, end, source):
    for address in range(end + 1, len(words)):
        if words[address] & _CONTROL == _CONTROL:
            raise InputError(source, f"word {address}",
                             f"control word 0x{words[address]:04X} after END (at word {end})")
