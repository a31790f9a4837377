"""Turning a GAIT argument into an activation sequence, whatever kind of gait file it names."""

import json
from pathlib import Path

from sim.errors import InputError
from sim.sequence import ActivationSequence

__all__ = ["load_gait", "read_json"]


def read_json(path):
    """Parse a JSON file; :class:`InputError` names the file on any failure."""
    path = Path(path)
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise InputError(path, None, f"cannot read: {exc.strerror or exc}") from None
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise InputError(path, None, f"not valid JSON: {exc}") from None


def load_gait(path):
    """An :class:`ActivationSequence` from an activation-sequence file (a JSON list with one -1), a
    chromosome file (an object with "tail", "cycle", "coordinators", "inhibitors"; expanded by
    :mod:`cga.expansion`), or any JSON object that carries a sequence under ``"expanded"`` (evolve results)."""
    data = read_json(path)
    if isinstance(data, list):
        return ActivationSequence.from_marked(data, str(path))
    if isinstance(data, dict) and "expanded" in data:
        return ActivationSequence.from_marked(data["expanded"], str(path), "expanded")
    from cga.chromosome import is_chromosome_data, parse_chromosome
    from cga.expansion import expand

    if is_chromosome_data(data):
        return expand(parse_chromosome(data, str(path)))
    raise InputError(path, None, "not a gait: expected a JSON list of activations with one -1, a chromosome "
                                 "or an evolve result")
