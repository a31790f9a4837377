"""The download protocol's one definition (hdl/protocol.py): CRC, frames, replies and the reference receiver."""

import numpy as np
import pytest
from gaitkit.gait_compiler import compile_sequence
from gaitkit.hdl import protocol as p
from gaitkit.sim.sequence import load_sequence

from tests.cli import GAITS
from tests.gait_compiler.sequences import random_sequence


def tripod():
    return compile_sequence(load_sequence(GAITS / "tripod.json"))


def test_crc_check_value():
    # The catalogue's check value of CRC-16/CCITT-FALSE, and continuing a CRC is the CRC of the concatenation.
    assert p.crc16(b"123456789") == 0x29B1
    assert p.crc16(b"56789", p.crc16(b"1234")) == 0x29B1


def test_worked_example_of_docs():
    from tests.cli import ROOT

    docs = (ROOT / "docs" / "download.md").read_text(encoding="utf-8")
    image = compile_sequence(load_sequence(GAITS / "tripod.json"))
    crc = p.image_crc(image.words[:image.used])
    assert p.crc16(bytes([0x51, 0, 0])) == 0xA562
    for data in (p.frame(p.QUERY), p.load_frame(image), p.Reply(p.ACK, p.QUERY, 0, p.Status(9, crc, 4, 0, 0)).encode(),
                 p.Reply(p.NAK, p.LOAD, p.BAD_CRC, p.Status(9, crc, 4, 1, 0)).encode()):
        assert data.hex(" ") in docs
    data = p.load_frame(image)
    assert data[:5] == bytes([0xA5, 0x5A, 0x4C, 0, 2 * image.used])
    assert data[5:7] == b"\xfa\x10" and data[-4:-2] == b"\xff\xfe"
    assert int.from_bytes(data[-2:], "big") == p.image_crc(image.words[:image.used])


def test_reply_round_trip():
    reply = p.Reply(p.NAK, p.LOAD, p.BAD_CRC, p.Status(7, 0xBEEF, 3, 65535, p.FLAG_HELD))
    assert p.parse_reply(b"\x00garbage" + reply.encode()) == reply
    data = bytearray(reply.encode())
    data[8] ^= 1
    with pytest.raises(p.ProtocolError, match=r"^reply CRC 0x[0-9A-F]{4}, computed 0x[0-9A-F]{4}$"):
        p.parse_reply(data)
    assert reply.describe() == "LOAD refused: bad CRC (NAK 1)"


def test_accepts_image_is_the_compilers_rules():
    rng = np.random.default_rng(3)
    for _ in range(30):
        image = compile_sequence(random_sequence(rng, max_tail=8, max_cycle=12), rle=bool(rng.integers(2)))
        words = image.words[:image.used]
        assert p.accepts_image(words, 256)
        assert not p.accepts_image(words, image.used - 1)       # does not fit
        assert not p.accepts_image(words[:-1], 256)             # truncated
        assert not p.accepts_image((*words, 0), 256)            # END not last
    assert not p.accepts_image((0xFA10, 0xFFFF, 0xFFFE), 256)   # empty cycle
    assert not p.accepts_image((0xFA10, 0xFFFF, 1, 0xFFFF, 2, 0xFFFE), 256)
    assert not p.accepts_image((0xFA10, 0xFFFF, 0x1001, 0xFFFE), 256)   # a plain word above 0xFFF
    assert p.accepts_image((0xFA11, 0xFFFF, 0x1001, 0xFFFE), 256)


def test_receiver_accepts_a_load_after_garbage_and_switches_at_a_boundary():
    image = tripod()
    start = (0xFA10, 0xFFFF, 0x123, 0xFFFE)
    receiver = p.Receiver(start, 256)
    replies = [r for b in b"\xa5\x00\xa5\xa5\x13" + p.load_frame(image) if (r := receiver.byte(b))]
    assert len(replies) == 1 and replies[0].ok and replies[0].status.switching
    assert replies[0].status.image_crc == p.image_crc(start)
    busy = [r for b in p.load_frame(image) if (r := receiver.byte(b))]
    assert busy[0].reason == p.BUSY
    receiver.boundary()
    status = receiver.status()
    assert (status.image_words, status.image_crc, status.good, status.rejected, status.flags) == (
        image.used, p.image_crc(image.words[:image.used]), 1, 1, 0)


@pytest.mark.parametrize(("edit", "reason"), [
    (lambda f: f[:-1] + bytes([f[-1] ^ 0x10]), p.BAD_CRC),
    (lambda f: p.frame(p.LOAD, bytes(514)), p.TOO_LONG),
    (lambda f: p.frame(p.LOAD, f[5:-4]), p.BAD_IMAGE),
    (lambda f: p.frame(p.LOAD, f[5:-2] + b"\x00"), p.BAD_IMAGE),
    (lambda f: p.frame(0x99), p.BAD_COMMAND),
    (lambda f: p.frame(p.QUERY, b"\x00"), p.BAD_COMMAND),
], ids=["crc", "too-long", "truncated-image", "odd-length", "unknown-command", "query-with-payload"])
def test_receiver_refusals(edit, reason):
    receiver = p.Receiver(tripod().words[:tripod().used], 256)
    replies = [r for b in edit(p.load_frame(tripod())) if (r := receiver.byte(b))]
    assert [(r.kind, r.reason) for r in replies] == [(p.NAK, reason)]
    assert receiver.pending is None


def test_receiver_timeout_between_bytes():
    receiver = p.Receiver(tripod().words[:tripod().used], 256)
    for b in p.load_frame(tripod())[:9]:
        assert receiver.byte(b) is None
    reply = receiver.gap()
    assert (reply.kind, reply.command, reply.reason) == (p.NAK, p.LOAD, p.TIMEOUT)
    assert receiver.gap() is None      # hunting again: a gap is no frame
