"""The paper's "tripod in nature" (sim.analysis.tripod_in_nature) on bundled and constructed gaits."""

import json
from pathlib import Path

import pytest
from gaitkit.sim.analysis import analyse, tripod_in_nature
from gaitkit.sim.robot import default_robot
from gaitkit.sim.sequence import ActivationSequence, load_sequence

GAITS = Path(__file__).resolve().parents[2] / "examples" / "gaits"


@pytest.mark.parametrize(("name", "tripod"), [("tripod", True), ("ripple", False), ("wave", False),
                                               ("all-together", False), ("standing", False), ("random", False)])
def test_bundled_gaits(name, tripod):
    assert tripod_in_nature(default_robot(), load_sequence(GAITS / f"{name}.json")) is tripod


@pytest.mark.parametrize(("marked", "tripod"), [
    ([-1, 0x969, 0x696], True),                                  # one-activation strokes
    ([0x555, 0x111, -1, 0x696, 0x696, 0x969, 0x969], True),      # any tail, two-activation strokes
    ([-1, 0x969, 0x969, 0x969], False),                          # one tripod only
    ([-1, 0x996, 0x669], False),                                 # supports (1, 3, 4) and (0, 2, 5)
    ([-1, 0x969, 0x969, 0x969, 0x696, 0x696, 0x696, 0x555], True),   # a double-support step on all six
    ([-1, 0x969, 0x969, 0x969, 0x696, 0x696, 0x696, 0x556], False),  # a step on five legs
])
def test_constructed_gaits(marked, tripod):
    assert tripod_in_nature(default_robot(), ActivationSequence.from_marked(marked)) is tripod


def test_mirrored_tripod_is_a_tripod():
    sequence = ActivationSequence.from_marked(json.loads((GAITS / "tripod.json").read_text()))
    assert tripod_in_nature(default_robot(), sequence.mirrored())


#: ``gaitkit evolve --seed 0``'s champion: per cycle one tripod alone for two activations, all six legs for one,
#: the other tripod alone for three.
UNEQUAL_HALVES = [-1, 0x969, 0x969, 0x141, 0x696, 0x696, 0x696]


def test_a_tripod_in_nature_with_unequal_halves_is_of_gait_class_other():
    sequence = ActivationSequence.from_marked(UNEQUAL_HALVES)
    analysis = analyse(default_robot(), sequence)
    assert tripod_in_nature(default_robot(), sequence) and analysis.tripod_in_nature
    assert analysis.classification == "other"
    assert "not the tripod class: L1 touches down at phase 0.67, not 0.50" in analysis.evidence

