"""The gait sequencer: plays a ROM image's tail once and its cycle forever, one activation per ``advance``."""

from dataclasses import dataclass

from amaranth.hdl import Cat, Module, Mux, Signal
from amaranth.lib import memory, wiring
from amaranth.lib.wiring import In, Out
from gaitkit.gait_compiler import CONTROL_NIBBLE, END, LOOP, WORD_WIDTH
from gaitkit.sim.activation import ACTIVATION_BITS

__all__ = ["RawRom", "Sequencer", "check_words", "loop_target", "used_words"]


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


def used_words(words):
    """Words from the header through the first END (all of them if there is none): what a LOAD carries."""
    words = tuple(words)
    return words.index(END) + 1 if END in words else len(words)


class Sequencer(wiring.Component):
    """A memory of 16-bit ``words`` (block RAM, synchronous read) and a fetch engine one activation ahead.

    From reset it reads from word 1 on: a word with top nibble 0xF is a control word (LOOP records the
    address after it as the loop start, END jumps there, word 1 if no LOOP came before; any other control
    word is skipped), any other word is an activation (its low 12 bits), held for ``count`` advances: 1 in
    the plain layout, ``(word >> 12) + 1`` in the run-length layout (``rle``). Past the last word the
    address wraps to 0. The loop start is read from the memory as it plays, so a loaded image needs no
    new gateware.

    The next activation is fetched in a few cycles after each ``advance`` (two cycles per word). If an
    ``advance`` finds none fetched yet (an image whose first activation sits far from word 1: at word 19
    or later the 36-cycle start-up is not enough), the activation is taken the moment it is fetched,
    not one activation late.

    With ``loadable``, the memory holds two banks of ``len(words)`` words: the active one plays, the other
    takes a new image through the write port (:mod:`hdl.loader`). ``load`` (one cycle, after the last
    word is written) starts fetching the new image at once, and the next ``advance`` switches to it: the
    activation taken there is the new image's first, whatever is left of the old run. Until then the old
    image plays on undisturbed. The active bank and its description survive a reset (``reset_less``
    registers, and each bank's CRC and length in a block RAM of their own): after a reset the image that
    last played starts again from its beginning. ``hold`` and ``run`` take
    effect at the next ``advance``: while held, no activation is taken and ``held`` is high (the top
    stops applying activations, so the posture stays); a switch ends a hold.

    Members
    -------
    advance : ``In(1)``
        Move on to the next activation (or the next repetition of a run).
    activation : ``Out(ACTIVATION_BITS)``
        The activation being held; it changes on the cycle after ``advance``, and is 0 before the first.
    address : ``Out(range(len(words)))``
        The word (within its bank) ``activation`` came from.

    Only with ``loadable``:

    write_addr : ``In(range(len(words)))``
        Word address in the inactive bank.
    write_data : ``In(WORD_WIDTH)``
        The word to write.
    write_en : ``In(1)``
        Write ``write_data`` at ``write_addr`` of the inactive bank this cycle (never while ``switching``).
    load : ``In(1)``
        The inactive bank holds a valid image of ``load_words`` words: switch to it at the next ``advance``.
    load_words : ``In(range(len(words) + 1))``
        Its used words (header through END).
    load_crc : ``In(16)``
        Its :func:`hdl.protocol.image_crc`.
    load_rle : ``In(1)``
        Its layout (the header's bit 0).
    hold : ``In(1)``
        Hold the posture from the next ``advance`` on.
    run : ``In(1)``
        Play on from the next ``advance``.
    image_words : ``Out(range(len(words) + 1))``
        The running image's used words.
    image_crc : ``Out(16)``
        The running image's CRC.
    switching : ``Out(1)``
        A loaded image waits for the next ``advance``.
    held : ``Out(1)``
        The posture is held.
    """

    def __init__(self, words, rle, *, loadable=False):
        words = check_words(words, rle)
        if not isinstance(loadable, bool):
            raise TypeError(f"loadable must be a bool, got {loadable!r}")
        self.words = words
        self.rle = rle
        self.depth = len(words)
        self.loadable = loadable
        #: Words per bank in the memory: a power of two, so the bank is the address's top bit.
        self.bank_words = 1 << (self.depth - 1).bit_length()
        signature = {
            "advance": In(1),
            "activation": Out(ACTIVATION_BITS),
            "address": Out(range(self.depth)),
        }
        if loadable:
            signature.update({
                "write_addr": In(range(self.depth)), "write_data": In(WORD_WIDTH), "write_en": In(1),
                "load": In(1), "load_words": In(range(self.depth + 1)), "load_crc": In(16), "load_rle": In(1),
                "hold": In(1), "run": In(1),
                "image_words": Out(range(self.depth + 1)), "image_crc": Out(16), "switching": Out(1),
                "held": Out(1),
            })
        super().__init__(signature)

    def elaborate(self, platform):
        from .protocol import image_crc

        m = Module()
        banks = 2 if self.loadable else 1
        init = list(self.words) + [0] * (banks * self.bank_words - self.depth) if self.loadable else self.words
        m.submodules.rom = rom = memory.Memory(shape=WORD_WIDTH, depth=len(init), init=init)
        read = rom.read_port()

        # The running image, kept through a reset (only a validated image ever becomes active).
        active_bank = Signal(reset_less=True)
        active_rle = Signal(init=self.rle, reset_less=True)
        switching = Signal()
        next_rle = Signal()
        fetch_rle = Signal()
        m.d.comb += fetch_rle.eq(Mux(switching, next_rle, active_rle) if self.loadable else self.rle)

        fetch = Signal(range(self.depth), init=1)
        loop_start = Signal.like(fetch, init=1)
        data_valid = Signal()
        pending = Signal()
        pending_activation = Signal(ACTIVATION_BITS)
        pending_repeats = Signal(WORD_WIDTH - ACTIVATION_BITS)
        pending_address = Signal.like(fetch)
        repeats = Signal.like(pending_repeats)
        waiting = Signal()      # an advance found nothing fetched: take the next activation at once
        want = Signal()         # this cycle's advance wants the next activation and none is pending

        following = Signal.like(fetch)
        m.d.comb += following.eq(fetch + 1)  # wraps by itself when the depth is a power of two
        if self.depth & (self.depth - 1):
            with m.If(fetch == self.depth - 1):
                m.d.comb += following.eq(0)

        if self.loadable:
            bank_bits = (self.bank_words - 1).bit_length()
            m.d.comb += read.addr.eq(fetch | (active_bank ^ switching) << bank_bits)
        else:
            m.d.comb += read.addr.eq(fetch)

        def take_next(force=False):
            """Take the pending activation (or, with a run left and not ``force``, repeat the current one)."""
            with m.If((repeats != 0) & (not force)):
                m.d.sync += repeats.eq(repeats - 1)
            with m.Elif(pending):
                m.d.sync += [
                    self.activation.eq(pending_activation),
                    self.address.eq(pending_address),
                    repeats.eq(pending_repeats),
                    pending.eq(0),
                ]
            with m.Else():
                m.d.comb += want.eq(1)
                m.d.sync += waiting.eq(1)

        if not self.loadable:
            with m.If(self.advance):
                take_next()
        else:
            # Each bank's description (its CRC and used words) lives in a block RAM of two entries, written
            # by ``load`` for the inactive bank and read for the bank active in the next cycle, so the
            # outputs change in the cycle after the switch, as registers would: 50 flip-flops (the running
            # and the waiting description) in logic cells otherwise. Like the banks, it survives a reset.
            words_bits = len(self.image_words)
            first = used_words(self.words)
            described = memory.Memory(shape=16 + words_bits, depth=2,
                                      init=[image_crc(self.words[:first]) | first << 16, 0],
                                      attrs={"ram_style": "block"})
            m.submodules.described = described
            description, describe = described.read_port(), described.write_port()
            switch = Signal()
            m.d.comb += [
                switch.eq(self.advance & switching),
                describe.addr.eq(~active_bank), describe.data.eq(Cat(self.load_crc, self.load_words)),
                describe.en.eq(self.load),
                description.addr.eq(active_bank ^ switch),
                description.en.eq(~self.load),     # never read where the same cycle writes (see below)
            ]
            held = Signal()
            hold_pending = Signal()
            hold_value = Signal()
            m.d.comb += [self.image_crc.eq(description.data[:16]), self.image_words.eq(description.data[16:]),
                         self.switching.eq(switching),
                         self.held.eq(held)]
            with m.If(self.advance):
                with m.If(switching):
                    m.d.sync += [active_bank.eq(~active_bank), active_rle.eq(next_rle), switching.eq(0), held.eq(0),
                                 hold_pending.eq(0)]
                    take_next(force=True)
                with m.Elif(hold_pending):
                    m.d.sync += [held.eq(hold_value), hold_pending.eq(0)]
                    with m.If(~hold_value):
                        take_next()
                with m.Elif(~held):
                    take_next()
            with m.If(self.hold | self.run):     # after the advance: a request in its cycle waits for the next
                m.d.sync += [hold_pending.eq(1), hold_value.eq(self.hold)]
            bank_bits = (self.bank_words - 1).bit_length()
            write = rom.write_port()
            m.d.comb += [write.addr.eq(self.write_addr | ~active_bank << bank_bits), write.data.eq(self.write_data),
                         write.en.eq(self.write_en)]

        # A write cycle neither reads nor examines a word: a read port never reads where the same cycle
        # writes, which spares yosys emulating read-first block RAM in soft logic (about 26 flip-flops and
        # a 16-bit comparator and mux). The engine just stands still that cycle (writes come at most every
        # other received byte), so a fetch is late by a cycle per write at most.
        stall = Signal()
        if self.loadable:
            m.d.comb += [stall.eq(self.write_en), read.en.eq(~stall)]
        word = read.data
        with m.If(~pending & ~stall):
            # The read port has one cycle of latency: a word is examined every other cycle.
            m.d.sync += data_valid.eq(~data_valid)
            with m.If(data_valid):
                m.d.sync += fetch.eq(following)
                with m.If(word == END):
                    m.d.sync += fetch.eq(loop_start)
                with m.Elif(word == LOOP):
                    m.d.sync += loop_start.eq(following)
                with m.Elif(word[ACTIVATION_BITS:] != CONTROL_NIBBLE):
                    fields = [word[:ACTIVATION_BITS], Mux(fetch_rle, word[ACTIVATION_BITS:], 0), fetch]
                    # The pending registers take every activation word (``pending`` says whether they
                    # count), so that ``advance`` reaches only the flag and the activation, not their
                    # 25 enables (a critical path of the iCEBreaker build).
                    m.d.sync += [t.eq(f) for t, f in zip((pending_activation, pending_repeats, pending_address),
                                                         fields, strict=True)]
                    with m.If(waiting | want):
                        m.d.sync += [waiting.eq(0),
                                     *(t.eq(f) for t, f in zip((self.activation, repeats, self.address), fields,
                                                               strict=True))]
                    with m.Else():
                        m.d.sync += pending.eq(1)

        if self.loadable:
            with m.If(self.load):
                # Start on the new image at once; the next advance switches to it.
                m.d.sync += [switching.eq(1), next_rle.eq(self.load_rle), fetch.eq(1), loop_start.eq(1),
                             data_valid.eq(0), pending.eq(0), waiting.eq(0)]
        return m
