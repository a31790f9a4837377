"""A robot written by sim.robot_writer loads back to the same robot, with its comment block on top."""

import dataclasses
import tomllib

import pytest
from gaitkit.sim.physics.families import robot_variants
from gaitkit.sim.robot import default_robot, parse_robot
from gaitkit.sim.robot_writer import robot_toml


def _same(a, b):
    strip = {"source": "", "digest": ""}
    return dataclasses.replace(a, **strip) == dataclasses.replace(b, **strip)


@pytest.mark.parametrize("variant", sorted(robot_variants(default_robot())))
def test_every_variant_round_trips(variant):
    robot = robot_variants(default_robot())[variant]
    text = robot_toml(robot, ["fitted by a test", "second line"])
    assert text.startswith("# fitted by a test\n# second line\n")
    assert _same(parse_robot(tomllib.loads(text), "written"), robot)


def test_profile_physics_and_awkward_names_round_trip():
    robot = dataclasses.replace(default_robot().with_profile("paper"), name='quote " back \\ tab\t nl\n del\x7f é',
                                tipped_percent=37,
                                physics=dataclasses.replace(default_robot().physics, friction=0.7125))
    back = parse_robot(tomllib.loads(robot_toml(robot)), "written")
    assert _same(back, robot)
    assert (back.name, back.profile, back.tipped_percent, back.physics.friction) == (robot.name, "paper", 37, 0.7125)


def test_non_finite_numbers_are_refused():
    robot = dataclasses.replace(default_robot(), physics=dataclasses.replace(default_robot().physics,
                                                                             friction=float("nan")))
    with pytest.raises(ValueError, match="finite"):
        robot_toml(robot)
