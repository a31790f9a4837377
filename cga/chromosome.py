"""The paper's CGA chromosome: a pre-cycle tail and a cycle of genes, plus two global activation affecters.

A gene is ``(activation, repetitions)``: a 12-bit activation played ``repetitions`` times. The coordinators
(12 bits) and inhibitors (15 bits) modify every gene's activation before it is played (:mod:`cga.expansion`).
On disk a chromosome is a JSON object (``docs/cga.md``)::

    {"format": "gaitkit-chromosome", "version": 1,
     "tail": [["0x969", 3]], "cycle": [["0x696", 3], ["0x969", 3], ...],
     "coordinators": "0x000", "inhibitors": "0x0000"}

Integers or ``"0x..."`` strings are accepted everywhere; ``format`` and ``version`` are optional on input.
"""

import json
from dataclasses import dataclass

from gaitkit.sim.activation import ACTIVATION_MASK
from gaitkit.sim.errors import InputError, shown
from gaitkit.sim.files import read_json

__all__ = [
    "COORDINATOR_MASK",
    "FORMAT",
    "INHIBITOR_MASK",
    "MAX_FILE_REPETITIONS",
    "VERSION",
    "Chromosome",
    "Layout",
    "dumps_json",
    "is_chromosome_data",
    "load_chromosome",
    "parse_chromosome",
]

FORMAT = "gaitkit-chromosome"
VERSION = 1
COORDINATOR_MASK = 0xFFF
INHIBITOR_MASK = 0x7FFF
#: The largest repetition count a chromosome file may hold (evolution's own limit is :attr:`Layout.max_repetitions`).
MAX_FILE_REPETITIONS = 255
_KEYS = ("tail", "cycle", "coordinators", "inhibitors")


def dumps_json(document):
    """Indented JSON text with every list of plain values on one line (genes, sequences), and a newline."""
    def dump(value, margin):
        inner = margin + "  "
        if isinstance(value, dict) and value:
            items = [f"{inner}{json.dumps(str(k))}: {dump(v, inner)}" for k, v in value.items()]
            return "{\n" + ",\n".join(items) + f"\n{margin}}}"
        if isinstance(value, list) and any(isinstance(v, dict | list) for v in value):
            return "[\n" + ",\n".join(inner + dump(v, inner) for v in value) + f"\n{margin}]"
        return json.dumps(value)

    return dump(document, "") + "\n"


@dataclass(frozen=True)
class Layout:
    """The chromosome's shape and ranges: the paper's tail of 1 gene, cycle of 12 genes, repetitions 0-7."""

    tail_length: int = 1
    cycle_length: int = 12
    max_repetitions: int = 7

    def __post_init__(self):
        if not isinstance(self.tail_length, int) or self.tail_length < 0:
            raise ValueError(f"tail_length must be an integer >= 0, got {self.tail_length!r}")
        if not isinstance(self.cycle_length, int) or self.cycle_length < 1:
            raise ValueError(f"cycle_length must be an integer >= 1, got {self.cycle_length!r}")
        if not isinstance(self.max_repetitions, int) or not 1 <= self.max_repetitions <= MAX_FILE_REPETITIONS:
            raise ValueError(f"max_repetitions must be an integer in 1..{MAX_FILE_REPETITIONS}, "
                             f"got {self.max_repetitions!r}")

    @property
    def genes(self):
        """Genes per chromosome, tail first."""
        return self.tail_length + self.cycle_length

    def fits(self, chromosome):
        """True if ``chromosome`` has this layout's lengths and repetition range."""
        return (len(chromosome.tail) == self.tail_length and len(chromosome.cycle) == self.cycle_length
                and all(r <= self.max_repetitions for _, r in chromosome.tail + chromosome.cycle))


@dataclass(frozen=True)
class Chromosome:
    """Tail and cycle genes as ``(activation, repetitions)`` pairs, and the two affecters."""

    tail: tuple
    cycle: tuple
    coordinators: int
    inhibitors: int

    def __post_init__(self):
        object.__setattr__(self, "tail", tuple((int(a), int(r)) for a, r in self.tail))
        object.__setattr__(self, "cycle", tuple((int(a), int(r)) for a, r in self.cycle))
        object.__setattr__(self, "coordinators", int(self.coordinators))
        object.__setattr__(self, "inhibitors", int(self.inhibitors))
        for activation, repetitions in self.tail + self.cycle:
            if not 0 <= activation <= ACTIVATION_MASK:
                raise ValueError(f"activation outside 12 bits, got {activation!r}")
            if not 0 <= repetitions <= MAX_FILE_REPETITIONS:
                raise ValueError(f"repetitions outside 0..{MAX_FILE_REPETITIONS}, got {repetitions!r}")
        if not 0 <= self.coordinators <= COORDINATOR_MASK:
            raise ValueError(f"coordinators outside 12 bits, got {self.coordinators!r}")
        if not 0 <= self.inhibitors <= INHIBITOR_MASK:
            raise ValueError(f"inhibitors outside 15 bits, got {self.inhibitors!r}")
        if not any(r for _, r in self.cycle):
            raise ValueError(f"the cycle expands to no activation (every repetition is 0), got {self.cycle!r}")

    def to_json(self):
        """The file form (a JSON-ready dict), activations and affecters as hex strings."""
        return {
            "format": FORMAT,
            "version": VERSION,
            "tail": [[f"0x{a:03X}", r] for a, r in self.tail],
            "cycle": [[f"0x{a:03X}", r] for a, r in self.cycle],
            "coordinators": f"0x{self.coordinators:03X}",
            "inhibitors": f"0x{self.inhibitors:04X}",
        }

    def dumps(self):
        """The file's text."""
        return dumps_json(self.to_json())


def is_chromosome_data(data):
    """True if ``data`` (parsed JSON) looks like a chromosome: an object with the four chromosome keys."""
    return isinstance(data, dict) and all(key in data for key in _KEYS)


def _integer(value, source, field, maximum, what):
    if isinstance(value, bool):
        raise InputError(source, field, f"expected an integer or \"0x...\" string, got {shown(value)}")
    if isinstance(value, str):
        try:
            value = int(value, 0)
        except ValueError:
            raise InputError(source, field, f"not an integer: {shown(value)}") from None
    if not isinstance(value, int):
        raise InputError(source, field, f"expected an integer or \"0x...\" string, got {shown(value)}")
    if not 0 <= value <= maximum:
        raise InputError(source, field, f"{what} must lie in 0..{maximum} (0x{maximum:X}), got {shown(value)}")
    return value


def _genes(data, key, source):
    genes = data[key]
    if not isinstance(genes, list):
        raise InputError(source, key, "must be a list of [activation, repetitions] genes")
    parsed = []
    for index, gene in enumerate(genes):
        field = f"{key}[{index}]"
        if not isinstance(gene, list) or len(gene) != 2:
            raise InputError(source, field, f"a gene must be [activation, repetitions], got {shown(gene)}")
        activation = _integer(gene[0], source, f"{field}[0]", ACTIVATION_MASK, "an activation")
        repetitions = _integer(gene[1], source, f"{field}[1]", MAX_FILE_REPETITIONS, "repetitions")
        parsed.append((activation, repetitions))
    return tuple(parsed)


def parse_chromosome(data, source="<chromosome>", layout=None):
    """Validate parsed JSON as a :class:`Chromosome`; :class:`InputError` names the source and field.

    With ``layout``, the lengths and the repetition range must also match it.
    """
    if not isinstance(data, dict):
        raise InputError(source, None, "a chromosome must be a JSON object")
    if "format" in data and data["format"] != FORMAT:
        raise InputError(source, "format", f"expected {FORMAT!r}, got {data['format']!r}")
    if "version" in data and (type(data["version"]) is not int or data["version"] != VERSION):
        raise InputError(source, "version", f"unsupported version, expected {VERSION}, got {shown(data['version'])}")
    unknown = sorted(set(data) - {"format", "version", *_KEYS})
    if unknown:
        raise InputError(source, unknown[0], "unknown key")
    for key in _KEYS:
        if key not in data:
            raise InputError(source, key, "missing field")
    tail = _genes(data, "tail", source)
    cycle = _genes(data, "cycle", source)
    if not cycle:
        raise InputError(source, "cycle", "must hold at least one gene")
    if not any(r for _, r in cycle):
        raise InputError(source, "cycle", "expands to no activation: every repetition is 0")
    coordinators = _integer(data["coordinators"], source, "coordinators", COORDINATOR_MASK, "coordinators")
    inhibitors = _integer(data["inhibitors"], source, "inhibitors", INHIBITOR_MASK, "inhibitors")
    if layout is not None:
        if len(tail) != layout.tail_length:
            raise InputError(source, "tail", f"must hold {layout.tail_length} genes, got {len(tail)}")
        if len(cycle) != layout.cycle_length:
            raise InputError(source, "cycle", f"must hold {layout.cycle_length} genes, got {len(cycle)}")
        for key, genes in (("tail", tail), ("cycle", cycle)):
            for index, (_, repetitions) in enumerate(genes):
                if repetitions > layout.max_repetitions:
                    raise InputError(source, f"{key}[{index}][1]",
                                     f"repetitions must lie in 0..{layout.max_repetitions}, got {repetitions}")
    return Chromosome(tail, cycle, coordinators, inhibitors)


def load_chromosome(path, layout=None):
    """Read and validate a chromosome file."""
    return parse_chromosome(read_json(path), str(path), layout)
