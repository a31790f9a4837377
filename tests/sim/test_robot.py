import math

import pytest
from gaitkit.sim.errors import InputError
from gaitkit.sim.robot import default_robot, load_robot, parse_robot

from tests.robots import default_robot_dict


def write(tmp_path, text):
    path = tmp_path / "robot.toml"
    path.write_text(text)
    return path


def test_default_robot_is_nominal_and_symmetric():
    robot = default_robot()
    assert robot.name == "ServoBot (nominal)"
    assert len(robot.legs) == 6
    for right, left in ((0, 1), (2, 3), (4, 5)):
        a, b = robot.legs[right], robot.legs[left]
        assert (a.foot_x, -a.foot_y) == (b.foot_x, b.foot_y)
        assert (a.rate_up, a.rate_down, a.rate_back, a.rate_forward) == (b.rate_up, b.rate_down,
                                                                         b.rate_back, b.rate_forward)
    assert len(robot.digest) == 64


def test_rates_are_throw_over_activations_rounded_up():
    data = default_robot_dict()
    data["defaults"]["activations_back"] = 7
    robot = parse_robot(data)
    assert robot.legs[0].rate_back == math.ceil(300 / 7)
    # Seven activations of that rate reach the full throw; six do not.
    assert 7 * robot.legs[0].rate_back >= 300 > 6 * robot.legs[0].rate_back


def test_leg_overrides_default_rate():
    data = default_robot_dict()
    data["legs"][3]["rate_back"] = 40
    robot = parse_robot(data)
    assert robot.legs[3].rate_back == 40
    assert robot.legs[2].rate_back == 100


def test_load_robot_records_file_digest(tmp_path):
    import hashlib
    from importlib import resources
    text = resources.files("gaitkit.robots").joinpath("servobot.toml").read_text()
    path = write(tmp_path, text)
    robot = load_robot(path)
    assert robot.digest == hashlib.sha256(path.read_bytes()).hexdigest()
    assert robot.source == str(path)


def mutate(change):
    data = default_robot_dict()
    change(data)
    return data


BAD = [
    ("missing field", lambda d: d["defaults"].pop("max_back"), "legs[0].max_back", "missing"),
    ("wrong type", lambda d: d["defaults"].__setitem__("max_up", "high"), "defaults.max_up", "integer"),
    ("zero rate", lambda d: d["legs"][2].__setitem__("rate_up", 0), "legs[2].rate_up", "> 0"),
    ("negative rate", lambda d: d["defaults"].__setitem__("activations_down", -1), "defaults.activations_down",
     "> 0"),
    ("up below down", lambda d: d["legs"][1].__setitem__("max_up", -400), "legs[1].max_up", "above max_down"),
    ("unknown key", lambda d: d["legs"][4].__setitem__("colour", "red"), "legs[4].colour", "unknown key"),
    ("unknown top key", lambda d: d.__setitem__("wheels", 4), "wheels", "unknown key"),
    ("five legs", lambda d: d["legs"].pop(), "legs", "exactly 6 legs, got 5"),
    ("seven legs", lambda d: d["legs"].append(dict(d["legs"][0])), "legs", "exactly 6 legs, got 7"),
    ("rate and activations", lambda d: d["legs"][0].update(rate_up=3, activations_up=2), "legs[0].rate_up",
     "not both"),
    ("start outside", lambda d: d["legs"][0].__setitem__("start_back", 301), "legs[0].start_back", "[0, max_back]"),
    ("wrong side", lambda d: d["legs"][1].__setitem__("foot", [1350, -900]), "legs[1].foot", "left"),
    ("pulse range", lambda d: d["defaults"].__setitem__("pulse_up", 5000), "legs[0].pulse_up", "us"),
    ("bool is not int", lambda d: d["body"].__setitem__("balance_penalty", True), "body.balance_penalty",
     "integer"),
    ("format", lambda d: d.__setitem__("format", 9), "format", "unsupported"),
]


@pytest.mark.parametrize(("change", "field", "words"), [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_bad_robot_names_field(change, field, words):
    with pytest.raises(InputError) as info:
        parse_robot(mutate(change), "bad.toml")
    assert info.value.field == field
    assert words in info.value.problem
    assert info.value.line().startswith(f"bad.toml: {field}: ")


def test_bad_toml_syntax_names_file(tmp_path):
    path = write(tmp_path, "format = 1\n[body\n")
    with pytest.raises(InputError) as info:
        load_robot(path)
    assert str(path) in info.value.line() and "not valid TOML" in info.value.line()


def test_missing_file(tmp_path):
    with pytest.raises(InputError, match="cannot read"):
        load_robot(tmp_path / "absent.toml")


def test_physics_table_is_optional_with_defaults():
    from gaitkit.sim.robot import Physics

    assert parse_robot(default_robot_dict()).physics == Physics()
    data = default_robot_dict()
    data["physics"] = {"friction": 0.7, "timestep_ms": 0.5, "settle_ms": 0}
    physics = parse_robot(data).physics
    assert (physics.friction, physics.timestep_ms, physics.settle_ms) == (0.7, 0.5, 0.0)
    assert physics.body_mass_g == Physics().body_mass_g


BAD_PHYSICS = [
    ("unknown", {"gravity": 9.81}, "physics.gravity", "unknown key"),
    ("string", {"friction": "high"}, "physics.friction", "number"),
    ("bool", {"body_mass_g": True}, "physics.body_mass_g", "number"),
    ("zero", {"lift_stiffness": 0}, "physics.lift_stiffness", "> 0"),
    ("negative", {"lift_damping": -1}, "physics.lift_damping", ">= 0"),
    ("infinite", {"leg_mass_g": math.inf}, "physics.leg_mass_g", "finite"),
    ("timestep", {"timestep_ms": 3}, "physics.timestep_ms", "divide"),
    ("short leg", {"leg_reach_mm": 10}, "physics.leg_reach_mm", "half the largest max_back"),
    ("not a table", 3, "physics", "must be a table"),
]


@pytest.mark.parametrize(("table", "field", "words"), [b[1:] for b in BAD_PHYSICS], ids=[b[0] for b in BAD_PHYSICS])
def test_bad_physics_names_field(table, field, words):
    data = default_robot_dict()
    data["physics"] = table
    with pytest.raises(InputError) as info:
        parse_robot(data, "bad.toml")
    assert info.value.field == field
    assert words in info.value.problem


def test_motor_speed_factor_off_or_above_one():
    data = default_robot_dict()
    data["physics"] = {"motor_speed_factor": 0}
    assert parse_robot(data).physics.motor_speed_factor == 0
    data["physics"] = {"motor_speed_factor": 0.5}
    with pytest.raises(InputError, match="motor_speed_factor: must be 0 .off. or > 1"):
        parse_robot(data, "bad.toml")
