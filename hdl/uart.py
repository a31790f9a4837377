"""An 8N1 UART: a receiver that samples mid-bit behind a glitch filter, and a transmitter.

Both count ``divisor = round(clock_hz / baud)`` clock cycles per bit (104 for 115200 baud at 12 MHz, 0.16 %
fast). The receiver's line passes a two-flip-flop synchroniser and then a filter that accepts a new level
only once it has held for ``filter_cycles = max(1, divisor // 8)`` cycles, so a glitch shorter than an eighth
of a bit is never seen; the filter delays every edge alike and so leaves the sampling points in place. A
start bit is the filtered line falling; it is checked again half a bit later (a shorter low was noise and is
ignored), and each data bit and the stop bit are sampled one ``divisor`` after the previous sample, mid-bit:
a baud rate off by up to about 4 % still lands every sample inside its bit. A stop bit that reads low is a
framing error: no byte, an ``error`` pulse, and the receiver waits for the line to be high (idle) before it
looks for the next start bit, so a break or a mis-synchronised stream never yields bytes from inside a byte.
"""

from amaranth.hdl import Cat, Const, Module, Signal
from amaranth.lib import wiring
from amaranth.lib.wiring import In, Out
from gaitkit.sim.servo import check_count

__all__ = ["DEFAULT_BAUD", "MIN_DIVISOR", "UartRx", "UartTx", "divisor"]

DEFAULT_BAUD = 115_200
#: Fewer cycles per bit leave no room for the glitch filter and the mid-bit sampling.
MIN_DIVISOR = 8


def divisor(clock_hz, baud):
    """Clock cycles per bit: ``round(clock_hz / baud)``; ``ValueError`` below :data:`MIN_DIVISOR` or when the
    rounding misses the baud rate by more than 1 %."""
    for name, value in (("clock_hz", clock_hz), ("baud", baud)):
        if isinstance(value, bool) or not isinstance(value, int | float) or not value > 0:
            raise ValueError(f"{name} must be a positive number, got {value!r}")
    cycles = round(clock_hz / baud)
    if cycles < MIN_DIVISOR:
        raise ValueError(f"baud must leave at least {MIN_DIVISOR} clock cycles per bit at {clock_hz} Hz, "
                         f"got {baud!r}")
    if abs(clock_hz / cycles - baud) > 0.01 * baud:
        raise ValueError(f"baud must be within 1 % of clock_hz / a whole number of cycles, got {baud!r}")
    return cycles


class UartRx(wiring.Component):
    """8N1 receiver, ``cycles`` clock cycles per bit (see :func:`divisor`).

    Members
    -------
    rx : ``In(1, init=1)``
        The serial line (idle high); asynchronous, synchronised inside.
    data : ``Out(8)``
        The last byte received, valid from the cycle ``valid`` pulses until the next character's first
        data bit (at least a bit and a half later).
    valid : ``Out(1)``
        High for one cycle when a byte with a good stop bit has arrived.
    error : ``Out(1)``
        High for one cycle when a stop bit read low (framing error; no byte).
    """

    def __init__(self, cycles):
        check_count("cycles", cycles, MIN_DIVISOR)
        self.cycles = cycles
        self.filter_cycles = max(1, cycles // 8)
        super().__init__({"rx": In(1, init=1), "data": Out(8), "valid": Out(1), "error": Out(1)})

    def elaborate(self, platform):
        m = Module()
        meta = Signal(init=1)
        synced = Signal(init=1)
        m.d.sync += [meta.eq(self.rx), synced.eq(meta)]

        line = Signal(init=1)
        disagree = Signal(range(self.filter_cycles + 1))
        with m.If(synced == line):
            m.d.sync += disagree.eq(0)
        with m.Elif(disagree == self.filter_cycles - 1):
            m.d.sync += [line.eq(synced), disagree.eq(0)]
        with m.Else():
            m.d.sync += disagree.eq(disagree + 1)

        timer = Signal(range(self.cycles))
        bits = Signal(range(9))
        shift = Signal(8)
        # The byte is read straight from the shift register, which holds still from the stop bit until
        # the next character's first data bit: no second 8-bit register.
        m.d.comb += self.data.eq(shift)
        m.d.sync += [self.valid.eq(0), self.error.eq(0)]
        with m.FSM():
            with m.State("wait-idle"), m.If(line):
                m.next = "idle"
            with m.State("idle"), m.If(~line):
                m.d.sync += timer.eq(self.cycles // 2 - 1)
                m.next = "start"
            with m.State("start"):
                m.d.sync += timer.eq(timer - 1)
                with m.If(timer == 0):
                    m.d.sync += [timer.eq(self.cycles - 1), bits.eq(0)]
                    # Still low mid-bit: a start bit. High again: noise, and the line is idle.
                    m.next = "data"
                    with m.If(line):
                        m.next = "idle"
            with m.State("data"):
                m.d.sync += timer.eq(timer - 1)
                with m.If(timer == 0):
                    m.d.sync += [timer.eq(self.cycles - 1), shift.eq(Cat(shift[1:], line)), bits.eq(bits + 1)]
                    with m.If(bits == 7):
                        m.next = "stop"
            with m.State("stop"):
                m.d.sync += timer.eq(timer - 1)
                with m.If(timer == 0):
                    with m.If(line):
                        m.d.sync += self.valid.eq(1)
                        m.next = "idle"
                    with m.Else():
                        m.d.sync += self.error.eq(1)
                        m.next = "wait-idle"
        return m


class UartTx(wiring.Component):
    """8N1 transmitter, ``cycles`` clock cycles per bit, with a valid/ready handshake.

    Members
    -------
    data : ``In(8)``
        The byte to send, taken in the cycle ``valid`` and ``ready`` are both high.
    valid : ``In(1)``
        ``data`` holds a byte to send.
    ready : ``Out(1)``
        The transmitter is idle and takes ``data`` this cycle if ``valid``.
    tx : ``Out(1, init=1)``
        The serial line (idle high).
    """

    def __init__(self, cycles):
        check_count("cycles", cycles, MIN_DIVISOR)
        self.cycles = cycles
        super().__init__({"data": In(8), "valid": In(1), "ready": Out(1), "tx": Out(1, init=1)})

    def elaborate(self, platform):
        m = Module()
        shift = Signal(9, init=0x1FF)   # data bits then the stop bit; the start bit goes straight to tx
        timer = Signal(range(self.cycles))
        bits = Signal(range(11))
        # Ready in the stop bit's last cycle too, so back-to-back characters follow without an idle cycle.
        last = (bits == 0) | ((bits == 1) & (timer == 0))
        m.d.comb += self.ready.eq(last)
        with m.If(last):
            with m.If(self.valid):
                m.d.sync += [self.tx.eq(0), shift.eq(Cat(self.data, Const(1, 1))), bits.eq(10),
                             timer.eq(self.cycles - 1)]
            with m.Else():
                m.d.sync += bits.eq(0)
        with m.Elif(timer == 0):
            m.d.sync += [self.tx.eq(shift[0]), shift.eq(Cat(shift[1:], Const(1, 1))), bits.eq(bits - 1),
                         timer.eq(self.cycles - 1)]
        with m.Else():
            m.d.sync += timer.eq(timer - 1)
        return m
