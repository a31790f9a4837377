"""Turning a GAIT argument into an activation sequence, whatever kind of gait file it names."""

from gaitkit.sim.errors import InputError
from gaitkit.sim.files import read_json
from gaitkit.sim.sequence import ActivationSequence

__all__ = ["load_gait", "read_json"]


def load_gait(path):
    """An :class:`ActivationSequence` from an activation-sequence file (a JSON list with one -1), a
    chromosome file (an object with "tail", "cycle", "coordinators", "inhibitors"; expanded by
    :mod:`cga.expansion`), or any JSON object that carries a sequence under ``"expanded"`` (evolve results)."""
    data = read_json(path)
    if isinstance(data, list):
        return ActivationSequence.from_marked(data, str(path))
    if isinstance(data, dict) and "expanded" in data:
        sequence = ActivationSequence.from_marked(data["expanded"], str(path), "expanded")
        if data.get("format") == "gaitkit-evolve-result":
            from .runs import check_sealed

            # A gait is only its sequence here: every command recomputes what it shows, so an unsealed
            # (older) result is as good as a sealed one; an edited sealed one is still refused.
            check_sealed(data, path, (1, 2), unsealed=True)
        return sequence
    from gaitkit.cga.chromosome import is_chromosome_data, parse_chromosome
    from gaitkit.cga.expansion import expand

    if is_chromosome_data(data):
        return expand(parse_chromosome(data, str(path)))
    raise InputError(path, None, "not a gait: expected a JSON list of activations with one -1, a chromosome "
                                 "or an evolve result")
