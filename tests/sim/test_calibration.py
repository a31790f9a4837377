"""Calibration's fit, on walks whose truth is known exactly: measured on the model of another robot.

Walks played on the *model* of a robot with a half-rate leg carry no structural error, so a fit from the
nominal robot must find that leg; the physics case (the model's own error on top) is measured in
docs/calibration.md and exercised end to end by tests/gaitkit/test_calibrate.py."""

import numpy as np
import pytest
from gaitkit.sim import calibration, model, probes
from gaitkit.sim.measurements import Walk
from gaitkit.sim.physics.families import robot_variants
from gaitkit.sim.robot import default_robot
from gaitkit.sim.sequence import ActivationSequence

NOMINAL = default_robot()
SLOW_R2 = robot_variants(NOMINAL)["half-rate-R2"]


def _measured_on(robot, labelled, activations=100):
    blank = [Walk(sequence, activations, 0.0, label=label) for label, sequence in labelled]
    return [Walk(w.sequence, activations, *values, label=w.label)
            for w, values in zip(blank, calibration.predict(robot, blank).tolist(), strict=True)]


def test_predictions_are_the_reference_models_walks():
    sequences = [ActivationSequence([], [0x3A5, 0x0F0, 0xC5A]), ActivationSequence([0x111], [0x9F6, 0x609])]
    predicted = calibration.predict(SLOW_R2, [Walk(s, 37, 0.0) for s in sequences])
    for row, sequence in zip(predicted, sequences, strict=True):
        walk = model.walk(SLOW_R2, sequence, 37)
        assert row.tolist() == pytest.approx([walk.distance_cm, walk.lateral_cm, walk.heading_deg], abs=1e-12)


def test_space_starts_at_the_robot_and_rounds_within_its_bounds():
    space = calibration.Space.of(NOMINAL, "rates+body")
    assert len(space.names) == 24 + len(calibration.BODY_PARAMETERS)
    start = space.robot_at(np.zeros(len(space.names)))
    assert start.legs == NOMINAL.legs and (start.com_x, start.com_y, start.tipped_percent) == (0, 0, 50)
    far = space.robot_at(np.full(len(space.names), 50.0))
    assert far.legs[0].rate_back == round(NOMINAL.legs[0].rate_back * calibration.RATE_RANGE[1])
    assert (far.com_x, far.tipped_percent) == (400, 100)
    x = np.zeros(len(space.names))
    x[space.names.index("legs[2].rate_forward")] = np.log(0.5)
    assert space.robot_at(x).legs[2].rate_forward == NOMINAL.legs[2].rate_forward // 2


def test_d_optimal_choice_covers_every_parameter_before_repeating_one():
    # Rows 0-2 tell about parameter 0 only (row 0 most), row 3 about parameter 1 a little: a greedy pick by
    # sensitivity alone would take rows 0 and 1; the design takes rows 0 and 3.
    jacobians = np.zeros((4, 1, 2))
    jacobians[:3, 0, 0] = [5.0, 4.0, 3.0]
    jacobians[3, 0, 1] = 1.0
    assert probes.choose(jacobians, 2) == [0, 3]


def test_fit_finds_a_half_rate_leg_and_cuts_the_held_out_error():
    # 32 probes, as the command's default. With the truth exact the fit still lands near, not on, the true rates
    # (seeds 0-3: R2 back 53-68, forward 55-62, held-out error 0.32-0.54 of the nominal model's).
    chosen = probes.probe_gaits(NOMINAL, 32, 100)
    walks = _measured_on(SLOW_R2, chosen)
    held = _measured_on(SLOW_R2, probes.candidates(seed=3, per_family=3))
    result = calibration.fit(NOMINAL, walks, np.random.default_rng(0), evaluations=900)
    fitted = result.robot.legs[2]
    for field in ("rate_back", "rate_forward"):
        true = getattr(SLOW_R2.legs[2], field)
        assert abs(getattr(fitted, field) / true - 1) <= 0.25, (field, getattr(fitted, field), true)
    before = calibration.summarise(NOMINAL, held)["mean_abs_distance_cm"]
    after = calibration.summarise(result.robot, held)["mean_abs_distance_cm"]
    assert after <= before * 2 / 3, (before, after)
    assert result.loss < result.loss_start


def test_fit_is_determined_by_the_generator():
    walks = _measured_on(SLOW_R2, probes.candidates(per_family=1))
    runs = [calibration.fit(NOMINAL, walks, np.random.default_rng(7), evaluations=60) for _ in range(2)]
    assert runs[0].values == runs[1].values and runs[0].seed == runs[1].seed
    assert calibration.fit(NOMINAL, walks, np.random.default_rng(8), evaluations=60).seed != runs[0].seed


def test_fit_leaves_numpys_global_random_state_alone_and_takes_any_body():
    """cma reseeds numpy's legacy global state when given a seed; the fit gives it a Generator instead."""
    import dataclasses

    walks = _measured_on(SLOW_R2, probes.candidates(per_family=1))
    before = np.random.get_state()[1].copy()        # noqa: NPY002 -- the legacy state is what is checked
    wide = dataclasses.replace(NOMINAL, balance_margin=600)      # beyond the fit's usual range
    calibration.fit(wide, walks, np.random.default_rng(1), kind="rates+body", evaluations=30)
    assert (np.random.get_state()[1] == before).all()  # noqa: NPY002
