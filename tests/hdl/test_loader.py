# amaranth: UnusedElaboratable=no
"""The loader gateware with a loadable sequencer, byte by byte in amaranth.sim, against the protocol's
reference receiver (hdl/protocol.py): every reply byte, over named cases and a seeded corruption campaign."""

import numpy as np
import pytest
from amaranth.hdl import Module
from amaranth.lib import wiring
from amaranth.sim import Simulator
from gaitkit.gait_compiler import compile_sequence
from gaitkit.hdl import protocol as p
from gaitkit.hdl.loader import Loader, crc16_byte
from gaitkit.hdl.sequencer import Sequencer
from gaitkit.sim.sequence import load_sequence

from tests.cli import GAITS

DEPTH = 64
TIMEOUT = 40
#: Cycles from one received byte to the next: more than a reply's 18, so no reply is ever dropped here.
BYTE_CYCLES = 4


class Bench(wiring.Component):
    """A :class:`Loader` wired to a loadable :class:`Sequencer`, as in the controller; ``advance`` is driven
    by the test (activation boundaries) and the transmitter always takes a byte."""

    def __init__(self, image):
        self.sequencer = Sequencer(image.words, image.rle, loadable=True)
        self.loader = Loader(DEPTH, TIMEOUT)
        super().__init__({})

    def elaborate(self, platform):
        m = Module()
        m.submodules.sequencer = s = self.sequencer
        m.submodules.loader = ld = self.loader
        m.d.comb += ld.tx_ready.eq(1)
        for name in ("write_addr", "write_data", "write_en", "load", "load_words", "load_crc", "load_rle", "hold",
                     "run"):
            m.d.comb += getattr(s, name).eq(getattr(ld, name))
        for name in ("image_words", "image_crc", "switching", "held"):
            m.d.comb += getattr(ld, name).eq(getattr(s, name))
        return m


def image(name="tripod", rle=False):
    return compile_sequence(load_sequence(GAITS / f"{name}.json"), rle=rle, depth=DEPTH)


def run(start, events):
    """Play ``events`` (``("byte", b)``, ``("gap",)``, ``("boundary",)``) on the gateware; the bytes it sent,
    and the sequencer's (image_words, image_crc) at the end."""
    bench = Bench(start)
    ld, seq = bench.loader, bench.sequencer
    sent = bytearray()
    state = []

    async def drive(ctx):
        for event in events:
            if event[0] == "byte":
                ctx.set(ld.rx_data, event[1])
                ctx.set(ld.rx_valid, 1)
                await ctx.tick()
                ctx.set(ld.rx_valid, 0)
                await ctx.tick().repeat(BYTE_CYCLES - 1)
            elif event[0] == "gap":
                await ctx.tick().repeat(TIMEOUT + 2)
            else:
                await ctx.tick().repeat(2 * (p.REPLY_LENGTH + 7))  # a reply reads the status as it is sent
                ctx.set(seq.advance, 1)
                await ctx.tick()
                ctx.set(seq.advance, 0)
                await ctx.tick().repeat(8)
        await ctx.tick().repeat(2 * (p.REPLY_LENGTH + 7))
        state.append((ctx.get(seq.image_words), ctx.get(seq.image_crc)))

    async def collect(ctx):
        while True:
            await ctx.posedge(ld.tx_valid)
            async for _, _, valid, data in ctx.tick().sample(ld.tx_valid, ld.tx_data):
                if not valid:
                    break
                sent.append(data)

    simulator = Simulator(bench)
    simulator.add_clock(1e-6)
    simulator.add_testbench(drive)
    simulator.add_testbench(collect, background=True)
    simulator.run()
    return bytes(sent), state[0]


def reference(start, events):
    receiver = p.Receiver(start.words[:start.used], DEPTH)
    replies = bytearray()
    for event in events:
        if event[0] == "boundary":
            receiver.boundary()
            continue
        reply = receiver.byte(event[1]) if event[0] == "byte" else receiver.gap()
        if reply is not None:
            replies += reply.encode()
    return bytes(replies), (len(receiver.image), receiver.crc)


def check(start, events):
    """The gateware's replies and final image equal the reference's; returns the replies parsed."""
    sent, state = run(start, events)
    expected, expected_state = reference(start, events)
    assert sent == expected
    assert state == expected_state
    replies, rest = [], expected
    while rest:
        replies.append(p.parse_reply(rest[:p.REPLY_LENGTH + 7]))
        rest = rest[p.REPLY_LENGTH + 7:]
    return replies


def stream(*parts):
    """Events from frames/bytes (sent byte by byte) and the strings "gap" and "boundary"."""
    events = []
    for part in parts:
        if isinstance(part, str):
            events.append((part,))
        else:
            events += [("byte", b) for b in part]
    return events


def test_crc16_byte_is_the_protocols_crc():
    from amaranth.hdl import Signal

    crc, byte, out = Signal(16), Signal(8), Signal(16)
    m = Module()
    m.d.comb += out.eq(crc16_byte(crc, byte))
    cases = [(c, b) for c in (0xFFFF, 0x1234, 0x8001) for b in range(256)]
    values = []

    async def testbench(ctx):
        for c, b in cases:
            ctx.set(crc, c)
            ctx.set(byte, b)
            values.append(ctx.get(out))

    simulator = Simulator(m)
    simulator.add_testbench(testbench)
    simulator.run()
    assert values == [p.crc16(bytes([b]), c) for c, b in cases]


def test_load_switches_at_the_boundary_and_query_reports_it():
    start, new = image("tripod"), image("wave", rle=True)
    replies = check(start, stream(p.frame(p.QUERY), p.load_frame(new), p.frame(p.QUERY), p.load_frame(new),
                                  "boundary", p.frame(p.QUERY)))
    assert [(r.kind, r.reason) for r in replies] == [(p.ACK, 0), (p.ACK, 0), (p.ACK, 0), (p.NAK, p.BUSY),
                                                     (p.ACK, 0)]
    assert replies[2].status.switching and not replies[4].status.switching
    assert replies[4].status.image_crc == p.image_crc(new.words[:new.used])
    assert (replies[4].status.good, replies[4].status.rejected) == (4, 1)


@pytest.mark.parametrize("case", [
    "bad-crc", "too-long", "bad-image", "odd-length", "timeout", "unknown-command", "garbage-then-good",
    "hold-run",
])
def test_named_cases(case):
    start, new = image("tripod"), image("ripple")
    good = p.load_frame(new)
    parts = {
        "bad-crc": [good[:-1] + bytes([good[-1] ^ 1])],
        "too-long": [p.frame(p.LOAD, bytes(2 * DEPTH + 2))[:7], "gap"],
        "bad-image": [p.frame(p.LOAD, p.load_payload(new)[:-2] + b"\xff\x00")],
        "odd-length": [p.frame(p.LOAD, p.load_payload(new) + b"\x00")],
        "timeout": [good[:12], "gap", p.frame(p.QUERY)],
        "unknown-command": [p.frame(0x00), p.frame(p.HOLD, b"\x01")],
        "garbage-then-good": [b"\x00\xa5\xa5\x00\x5a\xa5\x5a\xff\xff\xff", "gap", good, "boundary"],
        "hold-run": [p.frame(p.HOLD), "boundary", p.frame(p.QUERY), p.frame(p.RUN), "boundary", p.frame(p.QUERY)],
    }[case]
    replies = check(start, stream(*parts))
    assert replies, "every case gets a reply"


def corruption_events(rng, start, frames):
    """A seeded stream of ``frames`` corrupted frames (bit flips, truncations, wrong CRCs, oversize lengths,
    garbage between frames), each followed by a gap so the next starts clean, then one good LOAD."""
    good_images = [image(n, rle) for n in ("wave", "ripple") for rle in (False, True)]
    events = []
    kinds = []
    for _ in range(frames):
        data = bytearray(p.load_frame(good_images[int(rng.integers(len(good_images)))]) if rng.random() < 0.7
                         else p.frame(int(rng.choice([p.QUERY, p.HOLD, p.RUN]))))
        kind = int(rng.integers(5))
        if kind == 0:       # 1 to 3 bit flips after the sync bytes: CRC-16/CCITT catches them all
            for position in rng.choice(np.arange(16, 8 * len(data)), size=int(rng.integers(1, 4)), replace=False):
                data[position // 8] ^= 1 << (position % 8)
        elif kind == 1:     # truncated
            data = data[:int(rng.integers(3, len(data)))]
        elif kind == 2:     # wrong CRC
            data[-2:] = ((int.from_bytes(data[-2:], "big") + int(rng.integers(1, 65536))) & 0xFFFF).to_bytes(2, "big")
        elif kind == 3:     # oversize length
            data[3:5] = int(rng.integers(2 * DEPTH + 1, 65536)).to_bytes(2, "big")
        else:               # garbage (which may hold sync bytes) before a frame with a flipped payload bit
            garbage = bytes(int(b) for b in rng.choice([0xA5, 0x5A, 0x00, 0xFF, 0x4C], size=int(rng.integers(1, 6))))
            data[-1] ^= 0x80
            data = bytearray(garbage) + data
        kinds.append(kind)
        events += [("byte", b) for b in data] + [("gap",)]
        if rng.random() < 0.2:
            events.append(("boundary",))
    events += [("byte", b) for b in p.load_frame(good_images[0])] + [("boundary",)]
    return events, kinds


def test_corruption_campaign_accepts_nothing_but_the_good_frame():
    rng = np.random.default_rng(1414)
    start = image("tripod")
    events, kinds = corruption_events(rng, start, 120)
    assert set(kinds) == set(range(5))
    replies = check(start, events)
    # Only the last frame, the good one, is acknowledged; QUERY/HOLD/RUN frames all carried a corruption too.
    assert [r.ok for r in replies] == [False] * (len(replies) - 1) + [True]
    assert replies[-1].command == p.LOAD
