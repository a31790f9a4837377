"""Activation sequences in the paper's form: a pre-cycle tail played once, then a cycle forever.

Written out, the tail and the cycle are separated by a single ``-1``: ``[tail..., -1, cycle...]``.
"""

from dataclasses import dataclass

from .activation import parse_activation
from .errors import InputError
from .files import read_json

__all__ = ["LOOP_MARKER", "ActivationSequence", "load_sequence"]

LOOP_MARKER = -1


@dataclass(frozen=True)
class ActivationSequence:
    """A tail of activations played once, then a non-empty cycle repeated forever."""

    tail: tuple
    cycle: tuple

    def __post_init__(self):
        object.__setattr__(self, "tail", tuple(int(a) for a in self.tail))
        object.__setattr__(self, "cycle", tuple(int(a) for a in self.cycle))
        if not self.cycle:
            raise ValueError("the cycle must hold at least one activation, got an empty cycle")
        for value in self.tail + self.cycle:
            parse_activation(value)

    def activations(self, count):
        """The first ``count`` activations played: the tail once, then the cycle repeated."""
        played = list(self.tail[:count])
        while len(played) < count:
            played.extend(self.cycle[: count - len(played)])
        return played

    def marked(self):
        """The paper's written form: tail, ``-1``, cycle."""
        return [*self.tail, LOOP_MARKER, *self.cycle]

    def mirrored(self):
        """The same gait with left and right legs swapped."""
        from .activation import mirror

        return ActivationSequence(tuple(map(mirror, self.tail)), tuple(map(mirror, self.cycle)))

    @classmethod
    def from_marked(cls, items, source="<sequence>", field=None):
        """Parse ``[tail..., -1, cycle...]`` (ints or ``"0x..."`` strings); errors name the source."""
        if not isinstance(items, list):
            raise InputError(source, field, "an activation sequence must be a JSON list")
        markers = [i for i, item in enumerate(items) if _is_marker(item)]
        if len(markers) != 1:
            raise InputError(source, field, f"needs exactly one -1 between tail and cycle, found {len(markers)}")
        words = []
        for index, item in enumerate(items):
            if index == markers[0]:
                continue
            try:
                words.append(parse_activation(item))
            except ValueError as exc:
                raise InputError(source, f"{field or ''}[{index}]", str(exc)) from None
        split = markers[0]
        if split == len(items) - 1:
            raise InputError(source, field, "the cycle after -1 is empty")
        return cls(tuple(words[:split]), tuple(words[split:]))


def _is_marker(item):
    if isinstance(item, bool):
        return False
    if isinstance(item, int):
        return item == LOOP_MARKER
    if isinstance(item, str):
        return item.strip() == "-1"
    return False


def load_sequence(path):
    """Read an activation-sequence file: a JSON list with exactly one ``-1``."""
    return ActivationSequence.from_marked(read_json(path), str(path))
