"""Robot descriptions written back to TOML: every field explicit, so a written file loads to the same robot.

:func:`robot_data` is the robot as the TOML's structure (what :func:`sim.robot.parse_robot` reads);
:func:`robot_toml` is that structure as text, with an optional comment block on top (where a fitted robot
names its source and its fit error). Only the types a robot file holds are written: integers, finite floats,
strings, ``[x, y]`` points, tables and the ``[[legs]]`` array.
"""

import dataclasses
import math

__all__ = ["robot_data", "robot_toml"]


def robot_data(robot):
    """The robot as the dict a robot TOML parses to (format 1), every leg's fields written out."""
    legs = []
    for leg in robot.legs:
        fields = dataclasses.asdict(leg)
        entry = {"foot": [fields.pop("foot_x"), fields.pop("foot_y")]}
        entry.update(fields)
        legs.append(entry)
    return {
        "format": 1, "name": robot.name,
        "body": {"com": [robot.com_x, robot.com_y], "contact_tolerance": robot.contact_tolerance,
                 "balance_margin": robot.balance_margin, "balance_penalty": robot.balance_penalty,
                 "asymmetry_weight": robot.asymmetry_weight},
        "model": {"profile": robot.profile, "tipped_percent": robot.tipped_percent},
        "legs": legs,
        "physics": dataclasses.asdict(robot.physics),
        "servo_controller": {"channels": list(robot.channels)},
    }


def robot_toml(robot, comments=()):
    """The robot as TOML text; each of ``comments`` becomes a ``#`` line at the top."""
    data = robot_data(robot)
    lines = [f"# {line}".rstrip() for text in comments for line in str(text).splitlines() or [""]]
    lines += [f"format = {data['format']}", f"name = {_string(data['name'])}"]
    for table in ("body", "model"):
        lines += ["", f"[{table}]", *(f"{key} = {_value(value)}" for key, value in data[table].items())]
    for index, leg in enumerate(data["legs"]):
        lines += ["", f"[[legs]]  # leg {index}", *(f"{key} = {_value(value)}" for key, value in leg.items())]
    lines += ["", "[physics]", *(f"{key} = {_value(value)}" for key, value in data["physics"].items())]
    lines += ["", "[servo_controller]", f"channels = {_value(data['servo_controller']['channels'])}"]
    return "\n".join(lines) + "\n"


def _value(value):
    if isinstance(value, bool):
        raise TypeError(f"a robot file holds no booleans, got {value!r}")
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ValueError(f"a robot file holds finite numbers only, got {value!r}")
        return repr(value)
    if isinstance(value, str):
        return _string(value)
    if isinstance(value, list):
        return "[" + ", ".join(_value(v) for v in value) + "]"
    raise TypeError(f"cannot write {type(value).__name__} {value!r} to a robot file")


def _string(text):
    """A TOML basic string: quote, backslash and every control character but tab escaped (TOML 1.0, 2.4)."""
    out = []
    for char in text:
        if char in '"\\':
            out.append("\\" + char)
        elif (ord(char) < 0x20 and char != "\t") or ord(char) == 0x7F:
            out.append(f"\\u{ord(char):04X}")
        else:
            out.append(char)
    return '"' + "".join(out) + '"'
