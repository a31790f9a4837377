"""The model-versus-physics comparison and its Pearson correlation."""

import math
from pathlib import Path

import pytest
from gaitkit.sim.model import distance, subunits_to_cm
from gaitkit.sim.physics.compare import pearson, run_comparison
from gaitkit.sim.robot import default_robot
from gaitkit.sim.sequence import load_sequence

GAITS = Path(__file__).resolve().parents[3] / "examples" / "gaits"


def test_pearson():
    assert pearson([1, 2, 3], [2, 4, 6]) == pytest.approx(1)
    assert pearson([1, 2, 3], [3, 2, 1]) == pytest.approx(-1)
    assert pearson([1, 2, 3, 4], [1, 3, 2, 4]) == pytest.approx(0.8)
    assert math.isnan(pearson([1, 1, 1], [1, 2, 3]))
    with pytest.raises(ValueError, match="equally long"):
        pearson([1, 2], [1, 2, 3])


def test_comparison_pairs_model_and_physics():
    sequences = [load_sequence(GAITS / f"{name}.json") for name in ("tripod", "wave", "standing")]
    comparison = run_comparison(default_robot(), sequences, count=60)
    robot = default_robot()
    assert comparison.model_cm == tuple(subunits_to_cm(distance(robot, s, 60)) for s in sequences)
    assert len(comparison.physics_cm) == 3 and comparison.physics_cm[0] > comparison.physics_cm[1] > 1
    assert comparison.correlation == pytest.approx(pearson(comparison.model_cm, comparison.physics_cm))
    assert comparison.correlation > 0.9
