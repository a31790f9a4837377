"""The held-out report: its statistics, and the model and physics figures it is made of."""

import math

import numpy as np
import pytest
from gaitkit.sim.physics.compare import model_distances_cm, pearson
from gaitkit.sim.physics.families import generate
from gaitkit.sim.physics.heldout import TUNING_SEED, ranks, spearman, summary, validate, validation_set
from gaitkit.sim.robot import default_robot


def test_ranks_average_ties_and_spearman_is_rank_pearson():
    assert ranks([10, 30, 20, 30]).tolist() == [1, 3.5, 2, 3.5]
    assert spearman([1, 2, 3, 4], [1, 8, 27, 64]) == pytest.approx(1.0)
    assert spearman([1, 2, 3, 4], [4, 3, 2, 1]) == pytest.approx(-1.0)
    assert math.isnan(spearman([1, 1, 1], [1, 2, 3]))


def test_summary_of_rows():
    rows = [{"model_cm": m, "physics": {"distance_cm": p, "heading_deg": h}}
            for m, p, h in ((1.0, 2.0, -10.0), (2.0, 3.0, 20.0), (4.0, 3.5, 0.0))]
    result = summary(rows)
    assert result["n"] == 3 and result["pearson"] == pytest.approx(pearson([1, 2, 4], [2, 3, 3.5]))
    assert result["spearman"] == pytest.approx(1.0)
    assert result["mean_abs_error_cm"] == pytest.approx((1 + 1 + 0.5) / 3)
    assert result["mean_abs_heading_deg"] == pytest.approx(10.0)
    assert summary(rows[:1])["pearson"] is None


def test_validate_plays_the_families_on_model_and_physics():
    robot = default_robot()
    report = validate(robot, 3, 2, robots=("nominal", "weak-rear"), families=("random", "belly"), activations=60)
    assert report["set"] == validation_set(3) == "held-out" and validation_set(TUNING_SEED) == "in-sample"
    assert set(report["summary"]) == {"nominal", "weak-rear"}
    nominal = [r for r in report["gaits"] if r["robot"] == "nominal"]
    sequences = generate("random", 3, 2) + generate("belly", 3, 2)
    assert [r["model_cm"] for r in nominal] == list(model_distances_cm(robot, sequences, 60))
    assert [r["cycle"] for r in nominal] == [[f"0x{w:03X}" for w in s.cycle] for s in sequences]
    pooled = report["summary"]["nominal"]["pooled"]
    physics = [r["physics"]["distance_cm"] for r in nominal]
    assert pooled["n"] == 4 and pooled["mean_physics_cm"] == pytest.approx(np.mean(physics))
    with pytest.raises(ValueError, match="unknown family"):
        validate(robot, 0, 1, families=("nope",))
