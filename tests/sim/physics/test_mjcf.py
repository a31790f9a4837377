"""The generated model follows the robot file: geometry, joint ranges, servo rates; no mujoco needed to write it."""

import math
import subprocess
import sys
from pathlib import Path

import mujoco
import numpy as np
import pytest
from gaitkit.sim.physics.mjcf import leg_geometry, mjcf, servo_rates
from gaitkit.sim.robot import parse_robot

from tests.robots import default_robot_dict, random_robot

ROOT = Path(__file__).resolve().parents[3]


def test_import_sim_and_mjcf_stay_light():
    code = "import sys, gaitkit.sim, gaitkit.sim.physics, gaitkit.sim.physics.mjcf; print('mujoco' in sys.modules)"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=60)
    assert result.stdout.strip() == "False", result.stderr


def test_feet_sit_at_the_files_positions_when_completely_forward():
    robot = parse_robot(default_robot_dict())
    for leg, geometry in zip(robot.legs, leg_geometry(robot), strict=True):
        assert geometry.hip_x + geometry.foot_dx == pytest.approx(leg.foot_x * 1e-4)
        assert geometry.hip_y + geometry.foot_dy == pytest.approx(leg.foot_y * 1e-4)
        assert geometry.reach == pytest.approx(robot.physics.leg_reach_mm * 1e-3)
        # Completely back is max_back behind completely forward, on the swing arc.
        back = geometry.reach * math.sin(geometry.swing_range / 2) * 2
        assert back == pytest.approx(leg.max_back * 1e-4)
        assert geometry.swing_angle(leg.max_back * 1e-4) == pytest.approx(geometry.swing_range)
        assert geometry.swing_angle(0) == pytest.approx(0)


def test_compiled_model_has_the_files_ranges_and_rates():
    data = default_robot_dict()
    data["legs"][2]["max_up"] = 50
    data["legs"][2]["activations_back"] = 6
    robot = parse_robot(data)
    model = mujoco.MjModel.from_xml_string(mjcf(robot))
    lift = model.joint("R2_lift")
    assert lift.range.tolist() == pytest.approx([-0.03, 0.005])
    assert model.actuator("R2_lift").actrange.tolist() == pytest.approx([-0.03, 0.005])
    up, down, back, forward = servo_rates(robot)[2]
    assert up == pytest.approx(robot.legs[2].rate_up * 1e-4 / 0.1)
    assert model.actuator("R2_swing").ctrlrange.tolist() == pytest.approx([-forward, back])
    # Six activations at the back rate cover the swing range, as six cover max_back in the model.
    assert 6 * 0.1 * back == pytest.approx(model.joint("R2_swing").range[1], rel=0.02)
    assert back < servo_rates(robot)[0][2]


def test_leg_geometry_in_the_file_changes_the_model():
    data = default_robot_dict()
    before = mjcf(parse_robot(data))
    data["legs"][4]["foot"] = [-1200, -1000]
    after = mjcf(parse_robot(data))
    assert before != after
    old, new = (mujoco.MjModel.from_xml_string(x) for x in (before, after))
    moved = new.body("R3_swing").pos - old.body("R3_swing").pos
    assert moved.tolist() == pytest.approx([-0.015, -0.01, 0])
    assert new.body("L3_swing").pos.tolist() == pytest.approx(old.body("L3_swing").pos.tolist())


def test_physics_parameters_reach_the_model():
    data = default_robot_dict()
    data["physics"] = {"timestep_ms": 1, "friction": 0.6, "body_mass_g": 900, "lift_force": 12}
    model = mujoco.MjModel.from_xml_string(mjcf(parse_robot(data)))
    assert model.opt.timestep == pytest.approx(0.001)
    assert model.geom("floor").friction[0] == pytest.approx(0.6)
    assert model.body("body").mass[0] == pytest.approx(0.9)
    assert model.actuator("L1_lift").forcerange.tolist() == pytest.approx([-12, 12])


def test_servo_force_falls_to_zero_at_the_no_load_speed():
    data = default_robot_dict()
    data["physics"] = {"motor_speed_factor": 2, "lift_force": 16}
    robot = parse_robot(data)
    model = mujoco.MjModel.from_xml_string(mjcf(robot))
    up, down, _, _ = servo_rates(robot)[0]
    # The back-EMF damping eats the whole force limit at twice the faster calibrated rate.
    assert model.joint("R1_lift").damping[0] * 2 * max(up, down) == pytest.approx(16)
    data["physics"] = {"motor_speed_factor": 0}
    assert mujoco.MjModel.from_xml_string(mjcf(parse_robot(data))).joint("R1_lift").damping[0] == 0


def test_random_robots_compile_and_keep_their_hips_on_their_side():
    rng = np.random.default_rng(7)
    for _ in range(20):
        robot = random_robot(rng)
        model = mujoco.MjModel.from_xml_string(mjcf(robot))
        for leg, geometry in zip(robot.legs, leg_geometry(robot), strict=True):
            assert geometry.hip_y * leg.foot_y > 0
            assert geometry.hip_x + geometry.foot_dx == pytest.approx(leg.foot_x * 1e-4)
            assert geometry.hip_y + geometry.foot_dy == pytest.approx(leg.foot_y * 1e-4)
            assert 2 * geometry.reach * math.sin(geometry.swing_range / 2) == pytest.approx(leg.max_back * 1e-4)
        assert model.nu == 12
