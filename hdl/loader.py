"""The gait loader: parses the download line's frames (:mod:`hdl.protocol`) byte by byte, writes a LOAD's
image into the sequencer's inactive bank as it arrives, and answers every frame with ACK or NAK.

The frame's CRC is computed one byte per cycle (the byte-wide CRC below is :func:`hdl.protocol.crc16`'s
loop unrolled over one byte), and a LOAD's words are checked as they are written, with
:func:`hdl.protocol.accepts_image`'s rules: header first, one LOOP, a non-empty cycle, END last, no reserved
control word, plain-layout words below 0x1000. Only a frame whose CRC is right and whose image is valid
pulses ``load``; anything else leaves the inactive bank unused, so the running gait never notices. A LEN
above two banks' worth of bytes is refused at once (TOO_LONG) and the parser hunts for the next sync; a
frame that stalls for ``timeout_cycles`` between two bytes is refused (TIMEOUT).

Replies are sent from their own small engine while the parser goes on; a reply due while another is
still being sent is dropped (its counter still counts). The status bytes are read as they are sent.
"""

from amaranth.hdl import Cat, Const, Module, Mux, Signal
from amaranth.lib import wiring
from amaranth.lib.wiring import In, Out
from gaitkit.gait_compiler import END, HEADER_PLAIN, HEADER_RLE, LOOP, WORD_WIDTH
from gaitkit.sim.servo import check_count

from . import protocol as p

__all__ = ["Loader", "crc16_byte"]


def crc16_byte(crc, byte):
    """The CRC after one more ``byte``, as an Amaranth expression (``crc``, ``byte``: values of 16 and 8 bits).

    A CRC step is linear over GF(2), so :func:`hdl.protocol.crc16`'s eight shifts of one byte fold into
    three word-wide XORs of ``x = (crc >> 8) ^ byte`` after ``x ^= x >> 4`` (the polynomial's taps at bits
    12, 5 and 0): the same gates as the bit-by-bit form once synthesised, but a handful of word operations
    in a simulator (CXXRTL evaluates every expression every cycle), where 16 separate XOR chains of single
    bits cost about a hundred.
    """
    x = crc[8:] ^ byte
    x = (x ^ (x >> 4))[:8]
    return ((crc << 8) ^ (x << 12) ^ (x << 5) ^ x)[:16]


class Loader(wiring.Component):
    """The frame parser and reply engine for a :class:`hdl.sequencer.Sequencer` with ``loadable`` banks of
    ``depth`` words; a frame stalled ``timeout_cycles`` between two bytes is refused.

    Members
    -------
    rx_data : ``In(8)``
        A received byte (from :class:`hdl.uart.UartRx`).
    rx_valid : ``In(1)``
        ``rx_data`` is a new byte this cycle.
    tx_data : ``Out(8)``
        The reply byte to send (to :class:`hdl.uart.UartTx`).
    tx_valid : ``Out(1)``
        ``tx_data`` is to be sent.
    tx_ready : ``In(1)``
        The transmitter takes ``tx_data`` this cycle.
    write_addr : ``Out(range(depth))``
        Word address in the sequencer's inactive bank.
    write_data : ``Out(16)``
        The word to write there.
    write_en : ``Out(1)``
        Write it this cycle.
    load : ``Out(1)``
        One cycle: the inactive bank holds a valid image; switch at the next activation.
    load_words : ``Out(range(depth + 1))``
        That image's used words.
    load_crc : ``Out(16)``
        Its CRC (the LOAD frame's).
    load_rle : ``Out(1)``
        Its layout.
    hold : ``Out(1)``
        One cycle: a HOLD was accepted.
    run : ``Out(1)``
        One cycle: a RUN was accepted.
    image_words : ``In(range(depth + 1))``
        The running image's used words (from the sequencer), for the replies.
    image_crc : ``In(16)``
        Its CRC.
    switching : ``In(1)``
        An accepted image waits for the next activation: a LOAD now is refused (BUSY).
    held : ``In(1)``
        The posture is held.
    """

    def __init__(self, depth, timeout_cycles):
        check_count("depth", depth, 2)
        check_count("timeout_cycles", timeout_cycles, 3)
        self.depth = depth
        self.max_length = 2 * depth
        if self.max_length >= 1 << p.MAX_LENGTH_BITS:
            raise ValueError(f"depth must keep a LOAD under {1 << p.MAX_LENGTH_BITS} bytes, got {depth!r}")
        self.timeout_cycles = timeout_cycles
        super().__init__({
            "rx_data": In(8), "rx_valid": In(1),
            "tx_data": Out(8), "tx_valid": Out(1), "tx_ready": In(1),
            "write_addr": Out(range(depth)), "write_data": Out(WORD_WIDTH), "write_en": Out(1),
            "load": Out(1), "load_words": Out(range(depth + 1)), "load_crc": Out(16), "load_rle": Out(1),
            "hold": Out(1), "run": Out(1),
            "image_words": In(range(depth + 1)), "image_crc": In(16), "switching": In(1), "held": In(1),
        })

    def elaborate(self, platform):
        m = Module()
        byte, valid = self.rx_data, self.rx_valid

        command = Signal(8)
        # The payload bytes still to come, counted down from LEN; ``count`` counts the ones received, so at
        # the CRC it equals LEN (its parity, whether it is 0, and the image's words). LEN's high byte is kept
        # only as the bits a valid LEN can have, and whether any bit above is set: the TOO_LONG check is
        # then a compare of len(left) bits, not 16.
        left = Signal(range(self.max_length + 1))
        over = Signal()
        count = Signal(range(self.max_length + 1))
        # The next payload byte is the last: registered, so that no carry chain (a compare of count with
        # LEN) feeds the state machine (it limited Fmax to 42 MHz on the iCEBreaker).
        last = Signal()
        crc = Signal(16)
        crc_hi_ok = Signal()    # the received CRC's high byte equals the computed one's
        word_hi = Signal(8)
        busy = Signal()
        # The image check, word by word.
        rle, seen_loop, after_loop, seen_end, bad = (Signal(name=n) for n in
                                                     ("rle", "seen_loop", "after_loop", "seen_end", "bad"))
        timer = Signal(range(self.timeout_cycles + 1))

        # Reply requests (one cycle), taken by the reply engine below. The command answered is always
        # ``command``: it is cleared at the sync, so a timeout before the command byte answers command 0.
        reply = Signal()
        reply_ack = Signal()
        reply_reason = Signal(range(max(p.REASONS) + 1))

        def refuse(reason):
            m.d.comb += [reply.eq(1), reply_reason.eq(reason)]
            m.next = "hunt"

        def accept():
            m.d.comb += [reply.eq(1), reply_ack.eq(1)]
            m.next = "hunt"

        in_body = Signal()
        with m.If(valid | ~in_body):
            m.d.sync += timer.eq(0)
        with m.Else():
            m.d.sync += timer.eq(timer + 1)
        # Registered, to keep the wide compare off the parser's paths (Fmax): high in the timer's last cycle.
        expired = Signal()
        m.d.sync += expired.eq(in_body & ~valid & (timer == self.timeout_cycles - 2))
        timed_out = expired & ~valid
        # The strobes to the sequencer are registered (one cycle later, which nothing minds): the CRC compare
        # and the FSM would otherwise feed the sequencer's fetch engine in the same cycle. What they qualify
        # still holds a cycle later (the count, layout and CRC registers), so only the strobes cost
        # flip-flops. ``rx_data`` is read only in its ``valid`` cycle.
        m.d.sync += [self.load.eq(0), self.hold.eq(0), self.run.eq(0)]
        # An accepted LOAD's CRC is the computed one (it equalled the received one), which stays in ``crc``
        # until the next frame's sync.
        m.d.comb += [self.load_words.eq(count[1:]), self.load_crc.eq(crc), self.load_rle.eq(rle)]

        crc_en = Signal()       # the CRC covers the command, the length and the payload
        with m.If(valid & crc_en):
            m.d.sync += crc.eq(crc16_byte(crc, byte))
        word = Cat(byte, word_hi)

        with m.FSM():
            with m.State("hunt"), m.If(valid & (byte == p.SYNC[0])):
                m.next = "sync1"
            with m.State("sync1"), m.If(valid):
                m.next = "hunt"
                with m.If(byte == p.SYNC[1]):
                    m.d.sync += [crc.eq(p.CRC_INIT), command.eq(0)]
                    m.next = "command"
                with m.Elif(byte == p.SYNC[0]):
                    m.next = "sync1"
            with m.State("command"):
                m.d.comb += [in_body.eq(1), crc_en.eq(1)]
                with m.If(timed_out):
                    m.next = "hunt"
                with m.Elif(valid):
                    m.d.sync += [command.eq(byte), busy.eq(self.switching), count.eq(0),
                                 rle.eq(0), seen_loop.eq(0), after_loop.eq(0), seen_end.eq(0), bad.eq(0)]
                    m.next = "length-hi"
            with m.State("length-hi"):
                m.d.comb += [in_body.eq(1), crc_en.eq(1)]
                with m.If(timed_out):
                    m.next = "hunt"
                with m.Elif(valid):
                    high_bits = len(left) - 8
                    if high_bits > 0:
                        m.d.sync += [left[8:].eq(byte[:high_bits]), over.eq(byte[high_bits:] != 0)]
                    else:
                        m.d.sync += over.eq(byte != 0)
                    m.next = "length-lo"
            with m.State("length-lo"):
                m.d.comb += [in_body.eq(1), crc_en.eq(1)]
                with m.If(timed_out):
                    m.next = "hunt"
                with m.Elif(valid):
                    value = Cat(byte, left[8:])
                    with m.If(over | (value > self.max_length)):
                        refuse(p.TOO_LONG)
                    with m.Else():
                        m.d.sync += [left.eq(value), last.eq(value == 1)]
                        m.next = "payload"
                        with m.If(value == 0):
                            m.next = "crc-hi"
            with m.State("payload"):
                m.d.comb += [in_body.eq(1), crc_en.eq(1)]
                with m.If(timed_out):
                    m.next = "hunt"
                with m.Elif(valid):
                    m.d.sync += [count.eq(count + 1), left.eq(left - 1), last.eq(left == 2)]
                    with m.If(last):
                        m.next = "crc-hi"
                    with m.If(~count[0]):
                        m.d.sync += word_hi.eq(byte)
                    with m.Else():
                        self._check_word(m, word, count[1:], rle, seen_loop, after_loop, seen_end, bad)
                        m.d.comb += [self.write_addr.eq(count[1:]), self.write_data.eq(word),
                                     self.write_en.eq((command == p.LOAD) & ~busy)]
            with m.State("crc-hi"):
                m.d.comb += in_body.eq(1)
                with m.If(timed_out):
                    m.next = "hunt"
                with m.Elif(valid):
                    m.d.sync += crc_hi_ok.eq(byte == crc[8:])
                    m.next = "crc-lo"
            with m.State("crc-lo"):
                m.d.comb += in_body.eq(1)
                with m.If(timed_out):
                    m.next = "hunt"
                with m.Elif(valid):
                    with m.If(~crc_hi_ok | (byte != crc[:8])):
                        refuse(p.BAD_CRC)
                    with m.Elif(command == p.LOAD):
                        with m.If(busy):
                            refuse(p.BUSY)
                        with m.Elif(count[0] | bad | ~seen_end):
                            refuse(p.BAD_IMAGE)
                        with m.Else():
                            accept()
                            m.d.sync += self.load.eq(1)
                    with m.Elif((count == 0) & ((command == p.QUERY) | (command == p.HOLD) | (command == p.RUN))):
                        accept()
                        m.d.sync += [self.hold.eq(command == p.HOLD), self.run.eq(command == p.RUN)]
                    with m.Else():
                        refuse(p.BAD_COMMAND)

        # The timeout's refusal, the same in every state of the frame's body (where alone it can fall due).
        with m.If(timed_out):
            m.d.comb += [reply.eq(1), reply_reason.eq(p.TIMEOUT)]
        self._replies(m, reply, reply_ack, reply_reason, command)
        return m

    @staticmethod
    def _check_word(m, word, address, rle, seen_loop, after_loop, seen_end, bad):
        """One word of a LOAD against the image rules (``accepts_image``), updating the check's flags."""
        control = word[12:] == 0xF
        m.d.sync += after_loop.eq(0)
        with m.If(seen_end):
            m.d.sync += bad.eq(1)       # anything after END: END must be the last word
        with m.If(address == 0):
            m.d.sync += rle.eq(word[0])
            with m.If((word != HEADER_PLAIN) & (word != HEADER_RLE)):
                m.d.sync += bad.eq(1)
        with m.Elif(word == LOOP):
            m.d.sync += [seen_loop.eq(1), after_loop.eq(1)]
            with m.If(seen_loop):
                m.d.sync += bad.eq(1)
        with m.Elif(word == END):
            m.d.sync += seen_end.eq(1)
            with m.If(~seen_loop | after_loop):
                m.d.sync += bad.eq(1)
        with m.Elif(control | (~rle & (word[12:] != 0))):
            m.d.sync += bad.eq(1)

    def _replies(self, m, request, request_ack, request_reason, command):
        """The reply engine: counters, and one 18-byte reply frame per request while idle."""
        # The request is registered (the reply starts a cycle later, which nothing minds): the parser's
        # verdict would otherwise run on through the counters' enables and the latches below in the same
        # cycle, the iCEBreaker's critical path. ``command`` holds until the next frame's command byte.
        reply, ack, reason = Signal(), Signal(), Signal.like(request_reason)
        m.d.sync += [reply.eq(request), ack.eq(request_ack), reason.eq(request_reason)]
        good = Signal(16)
        rejected = Signal(16)
        with m.If(reply & ack):
            m.d.sync += good.eq(good + 1)
        with m.If(reply & ~ack):
            m.d.sync += rejected.eq(rejected + 1)

        # Only as wide as what they hold: ACK or NAK, and a reason code.
        r_ack = Signal()
        r_command = Signal(8)
        r_reason = Signal(range(max(p.REASONS) + 1))
        crc = Signal(16)
        flags = Cat(self.held, self.switching)
        words = self.image_words.as_unsigned()
        frame = [p.SYNC[0], p.SYNC[1], Mux(r_ack, p.ACK, p.NAK), 0, p.REPLY_LENGTH, r_command, r_reason,
                 words[8:], words[:8], self.image_crc[8:], self.image_crc[:8], good[8:], good[:8],
                 rejected[8:], rejected[:8], flags, crc[8:], crc[:8]]
        assert len(frame) == p.REPLY_LENGTH + 7
        # The byte being sent, one-hot (a bit walking up; all zero when idle): each byte is its field ANDed
        # with its bit and all are ORed: no index decoder and no 18-way case statement (constant bytes and
        # bits fold away). Against a binary index and a case, this took the loader from 465 to 396 LUTs.
        sending = Signal(len(frame))
        data = 0
        for i, value in enumerate(frame):
            value = Const(value, 8) if isinstance(value, int) else value.as_unsigned()
            if isinstance(value, Const) and value.value == 0:
                continue
            data = data | Mux(sending[i], value, 0)
        # tx_valid from a flip-flop, not an OR of ``sending``'s 18 bits: it feeds the transmitter's ready
        # and back into ``sending``'s enable, which was the iCEBreaker's critical path.
        active = Signal()
        m.d.comb += [self.tx_data.eq(data), self.tx_valid.eq(active)]
        with m.If(active & self.tx_ready):
            m.d.sync += sending.eq(sending << 1)      # past the last byte: all zero
            with m.If(sending[2:len(frame) - 2] != 0):
                m.d.sync += crc.eq(crc16_byte(crc, self.tx_data))
            with m.If(sending[len(frame) - 1]):
                m.d.sync += active.eq(0)
        with m.If(reply & ~active):
            m.d.sync += [active.eq(1), sending.eq(1), crc.eq(p.CRC_INIT), r_ack.eq(ack), r_command.eq(command),
                         r_reason.eq(reason)]
