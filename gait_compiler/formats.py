"""The image file formats by name, chosen from a file's suffix or content, read and written whole."""

from pathlib import Path

from gaitkit.sim.errors import InputError
from gaitkit.sim.files import read_bytes, write_atomic

from . import binary, ihex, manifest, readmemh

__all__ = ["FORMATS", "SUFFIXES", "decode_image", "detect_format", "encode_image", "format_for_path", "read_image",
           "write_image"]

#: format name -> module with ``dump(image, version=...) -> bytes`` and ``load(data, source=...) -> RomImage``.
FORMATS = {"hex": readmemh, "bin": binary, "ihex": ihex, "json": manifest}
SUFFIXES = {".hex": "hex", ".bin": "bin", ".ihex": "ihex", ".ihx": "ihex", ".json": "json"}


def _check_name(fmt, source):
    if fmt not in FORMATS:
        raise InputError(source, "format", f"unknown image format {fmt!r} (known: {', '.join(FORMATS)})")
    return fmt


def format_for_path(path):
    """The format named by ``path``'s suffix; :class:`InputError` for an unknown suffix."""
    suffix = Path(path).suffix.lower()
    if suffix not in SUFFIXES:
        raise InputError(path, "format", f"unknown image format for suffix {suffix or '(none)'!r} "
                                         f"(use .hex, .bin, .ihex, .ihx or .json, or --format)")
    return SUFFIXES[suffix]


def detect_format(path, data):
    """The format of ``data`` read from ``path``: the suffix when known (a ``.hex`` file holding Intel
    HEX records is Intel HEX), else the content (``:`` Intel HEX, ``{`` JSON, hex digits ``$readmemh``,
    anything else raw binary)."""
    head = data.lstrip()[:1]
    suffix = Path(path).suffix.lower()
    if suffix == ".hex" and head == b":":
        return "ihex"
    if suffix in SUFFIXES:
        return SUFFIXES[suffix]
    if head == b":":
        return "ihex"
    if head == b"{":
        return "json"
    if head and head in b"0123456789abcdefABCDEF/":
        try:
            data.decode("ascii")
            return "hex"
        except UnicodeDecodeError:
            pass
    return "bin"


def encode_image(image, fmt, *, version=None):
    """The bytes of ``image`` in format ``fmt``."""
    return FORMATS[_check_name(fmt, "<image>")].dump(image, version=version)


def decode_image(data, fmt, *, source="<image>"):
    """A :class:`RomImage` from ``data`` in format ``fmt``; :class:`InputError` if corrupt."""
    return FORMATS[_check_name(fmt, source)].load(data, source=source)


def write_image(path, image, fmt=None, *, version=None):
    """Write ``image`` to ``path`` atomically in ``fmt`` (default: from the suffix); returns the format."""
    fmt = _check_name(fmt, path) if fmt is not None else format_for_path(path)
    write_atomic(path, encode_image(image, fmt, version=version))
    return fmt


def read_image(path, fmt=None):
    """``(image, format)`` read from ``path``; the format is detected unless given."""
    data = read_bytes(path, "image")
    fmt = _check_name(fmt, path) if fmt is not None else detect_format(path, data)
    return decode_image(data, fmt, source=str(path)), fmt
