"""Raw binary: the words as big-endian 16-bit values, every word up to the depth."""

import struct

from gaitkit.sim.errors import InputError

from .image import image_from_words

__all__ = ["dump", "load"]


def dump(image, **_):
    """The image as ``2 * depth`` bytes, each word most significant byte first."""
    return struct.pack(f">{image.depth}H", *image.words)


def load(data, *, source="<image>"):
    """A :class:`RomImage` from big-endian 16-bit words; an odd byte count is a truncated image."""
    if len(data) % 2:
        raise InputError(source, None, f"truncated image: odd byte count {len(data)} (16-bit words)")
    return image_from_words(struct.unpack(f">{len(data) // 2}H", data), source=source)
