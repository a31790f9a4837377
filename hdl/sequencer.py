"""The gait sequencer: plays a ROM image's tail once and its cycle forever, one activation per ``advance``."""

from dataclasses import dataclass

from amaranth.hdl import Module, Signal
from amaranth.lib import memory, wiring
from amaranth.lib.wiring import In, Out
from gaitkit.gait_compiler import CONTROL_NIBBLE, END, LOOP, WORD_WIDTH
from gaitkit.sim.activation import ACTIVATION_BITS

__all__ = ["RawRom", "Sequencer", "check_words", "loop_target"]


def loop_target(words):
    """Where END jumps: the word after the first LOOP (word 1 if there is none)."""
    words = list(words)
    return words.index(LOOP) + 1 if LOOP in words else 1


@dataclass(frozen=True)
class RawRom:
    """Unvalidated ROM contents (robustness tests): anything a :class:`Sequencer` accepts."""

    words: tuple
    rle: bool


def check_words(words, rle):
    """``words`` as a tuple; ``TypeError``/``ValueError`` unless a :class:`Sequencer` can play them."""
    words = tuple(words)
    if len(words) < 2:
        raise ValueError(f"words must hold a header and at least one more word, got {words!r}")
    for address, word in enumerate(words):
        if isinstance(word, bool) or not isinstance(word, int) or not 0 <= word < 1 << WORD_WIDTH:
            raise ValueError(f"words[{address}] must be a {WORD_WIDTH}-bit integer, got {word!r}")
    if not isinstance(rle, bool):
        raise TypeError(f"rle must be a bool, got {rle!r}")
    return words


class Sequencer(wiring.Component):
    """A ROM of 16-bit ``words`` (block RAM, synchronous read) and a fetch engine one activation ahead.

    From reset it reads from word 1 on: a word with top nibble 0xF is a control word (END jumps to
    :func:`loop_target`, fixed at elaboration from the words; LOOP and any other control word are skipped),
    any other word is an activation (its low 12 bits), held for ``count`` advances: 1 in the plain layout,
    ``(word >> 12) + 1`` in the run-length layout (``rle``). Past the last word the address wraps to 0.

    The next activation is fetched in a few cycles after each ``advance`` (two cycles per word), so
    ``advance`` pulses need only be a handful of cycles apart.

    Members
    -------
    advance : ``In(1)``
        Move on to the next activation (or the next repetition of a run).
    activation : ``Out(ACTIVATION_BITS)``
        The activation being held; it changes on the cycle after ``advance``, and is 0 before the first.
    address : ``Out(range(len(words)))``
        The ROM word ``activation`` came from.
    """

    def __init__(self, words, rle):
        words = check_words(words, rle)
        self.words = words
        self.rle = rle
        self.depth = len(words)
        super().__init__({
            "advance": In(1),
            "activation": Out(ACTIVATION_BITS),
            "address": Out(range(self.depth)),
        })

    def elaborate(self, platform):
        m = Module()
        m.submodules.rom = rom = memory.Memory(shape=WORD_WIDTH, depth=self.depth, init=self.words)
        read = rom.read_port()

        fetch = Signal(range(self.depth), init=1)
        data_valid = Signal()
        pending = Signal()
        pending_activation = Signal(ACTIVATION_BITS)
        pending_repeats = Signal(WORD_WIDTH - ACTIVATION_BITS)
        pending_address = Signal.like(fetch)
        repeats = Signal.like(pending_repeats)

        following = Signal.like(fetch)
        m.d.comb += following.eq(fetch + 1)  # wraps by itself when the depth is a power of two
        if self.depth & (self.depth - 1):
            with m.If(fetch == self.depth - 1):
                m.d.comb += following.eq(0)

        word = read.data
        m.d.comb += read.addr.eq(fetch)
        with m.If(~pending):
            # The read port has one cycle of latency: a word is examined every other cycle.
            m.d.sync += data_valid.eq(~data_valid)
            with m.If(data_valid):
                m.d.sync += fetch.eq(following)
                with m.If(word == END):
                    m.d.sync += fetch.eq(loop_target(self.words) % self.depth)
                with m.Elif(word[ACTIVATION_BITS:] != CONTROL_NIBBLE):
                    m.d.sync += [
                        pending.eq(1),
                        pending_activation.eq(word[:ACTIVATION_BITS]),
                        pending_repeats.eq(word[ACTIVATION_BITS:] if self.rle else 0),
                        pending_address.eq(fetch),
                    ]

        with m.If(self.advance):
            with m.If(repeats != 0):
                m.d.sync += repeats.eq(repeats - 1)
            with m.Elif(pending):
                m.d.sync += [
                    self.activation.eq(pending_activation),
                    self.address.eq(pending_address),
                    repeats.eq(pending_repeats),
                    pending.eq(0),
                ]
        return m
