"""The JSON manifest: the image's geometry, provenance, and every used word with an annotation.

It is a complete image too: the used words are listed, the rest of the depth is 0x0000 padding.
"""

import importlib.metadata
import json

from gaitkit.sim.errors import InputError, shown
from gaitkit.sim.files import parse_json

from .image import MAX_DEPTH, annotations, image_from_words
from .layout import FORMAT_VERSION, WORD_WIDTH

__all__ = ["FORMAT_NAME", "dump", "load", "manifest"]

FORMAT_NAME = "gaitkit-rom-image"


def _installed_version():
    try:
        return importlib.metadata.version("gaitkit")
    except importlib.metadata.PackageNotFoundError:
        return "unknown"


def manifest(image, *, version=None):
    """The manifest as a JSON-ready dict; ``version`` is the gaitkit version to record (default: the
    installed distribution's)."""
    layout = image.layout
    tail = layout.expanded(layout.tail)
    cycle = layout.expanded(layout.cycle)
    plain_used = len(tail) + len(cycle) + 3
    used = image.words[:image.used]
    return {
        "format": FORMAT_NAME,
        "format_version": FORMAT_VERSION,
        "word_width": WORD_WIDTH,
        "layout": "rle" if image.rle else "plain",
        "rle": image.rle,
        "depth_available": image.depth,
        "depth_used": image.used,
        "depth_free": image.depth - image.used,
        "plain_depth_used": plain_used,
        "depth_saved": plain_used - image.used,
        "loop_start": image.loop_start,
        "cycle_end": image.cycle_end,
        "tail_length": len(tail),
        "cycle_length": len(cycle),
        "tail_words": len(layout.tail),
        "cycle_words": len(layout.cycle),
        "padding": "0x0000",
        "source_digest": image.source_digest,
        "image_sha256": image.digest,
        "gaitkit_version": _installed_version() if version is None else version,
        "words": [{"address": address, "word": f"0x{word:04X}", "note": note}
                  for address, (word, note) in enumerate(zip(used, annotations(image), strict=True))],
    }


def dump(image, *, version=None):
    """The manifest as indented JSON (bytes)."""
    return (json.dumps(manifest(image, version=version), indent=2) + "\n").encode("utf-8")


def _field(data, name, kind, source):
    if name not in data:
        raise InputError(source, name, "missing")
    value = data[name]
    if not isinstance(value, kind) or (kind is int and isinstance(value, bool)):
        raise InputError(source, name, f"expected {kind.__name__}, got {shown(value)}")
    return value


def _word(entry, index, source):
    field = f"words[{index}]"
    if not isinstance(entry, dict) or not isinstance(entry.get("word"), str):
        raise InputError(source, field, "expected an object with a \"word\" string")
    try:
        word = int(entry["word"], 16)
    except ValueError:
        raise InputError(source, f"{field}.word", f"not a hex word: {shown(entry['word'])}") from None
    if not 0 <= word <= 0xFFFF:
        raise InputError(source, f"{field}.word", f"not a 16-bit word: {shown(entry['word'])}")
    address = entry.get("address", index)
    if isinstance(address, bool) or address != index:
        raise InputError(source, f"{field}.address", f"expected {index}, got {shown(address)}")
    return word


def load(data, *, source="<image>"):
    """A :class:`RomImage` from a manifest; every geometry field must agree with the listed words."""
    data = parse_json(data, source)
    if not isinstance(data, dict) or data.get("format") != FORMAT_NAME:
        raise InputError(source, "format", f"not a gaitkit ROM manifest (expected \"format\": \"{FORMAT_NAME}\")")
    if _field(data, "word_width", int, source) != WORD_WIDTH:
        raise InputError(source, "word_width", f"expected {WORD_WIDTH}, got {data['word_width']}")
    depth = _field(data, "depth_available", int, source)
    if not 1 <= depth <= MAX_DEPTH:
        raise InputError(source, "depth_available", f"must lie in [1, {MAX_DEPTH}] words, got {shown(depth)}")
    entries = _field(data, "words", list, source)
    if len(entries) > depth:
        raise InputError(source, "words", f"{len(entries)} words listed but the depth is {depth}")
    listed = [_word(entry, i, source) for i, entry in enumerate(entries)]
    if len(listed) > depth:
        raise InputError(source, "words", f"{len(listed)} words listed but the depth is {depth}")
    image = image_from_words(listed + [0] * (depth - len(listed)), source=source,
                             source_digest=_field(data, "source_digest", str, source))
    found = {"depth_used": image.used, "loop_start": image.loop_start, "cycle_end": image.cycle_end,
             "rle": image.rle}
    for name, value in found.items():
        if _field(data, name, type(value), source) != value:
            raise InputError(source, name, f"says {shown(data[name])} but the words give {value!r}")
    if len(listed) != image.used:
        raise InputError(source, "words", f"lists {len(listed)} words but the image uses {image.used}")
    return image
