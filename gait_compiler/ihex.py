"""Intel HEX: the big-endian byte image (word ``n`` at byte addresses ``2n, 2n + 1``) in data records of
16 bytes, with extended linear address records past 64 KiB and an end-of-file record."""

from gaitkit.sim.errors import InputError

from .binary import dump as binary_dump
from .binary import load as binary_load

__all__ = ["dump", "load"]

_DATA, _EOF, _SEGMENT, _START_SEGMENT, _LINEAR, _START_LINEAR = range(6)
_RECORD_BYTES = 16


def _record(kind, address, payload):
    body = bytes([len(payload), address >> 8 & 0xFF, address & 0xFF, kind, *payload])
    return f":{body.hex().upper()}{-sum(body) & 0xFF:02X}\n"


def dump(image, **_):
    """The image as Intel HEX text (bytes)."""
    data = binary_dump(image)
    lines = []
    upper = 0
    for start in range(0, len(data), _RECORD_BYTES):
        if start >> 16 != upper:
            upper = start >> 16
            lines.append(_record(_LINEAR, 0, upper.to_bytes(2, "big")))
        lines.append(_record(_DATA, start & 0xFFFF, data[start:start + _RECORD_BYTES]))
    lines.append(_record(_EOF, 0, b""))
    return "".join(lines).encode("ascii")


def _parse_record(line, number, source):
    field = f"line {number}"
    if not line.startswith(":"):
        raise InputError(source, field, "not an Intel HEX record (no leading ':')")
    try:
        body = bytes.fromhex(line[1:])
    except ValueError:
        raise InputError(source, field, "not an Intel HEX record (bad hex digits)") from None
    if len(body) < 5 or len(body) != body[0] + 5:
        raise InputError(source, field, "truncated Intel HEX record (length does not match its byte count)")
    if sum(body) & 0xFF:
        expected = -sum(body[:-1]) & 0xFF
        raise InputError(source, field, f"bad Intel HEX checksum 0x{body[-1]:02X}, expected 0x{expected:02X}")
    return body[3], body[1] << 8 | body[2], body[4:-1]


def load(data, *, source="<image>"):
    """A :class:`RomImage` from Intel HEX; the data must cover byte addresses from 0 without gaps or
    overlaps and end with an end-of-file record."""
    try:
        text = data.decode("ascii")
    except UnicodeDecodeError:
        raise InputError(source, None, "not Intel HEX: non-ASCII bytes") from None
    memory = {}
    base = 0
    ended = False
    for number, raw in enumerate(text.splitlines(), 1):
        line = raw.strip()
        if not line:
            continue
        if ended:
            raise InputError(source, f"line {number}", "record after the end-of-file record")
        kind, address, payload = _parse_record(line, number, source)
        if kind == _DATA:
            for offset, byte in enumerate(payload):
                at = base + address + offset
                if at in memory:
                    raise InputError(source, f"line {number}", f"byte address 0x{at:X} written twice")
                memory[at] = byte
        elif kind == _EOF:
            ended = True
        elif kind in (_SEGMENT, _LINEAR):
            if len(payload) != 2:
                raise InputError(source, f"line {number}", "address record must hold 2 bytes")
            base = int.from_bytes(payload, "big") << (4 if kind == _SEGMENT else 16)
        elif kind not in (_START_SEGMENT, _START_LINEAR):
            raise InputError(source, f"line {number}", f"unknown Intel HEX record type {kind}")
    if not ended:
        raise InputError(source, None, "truncated Intel HEX: no end-of-file record")
    gaps = [a for a in range(len(memory)) if a not in memory]
    if gaps:
        raise InputError(source, None, f"gap in the Intel HEX data at byte address 0x{gaps[0]:X}")
    return binary_load(bytes(memory[a] for a in range(len(memory))), source=source)
