"""Robot descriptions for tests: the default robot's dict, and random robots that satisfy the format."""

import tomllib
from importlib import resources

from gaitkit.sim.robot import parse_robot

__all__ = ["default_robot_dict", "random_robot", "random_robot_dict"]


def default_robot_dict():
    """The bundled robot's TOML as a fresh dict, to be modified by a test."""
    return tomllib.loads(resources.files("gaitkit.robots").joinpath("servobot.toml").read_text())


def random_robot_dict(rng):
    """A random but valid robot description: uneven legs, partial throws, odd rates."""
    def randint(low, high):
        return int(rng.integers(low, high + 1))

    legs = []
    # Legs of one robot are alike but not equal, as measured legs are: similar reach, uneven by a few mm.
    base_down = randint(-500, -100)
    base_throw = randint(100, 700)
    for index in range(6):
        side = 1 if index % 2 else -1
        row = index // 2
        max_down = base_down + randint(-40, 40)
        max_up = max_down + base_throw + randint(-50, 50)
        max_back = randint(30, 600)
        leg = {
            "foot": [randint(900, 1600) - row * randint(1000, 1400), side * randint(400, 1200)],
            "max_up": max_up, "max_down": max_down, "max_back": max_back,
            "start_up": randint(max_down, max_up), "start_back": randint(0, max_back),
            "pulse_up": randint(500, 1400), "pulse_down": randint(1600, 2500),
            "pulse_back": randint(1600, 2500), "pulse_forward": randint(500, 1400),
        }
        if rng.random() < 0.5:
            leg["pulse_up"], leg["pulse_down"] = leg["pulse_down"], leg["pulse_up"]
        for direction in ("up", "down", "back", "forward"):
            if rng.random() < 0.5:
                leg[f"rate_{direction}"] = randint(5, 400)
            else:
                leg[f"activations_{direction}"] = randint(1, 6)
        legs.append(leg)
    return {
        "format": 1,
        "name": "random",
        "body": {"com": [randint(-200, 200), randint(-150, 150)], "contact_tolerance": randint(0, 60),
                 "balance_margin": randint(0, 120),
                 "balance_penalty": randint(0, 200), "asymmetry_weight": randint(0, 3)},
        "legs": legs,
    }


def random_robot(rng):
    """A validated random :class:`sim.robot.Robot`."""
    return parse_robot(random_robot_dict(rng), "<random robot>")
