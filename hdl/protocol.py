"""The download line's frame protocol: one definition for the gateware (:mod:`hdl.loader`) and the host
(:mod:`hdl.link`, ``gaitkit upload``/``query``). Plain Python, no Amaranth: see ``docs/download.md``.

A frame, in either direction::

    SYNC0 SYNC1 CMD LEN_HI LEN_LO PAYLOAD[LEN] CRC_HI CRC_LO

``CRC`` is CRC-16/CCITT-FALSE (polynomial 0x1021, initial value 0xFFFF, no reflection, no final XOR) over
``CMD``, ``LEN`` and ``PAYLOAD``. The host sends LOAD (the payload is a compiled image's used words,
big-endian: header through END), QUERY, HOLD or RUN; the board answers every frame it parsed with one
reply, ACK or NAK, whose payload is always the :data:`REPLY_LENGTH` bytes of :class:`Status`.

:class:`Receiver` is the reference model of the board's receiver, byte by byte: the gateware is tested
against it, and the host uses its pieces (:func:`frame`, :func:`parse_reply`) to talk to a board.
"""

from dataclasses import dataclass

from gaitkit.gait_compiler import END
from gaitkit.gait_compiler.layout import scan
from gaitkit.sim.errors import InputError

__all__ = [
    "ACK", "COMMANDS", "CRC_INIT", "CRC_POLY", "HOLD", "LOAD", "MAX_LENGTH_BITS", "NAK", "QUERY", "REASONS",
    "REPLY_LENGTH", "RUN", "SYNC", "ProtocolError", "Receiver", "Reply", "Status", "accepts_image",
    "crc16", "frame", "image_crc", "load_frame", "load_payload", "parse_reply",
]

#: The two bytes every frame starts with. Garbage between frames is skipped by hunting for them.
SYNC = (0xA5, 0x5A)
CRC_POLY = 0x1021
CRC_INIT = 0xFFFF

LOAD = 0x4C     #: "L": payload is an image's used words; switched in at the next activation boundary
QUERY = 0x51    #: "Q": no payload; the reply's status is the answer
HOLD = 0x48     #: "H": no payload; from the next activation boundary no activation is applied (posture held)
RUN = 0x52      #: "R": no payload; play on from the next activation boundary
COMMANDS = {LOAD: "LOAD", QUERY: "QUERY", HOLD: "HOLD", RUN: "RUN"}

ACK = 0x06
NAK = 0x15

#: NAK reason codes (an ACK carries 0).
REASONS = {
    1: "bad CRC",
    2: "too long",
    3: "bad image",
    4: "timeout between bytes",
    5: "bad command",
    6: "busy: the previous image is not yet switched in",
}
BAD_CRC, TOO_LONG, BAD_IMAGE, TIMEOUT, BAD_COMMAND, BUSY = range(1, 7)

#: LEN is 16 bits on the wire.
MAX_LENGTH_BITS = 16
#: Reply payload: command, reason, image words (2), image CRC (2), good frames (2), rejected frames (2), flags.
REPLY_LENGTH = 11
FLAG_HELD = 1       #: the running gait is held (HOLD)
FLAG_SWITCHING = 2  #: an accepted image waits for the next activation boundary


def crc16(data, crc=CRC_INIT):
    """CRC-16/CCITT-FALSE of ``data`` (bytes), continuing from ``crc``: ``crc16(b"123456789") == 0x29B1``."""
    for byte in data:
        crc ^= byte << 8
        for _ in range(8):
            crc = (crc << 1 ^ CRC_POLY if crc & 0x8000 else crc << 1) & 0xFFFF
    return crc


def frame(command, payload=b""):
    """The bytes of one frame carrying ``command`` (any byte) and ``payload``."""
    payload = bytes(payload)
    if not 0 <= command <= 0xFF:
        raise ValueError(f"command must be a byte, got {command!r}")
    if len(payload) >= 1 << MAX_LENGTH_BITS:
        raise ValueError(f"payload must be under {1 << MAX_LENGTH_BITS} bytes, got {len(payload)}")
    body = bytes([command]) + len(payload).to_bytes(2, "big") + payload
    return bytes(SYNC) + body + crc16(body).to_bytes(2, "big")


def load_payload(image):
    """A LOAD frame's payload: ``image``'s used words (a :class:`gait_compiler.RomImage`), big-endian."""
    return b"".join(w.to_bytes(2, "big") for w in image.words[:image.used])


def load_frame(image):
    """The LOAD frame for ``image``."""
    return frame(LOAD, load_payload(image))


def image_crc(words):
    """The running-image CRC QUERY reports: the CRC field of the LOAD frame carrying ``words``."""
    payload = b"".join(int(w).to_bytes(2, "big") for w in words)
    return crc16(bytes([LOAD]) + len(payload).to_bytes(2, "big") + payload)


def accepts_image(words, depth):
    """Whether a LOAD of ``words`` is a valid image for a bank of ``depth`` words: a header, one LOOP, a
    non-empty cycle, END as the last word, nothing reserved (:func:`gait_compiler.layout.scan`'s rules)."""
    words = tuple(words)
    if not words or len(words) > depth or words[-1] != END:
        return False
    try:
        scan(words)
    except InputError:
        return False
    return True


@dataclass(frozen=True)
class Status:
    """What every reply reports about the board."""

    image_words: int    #: the running image's used words
    image_crc: int      #: its :func:`image_crc`
    good: int           #: frames ACKed since reset (16 bits, wrapping)
    rejected: int       #: frames NAKed since reset (16 bits, wrapping)
    flags: int          #: :data:`FLAG_HELD` | :data:`FLAG_SWITCHING`

    @property
    def held(self):
        return bool(self.flags & FLAG_HELD)

    @property
    def switching(self):
        return bool(self.flags & FLAG_SWITCHING)

    def line(self):
        """One line for a user."""
        state = "held" if self.held else "playing"
        switching = ", a new image waits for the next activation" if self.switching else ""
        return (f"{state} an image of {self.image_words} words, CRC 0x{self.image_crc:04X}{switching}; "
                f"{self.good} frames accepted, {self.rejected} rejected")


@dataclass(frozen=True)
class Reply:
    """One reply frame: ACK or NAK, the command it answers, the reason (0 for an ACK) and the status."""

    kind: int
    command: int
    reason: int
    status: Status

    @property
    def ok(self):
        return self.kind == ACK

    def encode(self):
        s = self.status
        payload = (bytes([self.command, self.reason]) + s.image_words.to_bytes(2, "big")
                   + s.image_crc.to_bytes(2, "big") + (s.good & 0xFFFF).to_bytes(2, "big")
                   + (s.rejected & 0xFFFF).to_bytes(2, "big") + bytes([s.flags]))
        return frame(self.kind, payload)

    def describe(self):
        name = COMMANDS.get(self.command, f"command 0x{self.command:02X}")
        if self.ok:
            return f"{name} acknowledged"
        return f"{name} refused: {REASONS.get(self.reason, f'reason {self.reason}')} (NAK {self.reason})"


class ProtocolError(ValueError):
    """Bytes that are not a well-formed reply."""


def parse_reply(data):
    """The :class:`Reply` in ``data`` (exactly one frame, leading garbage skipped); :class:`ProtocolError`."""
    data = bytes(data)
    start = data.find(bytes(SYNC))
    if start < 0:
        raise ProtocolError(f"no sync bytes in {data[:16].hex()}")
    body = data[start + 2:]
    if len(body) < 5:
        raise ProtocolError(f"a reply frame needs at least 7 bytes, got {len(body) + 2}")
    length = int.from_bytes(body[1:3], "big")
    if length != REPLY_LENGTH or len(body) < 3 + length + 2:
        raise ProtocolError(f"reply length {length} (with {len(body) - 5} payload bytes), expected {REPLY_LENGTH}")
    crc = int.from_bytes(body[3 + length:5 + length], "big")
    if crc16(body[:3 + length]) != crc:
        raise ProtocolError(f"reply CRC 0x{crc:04X}, computed 0x{crc16(body[:3 + length]):04X}")
    kind = body[0]
    if kind not in (ACK, NAK):
        raise ProtocolError(f"reply kind 0x{kind:02X} is neither ACK nor NAK")
    p = body[3:3 + length]
    status = Status(int.from_bytes(p[2:4], "big"), int.from_bytes(p[4:6], "big"), int.from_bytes(p[6:8], "big"),
                    int.from_bytes(p[8:10], "big"), p[10])
    return Reply(kind, p[0], p[1], status)


class Receiver:
    """The board's receiver and its state, byte by byte: the reference :mod:`hdl.loader` is tested against.

    Feed it with :meth:`byte`, :meth:`gap` (no byte for longer than the timeout) and :meth:`boundary`
    (an activation boundary); each of the first two returns the :class:`Reply` the board sends, or None.
    ``depth`` is one bank's words; ``words`` the image the board starts with.
    """

    def __init__(self, words, depth):
        words = tuple(words)
        self.depth = depth
        self.max_length = 2 * depth
        self.image = words
        self.crc = image_crc(words)
        self.pending = None
        self.held = False
        self.hold_request = None    # True (HOLD) or False (RUN) at the next boundary, or None
        self.good = 0
        self.rejected = 0
        self._state = "hunt"
        self._buffer = bytearray()
        self._busy = False          # a LOAD's busy verdict is taken when its command byte arrives

    def status(self):
        flags = (FLAG_HELD if self.held else 0) | (FLAG_SWITCHING if self.pending is not None else 0)
        return Status(len(self.image), self.crc, self.good & 0xFFFF, self.rejected & 0xFFFF, flags)

    def _reply(self, command, reason):
        if reason:
            self.rejected += 1
        else:
            self.good += 1
        self._state = "hunt"
        self._buffer.clear()
        return Reply(NAK if reason else ACK, command, reason, self.status())

    def gap(self):
        """No byte for longer than the timeout: a frame in progress is refused."""
        if self._state in ("hunt", "sync1"):
            self._state = "hunt"
            return None
        command = self._buffer[0] if self._buffer else 0
        return self._reply(command, TIMEOUT)

    def boundary(self):
        """An activation boundary: an accepted image is switched in, HOLD and RUN take effect."""
        if self.pending is not None:
            self.image, self.crc = self.pending
            self.pending = None
            self.held = False
            self.hold_request = None
        elif self.hold_request is not None:
            self.held = self.hold_request
            self.hold_request = None

    def byte(self, value):
        """One received byte; the reply it completes, if any."""
        if self._state == "hunt":
            if value == SYNC[0]:
                self._state = "sync1"
            return None
        if self._state == "sync1":
            self._state = "body" if value == SYNC[1] else ("sync1" if value == SYNC[0] else "hunt")
            return None
        self._buffer.append(value)
        if len(self._buffer) == 1:
            self._busy = self.pending is not None
        if len(self._buffer) < 3:
            return None
        command = self._buffer[0]
        length = int.from_bytes(self._buffer[1:3], "big")
        if length > self.max_length:
            return self._reply(command, TOO_LONG)
        if len(self._buffer) < 3 + length + 2:
            return None
        body = bytes(self._buffer[:3 + length])
        received = int.from_bytes(self._buffer[3 + length:], "big")
        if crc16(body) != received:
            return self._reply(command, BAD_CRC)
        payload = body[3:]
        if command == LOAD:
            if self._busy:
                return self._reply(command, BUSY)
            words = [int.from_bytes(payload[i:i + 2], "big") for i in range(0, len(payload) - 1, 2)]
            if length % 2 or not accepts_image(words, self.depth):
                return self._reply(command, BAD_IMAGE)
            self.pending = (tuple(words), received)
            return self._reply(command, 0)
        if command in (QUERY, HOLD, RUN) and length == 0:
            if command != QUERY:
                self.hold_request = command == HOLD
            return self._reply(command, 0)
        return self._reply(command, BAD_COMMAND)

