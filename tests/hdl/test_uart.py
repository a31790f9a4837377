# amaranth: UnusedElaboratable=no
"""The UART at bit level in amaranth.sim: the receiver against waveforms built here from the 8N1 definition
(every byte value, baud rates off by +-2 %, glitches, framing errors, false starts, back-to-back bytes) and
the transmitter's waveform measured edge by edge."""

import numpy as np
import pytest
from amaranth.hdl import Module, Signal
from amaranth.lib import wiring
from amaranth.sim import Simulator
from gaitkit.hdl.uart import UartRx, UartTx, divisor

#: Cycles per bit in these tests: small for speed, large enough for a 2-cycle glitch filter.
CYCLES = 16


class Counted(wiring.Component):
    """``dut`` beside a free-running cycle counter, so events can be timestamped."""

    def __init__(self, dut):
        self.dut = dut
        self.cycle = Signal(32)
        super().__init__({})

    def elaborate(self, platform):
        m = Module()
        m.submodules.dut = self.dut
        m.d.sync += self.cycle.eq(self.cycle + 1)
        return m


def byte_bits(value, stop=1):
    """The 10 line levels of one 8N1 character: start, data LSB first, stop."""
    return [0, *((value >> i) & 1 for i in range(8)), stop]


def waveform(chars, period, idle=3.0):
    """``(level, cycles)`` segments for ``chars`` (lists of bit levels) sent back to back at ``period`` cycles
    per bit (a float: a baud rate off the nominal), after and before ``idle`` bits of high line."""
    levels = [1] * round(idle * 4) + [bit for char in chars for bit in char] + [1] * round(idle * 4)
    # Idle bits are a quarter bit each, so the edges of every character fall on the exact fractional grid.
    times, t = [], 0.0
    for index, _ in enumerate(levels):
        times.append(round(t))
        t += period / 4 if index < round(idle * 4) or index >= len(levels) - round(idle * 4) else period
    times.append(round(t))
    return [(level, times[i + 1] - times[i]) for i, level in enumerate(levels)]


def run_rx(segments, cycles=CYCLES):
    """Drive the receiver's line with ``segments``; the events it reported: ``("byte", value)``/``("error",)``."""
    dut = UartRx(cycles)
    top = Counted(dut)
    events = []

    async def drive(ctx):
        for level, length in segments:
            ctx.set(dut.rx, level)
            if length:
                await ctx.tick().repeat(length)
        await ctx.tick().repeat(2 * cycles)

    async def collect(ctx):
        while True:
            valid, error = await ctx.changed(dut.valid, dut.error)
            if valid:
                events.append(("byte", ctx.get(dut.data)))
            if error:
                events.append(("error",))

    simulator = Simulator(top)
    simulator.add_clock(1e-6)
    simulator.add_testbench(drive)
    simulator.add_testbench(collect, background=True)
    simulator.run()
    return events


def test_every_byte_value_back_to_back():
    values = list(range(256))
    events = run_rx(waveform([byte_bits(v) for v in values], CYCLES))
    assert events == [("byte", v) for v in values]


@pytest.mark.parametrize("error", [-0.02, 0.02], ids=["2%-slow", "2%-fast"])
def test_baud_off_by_two_percent(error):
    rng = np.random.default_rng(7)
    values = [0x00, 0xFF, 0x55, 0xAA, 0x01, 0x80, *(int(v) for v in rng.integers(0, 256, 40))]
    # A sender 2 % fast has shorter bits: period = nominal / (1 + error).
    events = run_rx(waveform([byte_bits(v) for v in values], CYCLES / (1 + error)))
    assert events == [("byte", v) for v in values]


def test_glitches_shorter_than_the_filter_are_ignored():
    filter_cycles = UartRx(CYCLES).filter_cycles
    assert filter_cycles == 2
    glitch = filter_cycles - 1
    # On the idle line: no start bit.
    idle = [(1, 20), (0, glitch), (1, 30), (0, glitch), (1, 3), (0, glitch), (1, 40)]
    assert run_rx(idle) == []
    # Inside every bit of 0x5A and 0xC3, at the sampling point, inverting the bit.
    segments = [(1, 20)]
    for value in (0x5A, 0xC3):
        for level in byte_bits(value):
            half = CYCLES // 2
            segments += [(level, half - 1), (1 - level, glitch), (level, CYCLES - half + 1 - glitch)]
    segments.append((1, 40))
    assert run_rx(segments) == [("byte", 0x5A), ("byte", 0xC3)]


def test_a_low_shorter_than_half_a_bit_is_no_start_bit():
    # Longer than the filter, shorter than half a bit: gone when the start bit is checked mid-bit.
    segments = [(1, 20), (0, CYCLES // 2 - 3), (1, 2 * CYCLES), *waveform([byte_bits(0x3C)], CYCLES)]
    assert run_rx(segments) == [("byte", 0x3C)]


def test_framing_error_then_recovery():
    # A character with its stop bit low, the line held low (a break), then high and a good byte; and a
    # framing error straight followed by a good character.
    bad = byte_bits(0x96, stop=0)
    segments = [*waveform([bad], CYCLES, idle=1)[:-4], (0, 5 * CYCLES), (1, 3 * CYCLES),
                *waveform([byte_bits(0x69)], CYCLES)]
    assert run_rx(segments) == [("error",), ("byte", 0x69)]
    # Stop low for exactly one bit, then at once a good character: recovered at its start bit.
    events = run_rx(waveform([bad, [1, 1], byte_bits(0x42), byte_bits(0x24)], CYCLES))
    assert events == [("error",), ("byte", 0x42), ("byte", 0x24)]


def run_tx(values, cycles=CYCLES, gap=0):
    """Send ``values`` (waiting ``gap`` cycles between handshakes); the tx line's edges as (cycle, level)."""
    dut = UartTx(cycles)
    top = Counted(dut)
    edges = []

    async def send(ctx):
        for value in values:
            ctx.set(dut.data, value)
            ctx.set(dut.valid, 1)
            while not ctx.get(dut.ready):
                await ctx.tick()
            await ctx.tick()            # the byte is taken at this edge
            ctx.set(dut.valid, 0)
            # Busy for the character's 10 bits less the last cycle (checked by the loop above).
            await ctx.tick().repeat(10 * cycles - 1)
            if gap:
                await ctx.tick().repeat(gap)
        await ctx.tick().until(dut.ready)
        await ctx.tick().repeat(cycles)

    async def watch(ctx):
        edges.append((ctx.get(top.cycle), ctx.get(dut.tx)))
        while True:
            await ctx.changed(dut.tx)
            edges.append((ctx.get(top.cycle), ctx.get(dut.tx)))

    simulator = Simulator(top)
    simulator.add_clock(1e-6)
    simulator.add_testbench(send)
    simulator.add_testbench(watch, background=True)
    simulator.run()
    return edges


def decode_line(edges, cycles):
    """The bytes on a line given by its edges, each bit exactly ``cycles`` long (asserted)."""
    levels = []
    for (start, level), (end, _) in zip(edges, edges[1:], strict=False):
        assert (end - start) % cycles == 0 or level == 1, f"a low of {end - start} cycles at {start}"
        levels += [level] * ((end - start) // cycles)
    levels += [1] * 10      # the line stays idle after the last edge
    values, i = [], levels.index(0) if 0 in levels else len(levels)
    while i + 10 <= len(levels):
        char = levels[i:i + 10]
        assert char[0] == 0 and char[9] == 1
        values.append(sum(bit << k for k, bit in enumerate(char[1:9])))
        i += 10
        while i < len(levels) and levels[i] == 1:
            i += 1
    return values


def test_tx_every_byte_value_back_to_back():
    values = list(range(256))
    edges = run_tx(values)
    assert edges[0][1] == 1
    # Back to back: the last start bit (0xFF's, whose rise ends it) starts 10 bits per character after the first.
    assert edges[-1][0] - edges[1][0] == 10 * CYCLES * (len(values) - 1) + CYCLES
    assert decode_line(edges[1:], CYCLES) == values


def test_tx_into_rx():
    values = [0x00, 0xFF, 0xA5, 0x5A, 0x12]
    edges = run_tx(values, gap=7)
    segments = [(level, end - start) for (start, level), (end, _) in zip(edges, edges[1:], strict=False)]
    assert run_rx([*segments, (1, 3 * CYCLES)]) == [("byte", v) for v in values]


def test_divisor():
    assert divisor(12_000_000, 115_200) == 104
    with pytest.raises(ValueError, match=r"^baud must leave at least 8 clock cycles per bit at 12000000 Hz, "
                                         r"got 3000000$"):
        divisor(12_000_000, 3_000_000)
    with pytest.raises(ValueError, match=r"^baud must be within 1 % of clock_hz / a whole number of cycles, "
                                         r"got 1150000$"):
        divisor(12_000_000, 1_150_000)
    with pytest.raises(ValueError, match=r"^cycles must be >= 8, got 7$"):
        UartRx(7)
