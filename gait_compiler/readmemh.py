"""``$readmemh`` text: one 4-digit hex word per line, every word up to the depth."""

from gaitkit.sim.errors import InputError, shown

from .image import image_from_words

__all__ = ["dump", "load"]


def dump(image, **_):
    """The image as ``$readmemh`` text (bytes): ``depth`` lines of four upper-case hex digits."""
    return "".join(f"{word:04X}\n" for word in image.words).encode("ascii")


def load(data, *, source="<image>"):
    """A :class:`RomImage` from ``$readmemh`` text; ``//`` comments and blank lines are skipped,
    address directives (``@...``) are not supported."""
    try:
        text = data.decode("ascii")
    except UnicodeDecodeError:
        raise InputError(source, None, "not $readmemh text: non-ASCII bytes") from None
    words = []
    for number, line in enumerate(text.splitlines(), 1):
        for token in line.split("//", 1)[0].split():
            if token.startswith("@"):
                raise InputError(source, f"line {number}", f"address directive {shown(token)} is not supported")
            try:
                word = int(token, 16)
            except ValueError:
                raise InputError(source, f"line {number}", f"not a hex word: {shown(token)}") from None
            if not 0 <= word <= 0xFFFF or token.startswith(("-", "+", "0x", "0X")):
                raise InputError(source, f"line {number}", f"not a 16-bit hex word: {shown(token)}")
            words.append(word)
    return image_from_words(words, source=source)
