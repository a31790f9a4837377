"""A sweep's spec (TOML): the grid of evolve runs it names, checked field by field.

::

    robots = ["bundled", "robots/long-legs.toml"]   # robot files, relative to the spec; "bundled": the ServoBot
    profiles = ["gaitkit", "paper"]                 # model profiles (optional: each robot's own [model] profile)
    seeds = [{ start = 0, count = 10 }, 42]         # integers and ranges
    checkpoint_every = 100                          # as gaitkit evolve --checkpoint-every

    [cga]                   # settings every run shares: any field of gaitkit.cga.config.Config
    generations = 500

    [settings.default]      # one named CGA setting per table, over [cga] (an empty table: [cga] alone)
    [settings.universal]
    selection = "universal"

    [measure]
    physics = false         # also play each best gait in physics (the model distance and both tripod
                            # verdicts are always measured)

The grid is robots x profiles x settings x seeds, one evolve run per point, named
``ROBOT-PROFILE-SETTING-sSEED`` (ROBOT the file's stem). A malformed spec is one :class:`InputError` naming the
spec file and the field; a robot file that cannot be read is not: it fails only its own grid points
(:attr:`Point.error`), so the rest of the sweep still runs.
"""

import hashlib
import re
import tomllib
from dataclasses import dataclass, fields
from pathlib import Path

from gaitkit.sim.errors import InputError, shown
from gaitkit.sim.files import read_bytes
from gaitkit.sim.robot import MODEL_PROFILES, default_robot, load_robot

from .config import MAX_SEED, Config, ConfigError

__all__ = ["BUNDLED", "MAX_POINTS", "Point", "Spec", "load_spec", "parse_spec"]

BUNDLED = "bundled"
#: A sweep of more runs than this is several sweeps (each run is a directory; sweep.json lists them all).
MAX_POINTS = 100_000
_KEYS = {"robots", "profiles", "seeds", "checkpoint_every", "cga", "settings", "measure"}
_MEASURES = {"physics"}
_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.-]{0,63}")
_CONFIG_FIELDS = {f.name for f in fields(Config)}


@dataclass(frozen=True)
class Point:
    """One grid point: one evolve run."""

    name: str               #: its directory under DIR/runs/
    robot_entry: str        #: as the spec names it
    profile: str | None     #: the model profile asked for (None: the robot's own)
    setting: str
    seed: int
    config: Config
    robot: object = None    #: the :class:`sim.robot.Robot` with its profile applied, or None with ``error``
    error: str = None       #: the one-line error that keeps this point from running

    def evolve_command(self):
        """The ``gaitkit evolve`` line that writes this run's directory alone."""
        words = ["gaitkit", "evolve"]
        if self.robot_entry != BUNDLED:
            words += ["--robot", self.robot.source if self.robot is not None else self.robot_entry]
        if self.profile is not None:
            words += ["--model", self.profile]
        words += ["--seed", str(self.seed)]
        default = Config()
        for name in ("population", "generations", "restart_after"):
            if getattr(self.config, name) != getattr(default, name):
                words += [f"--{name.replace('_', '-')}", str(getattr(self.config, name))]
        if self.config.snapshots != Config(generations=self.config.generations).snapshots:
            words += ["--snapshots", ",".join(map(str, self.config.snapshots))]
        if self.config.straight:
            words += ["--straight"]
        others = [f.name for f in fields(Config) if f.name not in ("population", "generations", "snapshots",
                                                                    "restart_after", "straight")
                  and getattr(self.config, f.name) != getattr(default, f.name)]
        if others:      # no evolve option sets these: the library (gaitkit.cga.rundir) does
            words += ["# and Config(" + ", ".join(f"{n}={getattr(self.config, n)!r}" for n in others) + ")"]
        return " ".join(words)


@dataclass(frozen=True)
class Spec:
    """A parsed spec and its grid."""

    path: Path
    sha256: str                 #: of the spec file's bytes
    points: tuple               #: :class:`Point`, in grid order
    checkpoint_every: int
    physics: bool
    document: dict              #: the spec as read (for sweep.json)

    @property
    def robots(self):
        """Each robot the grid uses once, by entry: (entry, identity dict or None, error or None)."""
        seen = {}
        for point in self.points:
            if point.robot_entry not in seen:
                robot = point.robot
                identity = None if robot is None else {"name": robot.name, "source": robot.source,
                                                       "sha256": robot.digest}
                seen[point.robot_entry] = (point.robot_entry, identity, point.error if robot is None else None)
        return list(seen.values())


def load_spec(path):
    """The :class:`Spec` in the TOML file ``path``."""
    path = Path(path)
    raw = read_bytes(path, "sweep spec")
    try:
        data = tomllib.loads(raw.decode("utf-8"))
    except UnicodeDecodeError:
        raise InputError(path, None, "not UTF-8 text") from None
    except (tomllib.TOMLDecodeError, ValueError, RecursionError) as exc:
        raise InputError(path, None, f"not valid TOML: {str(exc).split(';')[0]}") from None
    return parse_spec(data, path, hashlib.sha256(raw).hexdigest())


def _int(value, field, source, low, high):
    if isinstance(value, bool) or not isinstance(value, int):
        raise InputError(source, field, f"must be an integer, got {shown(value)}")
    if not low <= value <= high:
        raise InputError(source, field, f"must lie in {low}..{high}, got {shown(value)}")
    return value


def _list(data, key, source, required=True):
    value = data.get(key)
    if value is None and not required:
        return None
    if not isinstance(value, list) or not value:
        raise InputError(source, key, f"must be a non-empty list, got {shown(value)}")
    return value


def _seeds(data, source):
    seeds = []
    for index, entry in enumerate(_list(data, "seeds", source)):
        field = f"seeds[{index}]"
        if isinstance(entry, dict):
            unknown = sorted(set(entry) - {"start", "count"})
            if unknown or set(entry) != {"start", "count"}:
                raise InputError(source, field, "a range is a table { start = S, count = N }, got "
                                                f"{shown(sorted(entry))}")
            start = _int(entry["start"], f"{field}.start", source, 0, MAX_SEED)
            count = _int(entry["count"], f"{field}.count", source, 1, MAX_POINTS)
            if start + count - 1 > MAX_SEED:
                raise InputError(source, field, f"the range ends beyond {MAX_SEED}")
            seeds += range(start, start + count)
        else:
            seeds.append(_int(entry, field, source, 0, MAX_SEED))
    if len(set(seeds)) != len(seeds):
        repeated = next(s for s in seeds if seeds.count(s) > 1)
        raise InputError(source, "seeds", f"seed {repeated} is given twice")
    return seeds


def _config(base, overrides, field, source):
    """A Config of ``base`` with ``overrides``; an error names the spec's field."""
    for key, table in ((field, overrides), ("cga", base)):
        unknown = sorted(set(table) - _CONFIG_FIELDS)
        if unknown:
            raise InputError(source, f"{key}.{unknown[0]}", "not a CGA setting (a field of "
                                                            "gaitkit.cga.config.Config)")
    merged = {**base, **overrides}
    if "snapshots" in merged and isinstance(merged["snapshots"], list):
        merged["snapshots"] = tuple(merged["snapshots"])
    try:
        return Config(**merged)
    except ConfigError as exc:
        where = field if exc.field in overrides else "cga"
        raise InputError(source, f"{where}.{exc.field}", exc.problem) from None
    except TypeError as exc:
        raise InputError(source, field, str(exc)) from None


def _robot(entry, spec_dir):
    """(robot, error line): the robot an entry names, or why it cannot be read."""
    if entry == BUNDLED:
        return default_robot(), None
    try:
        return load_robot(spec_dir / entry), None
    except InputError as exc:
        return None, exc.line()


def parse_spec(data, source="<spec>", sha256=""):
    """The :class:`Spec` of a parsed TOML document; robot paths are relative to ``source``'s folder."""
    source = Path(source)
    unknown = sorted(set(data) - _KEYS)
    if unknown:
        raise InputError(source, unknown[0], f"unknown key (expected {', '.join(sorted(_KEYS))})")
    entries = _list(data, "robots", source)
    for index, entry in enumerate(entries):
        if not isinstance(entry, str) or not entry:
            raise InputError(source, f"robots[{index}]", f"must be a file name or {BUNDLED!r}, got {shown(entry)}")
    if len(set(entries)) != len(entries):
        raise InputError(source, "robots", "a robot is named twice")
    stems = [BUNDLED if e == BUNDLED else Path(e).stem for e in entries]
    for index, stem in enumerate(stems):
        if not _NAME.fullmatch(stem):
            raise InputError(source, f"robots[{index}]", f"the file name {stem!r} cannot name a run directory "
                                                         "(letters, digits, _ . - only)")
        if stems.count(stem) > 1:
            raise InputError(source, f"robots[{index}]", f"two robot files are named {stem!r}: run names "
                                                         "would collide; rename one")
    profiles = _list(data, "profiles", source, required=False)
    if profiles is not None:
        for index, profile in enumerate(profiles):
            if profile not in MODEL_PROFILES:
                raise InputError(source, f"profiles[{index}]",
                                 f"must be one of {', '.join(MODEL_PROFILES)}, got {shown(profile)}")
        if len(set(profiles)) != len(profiles):
            raise InputError(source, "profiles", "a profile is named twice")
    seeds = _seeds(data, source)
    checkpoint_every = _int(data.get("checkpoint_every", 100), "checkpoint_every", source, 1, 10_000_000)
    base = data.get("cga", {})
    if not isinstance(base, dict):
        raise InputError(source, "cga", f"must be a table of CGA settings, got {shown(base)}")
    settings = data.get("settings", {"default": {}})
    if not isinstance(settings, dict) or not settings:
        raise InputError(source, "settings", f"must be a table of named settings, got {shown(settings)}")
    configs = {}
    for name, overrides in settings.items():
        if not _NAME.fullmatch(name):
            raise InputError(source, f"settings.{name}", "a setting's name must be letters, digits, _ . - only")
        if not isinstance(overrides, dict):
            raise InputError(source, f"settings.{name}", f"must be a table of CGA settings, got {shown(overrides)}")
        configs[name] = _config(base, overrides, f"settings.{name}", source)
    measure = data.get("measure", {})
    if not isinstance(measure, dict) or set(measure) - _MEASURES:
        raise InputError(source, "measure", f"must be a table with the key {', '.join(sorted(_MEASURES))}")
    physics = measure.get("physics", False)
    if not isinstance(physics, bool):
        raise InputError(source, "measure.physics", f"must be true or false, got {shown(physics)}")

    count = len(entries) * len(profiles or [None]) * len(configs) * len(seeds)
    if count > MAX_POINTS:
        raise InputError(source, None, f"the grid has {count} runs, more than {MAX_POINTS}: split it")
    points = []
    for entry, stem in zip(entries, stems, strict=True):
        robot, error = _robot(entry, source.parent)
        for profile in profiles or [None]:
            shaped = None if robot is None else robot.with_profile(profile)
            for setting, config in configs.items():
                for seed in seeds:
                    name = f"{stem}-{profile or (shaped.profile if shaped else 'own')}-{setting}-s{seed}"
                    points.append(Point(name, entry, profile, setting, seed, config, shaped, error))
    return Spec(source, sha256, tuple(points), checkpoint_every, physics, data)
