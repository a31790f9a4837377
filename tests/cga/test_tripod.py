import json
from pathlib import Path

import pytest
from gaitkit.cga.tripod import is_tripod
from gaitkit.sim.robot import default_robot
from gaitkit.sim.sequence import ActivationSequence, load_sequence

GAITS = Path(__file__).resolve().parents[2] / "examples" / "gaits"


@pytest.mark.parametrize(("name", "tripod"), [("tripod", True), ("ripple", False), ("wave", False),
                                               ("all-together", False), ("standing", False), ("random", False)])
def test_bundled_gaits(name, tripod):
    assert is_tripod(default_robot(), load_sequence(GAITS / f"{name}.json")) is tripod


@pytest.mark.parametrize(("marked", "tripod"), [
    ([-1, 0x969, 0x696], True),                                  # one-activation strokes
    ([0x555, 0x111, -1, 0x696, 0x696, 0x969, 0x969], True),      # any tail, two-activation strokes
    ([-1, 0x969, 0x969, 0x969], False),                          # one tripod only
    ([-1, 0x996, 0x669], False),                                 # supports (1, 3, 4) and (0, 2, 5)
    ([-1, 0x969, 0x969, 0x969, 0x696, 0x696, 0x696, 0x555], True),   # a double-support step on all six
    ([-1, 0x969, 0x969, 0x969, 0x696, 0x696, 0x696, 0x556], False),  # a step on five legs
])
def test_constructed_gaits(marked, tripod):
    assert is_tripod(default_robot(), ActivationSequence.from_marked(marked)) is tripod


def test_mirrored_tripod_is_a_tripod():
    sequence = ActivationSequence.from_marked(json.loads((GAITS / "tripod.json").read_text()))
    assert is_tripod(default_robot(), sequence.mirrored())
