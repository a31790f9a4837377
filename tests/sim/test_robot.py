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
    ("model profile", lambda d: d.__setitem__("model", {"profile": "exact"}), "model.profile",
     "must be one of paper, gaitkit, got 'exact'"),
    ("model profile type", lambda d: d.__setitem__("model", {"profile": 1}), "model.profile", "must be one of"),
    ("tipped above 100", lambda d: d.__setitem__("model", {"tipped_percent": 101}), "model.tipped_percent", "101"),
    ("tipped not int", lambda d: d.__setitem__("model", {"tipped_percent": 0.5}), "model.tipped_percent",
     "integer"),
    ("model unknown key", lambda d: d.__setitem__("model", {"heading": True}), "model.heading", "unknown key"),
    ("model not a table", lambda d: d.__setitem__("model", 3), "model", "table"),
    ("channels too few", lambda d: d.__setitem__("servo_controller", {"channels": list(range(11))}),
     "servo_controller.channels", "a list of 12 integers"),
    ("channels bool", lambda d: d.__setitem__("servo_controller", {"channels": [True] + list(range(1, 12))}),
     "servo_controller.channels", "a list of 12 integers"),
    ("channel 32", lambda d: d.__setitem__("servo_controller", {"channels": [*range(11), 32]}),
     "servo_controller.channels[11]", "[0, 31], got 32"),
    ("channel twice", lambda d: d.__setitem__("servo_controller", {"channels": [*range(11), 3]}),
     "servo_controller.channels[11]", "channel 3 is already servo 3's"),
    ("controller unknown key", lambda d: d.__setitem__("servo_controller", {"baud": 9600}),
     "servo_controller.baud", "unknown key"),
]


def test_servo_controller_channels_map_servos():
    channels = [16, 17, 18, 19, 20, 21, 0, 1, 2, 3, 4, 5]
    robot = parse_robot(mutate(lambda d: d.__setitem__("servo_controller", {"channels": channels})), "m.toml")
    assert robot.channels == tuple(channels) and default_robot().channels == tuple(range(12))


def test_model_table_sets_profile_and_tipped_share():
    robot = parse_robot(mutate(lambda d: d.__setitem__("model", {"profile": "paper", "tipped_percent": 0})), "m.toml")
    assert (robot.profile, robot.tipped_percent) == ("paper", 0)
    assert default_robot().profile == "gaitkit" and default_robot().tipped_percent == 50
    assert robot.with_profile("gaitkit").digest == robot.digest
    with pytest.raises(ValueError, match="got 'x'"):
        robot.with_profile("x")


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


# Issue 16: values the model's 64-bit arithmetic cannot hold, and files the parser cannot, are one line.
HUGE = 99999999999999999999999
OUT_OF_RANGE = [
    ("huge com", lambda d: d["body"].__setitem__("com", [HUGE, 0]), "body.com[0]"),
    ("huge penalty", lambda d: d["body"].__setitem__("balance_penalty", HUGE), "body.balance_penalty"),
    ("huge weight", lambda d: d["body"].__setitem__("asymmetry_weight", HUGE), "body.asymmetry_weight"),
    ("negative weight", lambda d: d["body"].__setitem__("asymmetry_weight", -1), "body.asymmetry_weight"),
    ("huge foot", lambda d: d["legs"][0].__setitem__("foot", [0, -HUGE]), "legs[0].foot[1]"),
    ("huge max_back", lambda d: d["defaults"].__setitem__("max_back", HUGE), "defaults.max_back"),
    ("huge rate", lambda d: d["legs"][2].__setitem__("rate_up", HUGE), "legs[2].rate_up"),
    ("huge activations", lambda d: d["defaults"].__setitem__("activations_back", HUGE),
     "defaults.activations_back"),
    ("huge pulse", lambda d: d["defaults"].__setitem__("pulse_up", HUGE), "legs[0].pulse_up"),
    ("huge physics int", lambda d: d.__setitem__("physics", {"friction": 10 ** 400}), "physics.friction"),
    ("huge physics float", lambda d: d.__setitem__("physics", {"lift_force": 1e300}), "physics.lift_force"),
    ("huge format", lambda d: d.__setitem__("format", 10 ** 5000), "format"),
]


@pytest.mark.parametrize(("change", "field"), [c[1:] for c in OUT_OF_RANGE], ids=[c[0] for c in OUT_OF_RANGE])
def test_out_of_range_values_are_refused_with_the_value(change, field):
    with pytest.raises(InputError) as info:
        parse_robot(mutate(change), "bad.toml")
    assert info.value.field == field
    assert "got " in info.value.problem and len(info.value.line()) < 200


def test_largest_allowed_values_evaluate_without_overflow():
    from gaitkit.sim.model import distance, fitness
    from gaitkit.sim.sequence import ActivationSequence

    data = default_robot_dict()
    data["body"].update(com=[100_000, -100_000], balance_penalty=100_000, asymmetry_weight=1000,
                        balance_margin=100_000, contact_tolerance=100_000)
    robot = parse_robot(data)
    sequence = ActivationSequence.from_marked([-1, 0x969, 0x696])
    assert isinstance(distance(robot, sequence), int) and isinstance(fitness(robot, sequence), int)


@pytest.mark.parametrize(("text", "words"), [
    ("x = " + "[" * 200_000, "nested too deeply"),
    ("x = " + "{a = " * 5000, "nested too deeply"),
    ("format = " + "1" * 5000, "4300"),
], ids=["nested arrays", "nested tables", "5000 digits"])
def test_unparseable_toml_is_one_line(tmp_path, text, words):
    path = write(tmp_path, text)
    with pytest.raises(InputError) as info:
        load_robot(path)
    assert words in info.value.line() and "\n" not in info.value.line()
    assert info.value.source == str(path)


def test_fifo_robot_is_refused_without_blocking(tmp_path):
    import os

    path = tmp_path / "robot.toml"
    os.mkfifo(path)
    with pytest.raises(InputError, match="not a regular file"):
        load_robot(path)
