"""A generated corpus of malformed inputs for every command that reads a file or a numeric option (issue 16).

Each case starts from a valid base file (a gait, a chromosome, a robot, a ROM image in each format, an evolve
directory) and applies one mutation: a key deleted, a wrong type, a value out of range, a huge integer, deep
nesting, truncation, binary garbage, an empty file, a directory, a FIFO. Every case must end with the
documented exit code (2, bad input), exactly one line on stderr naming the file and, where there is one, the
field, no traceback, and no output file (whole or partial) left behind.
"""

import json
import os
import re
import shutil
from importlib import resources

import pytest

from tests.cli import gaitkit

GAIT = [-1, "0x969", "0x969", "0x969", "0x696", "0x696", "0x696"]
CHROMOSOME = {"format": "gaitkit-chromosome", "version": 1, "tail": [["0x969", 0]],
              "cycle": [["0x969", 3], ["0x696", 3]], "coordinators": 0, "inhibitors": "0x0000"}
ROBOT = resources.files("gaitkit.robots").joinpath("servobot.toml").read_text(encoding="utf-8")
HUGE = "9" * 5000
NESTED = "[" * 200_000


class Case:
    """One malformed input: ``build(folder)`` writes the input into ``folder`` and returns the arguments."""

    def __init__(self, name, build, source=True, field=None):
        self.name, self.build, self.source, self.field = name, build, source, field


# ---- files: mutations that apply to any input file, each a function (folder, name, valid bytes) -> path
def _write(data):
    def make(folder, name, valid):
        path = folder / name
        path.write_bytes(data(valid) if callable(data) else data)
        return path
    return make


def _directory(folder, name, valid):
    (folder / name).mkdir()
    return folder / name


def _fifo(folder, name, valid):
    os.mkfifo(folder / name)
    return folder / name


def _device(folder, name, valid):
    (folder / name).symlink_to("/dev/zero")
    return folder / name


def _missing(folder, name, valid):
    return folder / name


def _dangling(folder, name, valid):
    (folder / name).symlink_to(folder / "nowhere")
    return folder / name


FILE_MUTATIONS = {
    "empty": _write(b""),
    "whitespace": _write(b" \n\t\n"),
    "truncated": _write(lambda v: v[:min(len(v) // 2, 12)]),   # within the used words of an image
    "truncated-one-byte": _write(lambda v: v[:len(v.rstrip(b"\n ")) - 1]),   # the last character
    "garbage": _write(bytes(range(256)) * 4),
    "not-utf8": _write(b"\xff\xfe\xfa" * 10),
    "nul-bytes": _write(b"\0" * 64),
    "nested-arrays": _write(NESTED.encode()),
    "directory": _directory,
    "fifo": _fifo,
    "device": _device,
    "missing": _missing,
    "dangling-symlink": _dangling,
}
JSON_MUTATIONS = {
    "nested-objects": _write(b'{"a": ' * 100_000),
    "huge-int": _write(HUGE.encode()),
    "huge-int-inside": _write(lambda v: v.replace(b"-1", HUGE.encode(), 1) if v.startswith(b"[")
                              else v.replace(b'"coordinators": 0', b'"coordinators": ' + HUGE.encode())),
    "json-null": _write(b"null"),
    "json-string": _write(b'"gait"'),
    "json-number": _write(b"12"),
    "json-true": _write(b"true"),
    "trailing-garbage": _write(lambda v: v + b"}}"),
}


def _json(value):
    return json.dumps(value).encode()


# ---- the commands that read a gait file, with their output (if any) in the case's folder
def _gait_commands(path, folder):
    return {
        "simulate": ["simulate", path],
        "compile": ["compile", path, "-o", folder / "out.hex"],
        "show": ["show", path, "--svg", folder / "out.svg"],
        "trace": ["trace", path],
        "compare": ["compare", "examples/gaits/tripod.json", path],
        "expand": ["expand", path],
    }


def _file_cases():
    for kind, valid in (("gait", _json(GAIT)), ("chromosome", _json(CHROMOSOME))):
        mutations = {**FILE_MUTATIONS, **JSON_MUTATIONS}
        for mutation, make in mutations.items():
            commands = ("simulate", "compile", "show", "trace", "compare", "expand") if kind == "gait" else (
                "expand", "compile", "simulate")
            for command in commands:
                def build(folder, make=make, valid=valid, command=command, kind=kind):
                    return _gait_commands(make(folder, f"{kind}.json", valid), folder)[command]
                yield Case(f"{kind}-{mutation}-{command}", build)


# ---- gait and chromosome fields
GAIT_FIELDS = [
    ("activation-13-bits", [-1, "0x1000"], "[1]"), ("activation-negative", [-1, -2], "[1]"),
    ("activation-bool", [-1, True], "[1]"), ("activation-float", [-1, 1.5], "[1]"),
    ("activation-text", [-1, "zz"], "[1]"), ("activation-null", [-1, None], "[1]"),
    ("activation-list", [-1, []], "[1]"), ("activation-huge-hex", [-1, "0x" + "F" * 5000], "[1]"),
    ("activation-huge-decimal", [-1, HUGE], "[1]"), ("activation-2e63", [-1, 2 ** 63], "[1]"),
    ("no-marker", ["0x969", "0x696"], None), ("two-markers", [-1, "0x969", -1, "0x696"], None),
    ("empty-cycle", ["0x969", -1], None), ("empty-list", [], None),
    ("object-not-gait", {"hello": 1}, None), ("expanded-not-list", {"expanded": "0x969"}, "expanded"),
    ("expanded-bad-element", {"expanded": [-1, "0x1000"]}, "expanded[1]"),
    ("expanded-no-marker", {"expanded": ["0x969"]}, "expanded"),
]
CHROMOSOME_FIELDS = [
    *[(f"delete-{key}", {key: None}, key) for key in ("tail", "cycle", "coordinators", "inhibitors")],
    ("version-true", {"version": True}, "version"), ("version-float", {"version": 1.0}, "version"),
    ("version-2", {"version": 2}, "version"), ("version-string", {"version": "1"}, "version"),
    ("version-huge", {"version": 10 ** 40}, "version"), ("format-wrong", {"format": "gait"}, "format"),
    ("unknown-key", {"colour": "red"}, "colour"),
    ("tail-not-list", {"tail": "0x969"}, "tail"), ("cycle-not-list", {"cycle": 5}, "cycle"),
    ("cycle-empty", {"cycle": []}, "cycle"), ("gene-not-list", {"cycle": ["0x969"]}, "cycle[0]"),
    ("gene-three", {"cycle": [["0x969", 1, 1]]}, "cycle[0]"),
    ("gene-activation-range", {"cycle": [["0x1000", 1]]}, "cycle[0][0]"),
    ("gene-activation-bool", {"cycle": [[True, 1]]}, "cycle[0][0]"),
    ("gene-activation-huge", {"cycle": [["0x" + "F" * 5000, 1]]}, "cycle[0][0]"),
    ("gene-repetitions-negative", {"cycle": [["0x969", -1]]}, "cycle[0][1]"),
    ("gene-repetitions-huge", {"cycle": [["0x969", 10 ** 30]]}, "cycle[0][1]"),
    ("gene-repetitions-float", {"cycle": [["0x969", 1.5]]}, "cycle[0][1]"),
    ("coordinators-range", {"coordinators": 0x1000}, "coordinators"),
    ("coordinators-bool", {"coordinators": False}, "coordinators"),
    ("coordinators-text", {"coordinators": "lots"}, "coordinators"),
    ("inhibitors-range", {"inhibitors": "0x8000"}, "inhibitors"),
    ("inhibitors-negative", {"inhibitors": -1}, "inhibitors"),
    ("inhibitors-list", {"inhibitors": [1]}, "inhibitors"),
    ("cycle-no-activation", {"cycle": [["0x969", 0]]}, "cycle"),
]


def _chromosome(change):
    data = dict(CHROMOSOME)
    for key, value in change.items():
        if value is None:
            del data[key]
        else:
            data[key] = value
    return data


def _field_cases():
    for name, value, field in GAIT_FIELDS:
        for command in ("simulate", "compile", "trace"):
            def build(folder, value=value, command=command):
                path = folder / "gait.json"
                path.write_bytes(_json(value))
                return _gait_commands(path, folder)[command]
            yield Case(f"gait-{name}-{command}", build, field=field)
    for name, change, field in CHROMOSOME_FIELDS:
        for command in ("expand", "compile"):
            def build(folder, change=change, command=command):
                path = folder / "chromosome.json"
                path.write_bytes(_json(_chromosome(change)))
                return _gait_commands(path, folder)[command]
            # A chromosome without one of its four keys is no chromosome: the gait reader says so, no field.
            yield Case(f"chromosome-{name}-{command}", build,
                       field=None if name.startswith("delete-") and command == "compile" else field)


# ---- robot TOML
def _set(text, table, key, value):
    """``text`` with the first ``key = ...`` after ``[table]`` set to ``value`` (None: the line removed)."""
    start = text.index(f"[{table}]") if table else 0
    match = re.compile(rf"^{key} = [^#\n]*", re.MULTILINE).search(text, start)
    line = "" if value is None else f"{key} = {value} "
    return text[:match.start()] + line + text[match.end():]


ROBOT_VALUES = {
    "delete": None, "text": '"ten"', "bool": "true", "float": "1.5", "array": "[1]", "table": "{a = 1}",
    "huge": "99999999999999999999999", "negative-huge": "-99999999999999999999999", "digits-5000": HUGE,
    "inf": "inf", "nan": "nan",
}
ROBOT_FIELDS = [("body", key) for key in ("contact_tolerance", "balance_margin", "balance_penalty",
                                           "asymmetry_weight")] + [
    ("defaults", key) for key in ("max_up", "max_down", "max_back", "start_up", "start_back", "activations_up",
                                  "activations_back", "pulse_up", "pulse_back")]
ROBOT_SPECIAL = [
    ("com-huge", lambda t: _set(t, "body", "com", "[99999999999999999999999, 0]"), "body.com[0]"),
    ("com-one", lambda t: _set(t, "body", "com", "[0]"), "body.com"),
    ("com-text", lambda t: _set(t, "body", "com", '["a", "b"]'), "body.com"),
    ("com-delete", lambda t: _set(t, "body", "com", None), "body.com"),
    ("foot-huge", lambda t: _set(t, "legs", "foot", "[0, -99999999999999999999999]"), "legs[0].foot[1]"),
    ("foot-wrong-side", lambda t: _set(t, "legs", "foot", "[1350, 900]"), "legs[0].foot"),
    ("asymmetry-over", lambda t: _set(t, "body", "asymmetry_weight", "1001"), "body.asymmetry_weight"),
    ("penalty-negative", lambda t: _set(t, "body", "balance_penalty", "-1"), "body.balance_penalty"),
    ("max-back-zero", lambda t: _set(t, "defaults", "max_back", "0"), "max_back"),
    ("activations-over", lambda t: _set(t, "defaults", "activations_up", "10001"), "defaults.activations_up"),
    ("activations-zero", lambda t: _set(t, "defaults", "activations_up", "0"), "defaults.activations_up"),
    ("pulse-low", lambda t: _set(t, "defaults", "pulse_up", "100"), "pulse_up"),
    ("start-outside", lambda t: _set(t, "defaults", "start_back", "301"), "start_back"),
    ("format-2", lambda t: _set(t, None, "format", "2"), "format"),
    ("format-huge", lambda t: _set(t, None, "format", "99999999999999999999999"), "format"),
    ("format-bool", lambda t: _set(t, None, "format", "true"), "format"),
    ("unknown-key", lambda t: t.replace("[body]\n", "[body]\nwheels = 4\n"), "body.wheels"),
    ("body-not-table", lambda t: t.replace("[body]\n", "[bodyx]\n") + "body = 1\n", None),
    ("five-legs", lambda t: t[:t.rindex("[[legs]]")], "legs"),
    ("nested-value", lambda t: _set(t, "body", "balance_penalty", "[" * 5000 + "]" * 5000), None),
    ("nested-tables", lambda t: t + "x = " + "{a = " * 3000, None),
    ("physics-huge", lambda t: t + "\n[physics]\nfriction = 1e300\n", "physics.friction"),
    ("physics-huge-int", lambda t: t + "\n[physics]\nlift_force = 99999999999999999999999\n", "physics.lift_force"),
    ("physics-inf", lambda t: t + "\n[physics]\nlift_force = inf\n", "physics.lift_force"),
    ("physics-nan", lambda t: t + "\n[physics]\nfriction = nan\n", "physics.friction"),
    ("physics-negative", lambda t: t + "\n[physics]\nsettle_ms = -1\n", "physics.settle_ms"),
    ("physics-text", lambda t: t + '\n[physics]\ntimestep_ms = "2"\n', "physics.timestep_ms"),
    ("physics-unknown", lambda t: t + "\n[physics]\ngravity = 9.8\n", "physics.gravity"),
]


def _robot_cases():
    for mutation, make in FILE_MUTATIONS.items():
        if mutation == "truncated-one-byte":
            continue   # "1000" cut to "100" is still a robot
        for command in ("simulate", "trace"):
            def build(folder, make=make, command=command):
                return [command, "examples/gaits/tripod.json", "--robot", make(folder, "robot.toml", ROBOT.encode())]
            yield Case(f"robot-{mutation}-{command}", build)
    for table, key in ROBOT_FIELDS:
        for value_name, value in ROBOT_VALUES.items():
            def build(folder, table=table, key=key, value=value):
                path = folder / "robot.toml"
                path.write_text(_set(ROBOT, table, key, value))
                return ["simulate", "examples/gaits/tripod.json", "--robot", path]
            # A defaults field deleted is missing for leg 0; digits-5000 fails the TOML parser (no field).
            field = key if value_name not in ("digits-5000",) else None
            yield Case(f"robot-{table}.{key}-{value_name}", build, field=field)
    for name, change, field in ROBOT_SPECIAL:
        for command in ("simulate", "compare"):
            def build(folder, change=change, command=command):
                path = folder / "robot.toml"
                path.write_text(change(ROBOT))
                return [command, "examples/gaits/tripod.json", "--robot", path]
            yield Case(f"robot-{name}-{command}", build, field=field)


# ---- ROM images in every format, and manifests
def _image(fmt):
    from gaitkit.gait_compiler import compile_sequence, encode_image
    from gaitkit.sim.sequence import ActivationSequence

    return encode_image(compile_sequence(ActivationSequence.from_marked(GAIT), depth=32), fmt, version="test")


IMAGE_MUTATIONS = {
    **FILE_MUTATIONS,
    "odd-bytes": _write(lambda v: v + b"\x01"),
    "appended-words": _write(lambda v: v + v),
    "header-zeroed": _write(lambda v: b"\0\0" + v[2:] if v[:1] not in b"{:" else v.replace(b"FA", b"00", 1)),
    "too-deep": _write(lambda v: b"\0\0" * (1 << 16) + v),
}
MANIFEST_FIELDS = {
    **{f"delete-{key}": (key, None) for key in ("format", "word_width", "depth_available", "words",
                                                "source_digest", "depth_used", "loop_start", "cycle_end", "rle")},
    **{f"wrong-type-{key}": (key, "7") for key in ("word_width", "depth_available", "words", "depth_used",
                                                   "loop_start", "cycle_end", "rle")},
    **{f"bool-{key}": (key, True) for key in ("word_width", "depth_available", "depth_used", "loop_start",
                                              "cycle_end")},
    "depth-10^12": ("depth_available", 10 ** 12), "depth-10^7": ("depth_available", 10 ** 7),
    "depth-zero": ("depth_available", 0), "depth-negative": ("depth_available", -1),
    "depth-65537": ("depth_available", 65537), "depth-too-small": ("depth", 3),
    "depth-2^63": ("depth_available", 2 ** 63), "word-width-8": ("word_width", 8),
    "depth-used-wrong": ("depth_used", 99), "loop-start-wrong": ("loop_start", 0), "rle-wrong": ("rle", True),
    "cycle-end-huge": ("cycle_end", 10 ** 30), "format-other": ("format", "gaitkit-chromosome"),
    "source-digest-number": ("source_digest", 5),
    "words-entry-number": ("words", [5]), "words-entry-bad-hex": ("words", [{"word": "0xZZ"}]),
    "words-entry-17-bits": ("words", [{"word": "0x10000"}]),
    "words-entry-bool-address": ("words", [{"word": "0xFA10", "address": True}]),
    "words-entry-huge-hex": ("words", [{"word": "0x" + "F" * 5000}]),
}


def _image_cases():
    for fmt, suffix in (("hex", "hex"), ("bin", "bin"), ("ihex", "ihex"), ("json", "json")):
        for mutation, make in IMAGE_MUTATIONS.items():
            if (mutation == "too-deep" and fmt != "bin") or (
                    mutation == "truncated-one-byte" and fmt in ("hex", "bin")):
                continue   # a word fewer of padding is still an image; bin's odd byte count is "odd-bytes"
            def build(folder, make=make, fmt=fmt, suffix=suffix):
                return ["decode", make(folder, f"rom.{suffix}", _image(fmt))]
            yield Case(f"image-{fmt}-{mutation}", build)
    for name, (key, value) in MANIFEST_FIELDS.items():
        def build(folder, key=key, value=value):
            key = "depth_available" if key == "depth" else key
            data = json.loads(_image("json"))
            if value is None:
                del data[key]
            else:
                data[key] = value
            path = folder / "rom.json"
            path.write_bytes(_json(data))
            return ["decode", path, "--json"]
        field = key if key != "words" or name.startswith(("delete", "wrong")) else "words[0]"
        yield Case(f"manifest-{name}", build, field=field)


# ---- evolve directories for report (and best.json as a gait)
def _evolve_mutations():
    def best(change):
        def apply(folder):
            path = folder / "run" / "best.json"
            data = json.loads(path.read_text())
            change(data)
            path.write_text(json.dumps(data))
        return apply

    def replace(name, text):
        def apply(folder):
            (folder / "run" / name).write_bytes(text)
        return apply

    def snapshot(text):
        def apply(folder):
            next((folder / "run" / "snapshots").iterdir()).write_bytes(text)
        return apply

    return [
        ("best-version-true", best(lambda d: d.__setitem__("version", True)), "best.json", "version"),
        ("best-version-3", best(lambda d: d.__setitem__("version", 3)), "best.json", "version"),
        ("best-version-1", best(lambda d: d.__setitem__("version", 1)), "best.json", "version"),
        ("best-format", best(lambda d: d.__setitem__("format", "x")), "best.json", "format"),
        ("best-no-expanded", best(lambda d: d.pop("expanded")), "best.json", "expanded"),
        ("best-expanded-bad", best(lambda d: d.__setitem__("expanded", [-1, "0x1000"])), "best.json",
         "expanded[1]"),
        ("best-fitness-text", best(lambda d: d.__setitem__("fitness", "x")), "best.json", "fitness"),
        ("best-fitness-bool", best(lambda d: d.__setitem__("fitness", True)), "best.json", "fitness"),
        ("best-distance-nan", best(lambda d: d.__setitem__("distance_cm", float("nan"))), "best.json",
         "distance_cm"),
        ("best-generation-float", best(lambda d: d.__setitem__("generation", 1.5)), "best.json", "generation"),
        ("best-seed-null", best(lambda d: d.__setitem__("seed", None)), "best.json", "seed"),
        ("best-robot-missing", best(lambda d: d.pop("robot")), "best.json", "robot"),
        ("best-nested", replace("best.json", NESTED.encode()), "best.json", None),
        ("best-huge-int", replace("best.json", b'{"format": ' + HUGE.encode() + b"}"), "best.json", None),
        ("best-empty", replace("best.json", b""), "best.json", None),
        ("best-garbage", replace("best.json", bytes(range(256))), "best.json", None),
        ("stats-empty", replace("stats.csv", b""), "stats.csv", "header"),
        ("stats-bad-header", replace("stats.csv", b"a,b\n1,2\n"), "stats.csv", "header"),
        ("stats-garbage", replace("stats.csv", b"\xff\xfe" * 20), "stats.csv", None),
        ("stats-huge-generation", replace("stats.csv", b"generation,best_fitness,mean_fitness,min_fitness,"
                                          b"best_distance_cm,restarts\n" + b"9" * 400 + b",1,1,1,1,0\n"),
         "stats.csv", "generation"),
        ("stats-nan", replace("stats.csv", b"generation,best_fitness,mean_fitness,min_fitness,best_distance_cm,"
                                           b"restarts\n1,nan,1,1,1,0\n"), "stats.csv", "best_fitness"),
        ("stats-short-row", replace("stats.csv", b"generation,best_fitness,mean_fitness,min_fitness,"
                                                 b"best_distance_cm,restarts\n1,2\n"), "stats.csv", "line 2"),
        ("snapshot-garbage", snapshot(b"\0\0\0"), "gen-", None),
        ("snapshot-nested", snapshot(NESTED.encode()), "gen-", None),
    ]


@pytest.fixture(scope="module")
def evolve_dir(tmp_path_factory):
    from gaitkit.sim.robot import default_robot

    from .run_fixtures import write_evolve_dir

    path = tmp_path_factory.mktemp("evolve") / "run"
    write_evolve_dir(path, default_robot(), seed=3, generations=6, snapshots=(3, 6), size=8)
    return path


def _report_cases():
    for name, apply, source, field in _evolve_mutations():
        def build(folder, apply=apply, name=name):
            apply(folder)
            return ["report", folder / "run", "--out", folder / "report"]
        yield Case(f"report-{name}", build, source=source, field=field)
        if name.startswith("best-expanded"):
            def build_gait(folder, apply=apply):
                apply(folder)
                return ["simulate", folder / "run" / "best.json"]
            yield Case(f"gait-evolve-result-{name}", build_gait, source="best.json", field=field)
    for name, make in (("missing", lambda f: f / "nothing"), ("regular-file", lambda f: f / "run" / "best.json"),
                       ("empty-dir", lambda f: (f / "run" / "snapshots"))):
        def build(folder, make=make):
            return ["report", make(folder), "--out", folder / "report"]
        yield Case(f"report-dir-{name}", build)


# ---- numeric options: negative, zero, infinite, NaN, huge, not a number
OPTION_VALUES = {"negative": "-1", "inf": "inf", "nan": "nan", "huge": "1e400", "digits-5000": HUGE,
                 "over-max": "4294967296000", "text": "ten", "empty": ""}
OPTIONS = [
    ("simulate", "--activations", ["examples/gaits/tripod.json"]),
    ("compare", "--activations", ["examples/gaits/tripod.json"]),
    ("trace", "--activations", ["examples/gaits/tripod.json"]),
    ("trace", "--clock", ["examples/gaits/tripod.json"]),
    ("trace", "--activation-ms", ["examples/gaits/tripod.json"]),
    ("hdl-sim", "--activations", ["examples/gaits/tripod.json"]),
    ("hdl-sim", "--clock", ["examples/gaits/tripod.json"]),
    ("hdl-sim", "--activation-ms", ["examples/gaits/tripod.json"]),
    ("verilog", "--clock", ["examples/gaits/tripod.json", "-o", "{out}/out.v"]),
    ("verilog", "--activation-ms", ["examples/gaits/tripod.json", "-o", "{out}/out.v"]),
    ("compile", "--depth", ["examples/gaits/tripod.json", "-o", "{out}/out.hex"]),
    ("decode", "--count", ["{rom}"]),
    ("physics", "--activations", ["examples/gaits/tripod.json"]),
    ("verify", "--activations", ["examples/gaits/tripod.json"]),
    ("verify", "--clock", ["examples/gaits/tripod.json"]),
    ("build", "--seed", ["examples/gaits/tripod.json", "--board", "icebreaker", "-o", "{out}/build"]),
]


def _option_cases():
    yield Case("option-hdl-sim-clock-hours-of-simulation", lambda folder: [
        "hdl-sim", "examples/gaits/tripod.json", "--clock", "1e9", "--activations", "100"], source="--clock")
    for command, option, rest in OPTIONS:
        for name, value in OPTION_VALUES.items():
            def build(folder, command=command, option=option, rest=rest, value=value):
                rom = folder / "rom.hex"
                rom.write_bytes(_image("hex"))
                args = [a.format(out=folder, rom=rom) for a in rest]
                return [command, *args, f"{option}={value}"]
            yield Case(f"option-{command}-{option.lstrip('-')}-{name}", build, source=option)


# ---- outputs that cannot be written
def _output_cases():
    gait = "examples/gaits/tripod.json"
    targets = {
        "proc": lambda f: "/proc/gaitkit-nonexistent/y",
        "under-regular-file": lambda f: f / "plain" / "y",
        "deep-under-regular-file": lambda f: f / "plain" / "a" / "b" / "y",
        "sys": lambda f: "/sys/gaitkit-y",
    }
    commands = {
        "compile-hex": lambda t: ["compile", gait, "-o", f"{t}.hex"],
        "compile-json": lambda t: ["compile", gait, "-o", f"{t}.json"],
        "show-png": lambda t: ["show", gait, "--png", f"{t}.png"],
        "show-svg": lambda t: ["show", gait, "--svg", f"{t}.svg"],
        "verilog": lambda t: ["verilog", gait, "-o", f"{t}.v"],
        "hdl-sim-vcd": lambda t: ["hdl-sim", gait, "--activations", "1", "--vcd", f"{t}.vcd"],
    }
    for target_name, target in targets.items():
        for command_name, command in commands.items():
            if command_name in ("verilog", "hdl-sim-vcd") and target_name not in ("under-regular-file", "proc"):
                continue   # elaborating the controller costs about a second: two cases suffice
            def build(folder, target=target, command=command):
                (folder / "plain").write_text("x")
                return command(target(folder))
            yield Case(f"output-{command_name}-{target_name}", build, source="last")

    def report(folder):
        (folder / "plain").write_text("x")
        return ["report", folder / "run", "--out", folder / "plain" / "report"]
    yield Case("output-report-under-regular-file", report, source="last")


CASES = [*_file_cases(), *_field_cases(), *_robot_cases(), *_image_cases(), *_report_cases(), *_option_cases(),
         *_output_cases()]


def _files(folder):
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_malformed_input_is_one_line_exit_2(case, tmp_path, evolve_dir):
    shutil.copytree(evolve_dir, tmp_path / "run")
    args = case.build(tmp_path)
    before = _files(tmp_path)
    result = gaitkit(*args)
    line = result.stderr
    assert result.returncode == 2, (result.returncode, result.stderr)
    assert line.endswith("\n") and line.count("\n") == 1, line
    assert "Traceback" not in line and result.stdout == ""
    # Names the file (or the option), and the field where there is one.
    source = str(args[-1]) if case.source == "last" else case.source
    if source is True:
        source = next(str(a) for a in args if str(a).startswith(str(tmp_path))) if any(
            str(a).startswith(str(tmp_path)) for a in args) else next(str(a) for a in args[1:] if "/" in str(a))
    assert source in line, (source, line)
    if case.field:
        assert case.field in line, (case.field, line)
    if not case.name.startswith("option-"):   # click repeats a bad option value whole
        assert len(line) < 400, line
    # Nothing written: no output, no partial file, no temporary.
    assert _files(tmp_path) == before
