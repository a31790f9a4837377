"""Robot descriptions: one robot's measured leg capabilities, loaded from TOML and validated.

Units (integers throughout, so that the HDL can reproduce the model bit-exactly):

* lengths in **0.1 mm**; x points forward, y to the left, the origin under the body's centre;
* vertical positions are foot heights above the belly plane (negative: the foot reaches below it);
* horizontal positions are measured back from completely forward (0 = completely forward);
* rates in 0.1 mm per activation; servo pulse widths in microseconds.

See ``docs/robot-format.md`` for the file format.
"""

import dataclasses
import hashlib
import math
import tomllib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from .activation import LEFT_LEGS, LEG_COUNT
from .errors import InputError, shown
from .files import read_bytes

__all__ = ["DEFAULT_ROBOT_NAME", "FORMAT_VERSION", "MODEL_PROFILES", "Leg", "Physics", "Robot", "default_robot",
           "load_robot", "parse_robot"]

FORMAT_VERSION = 1
DEFAULT_ROBOT_NAME = "servobot.toml"

#: Servo pulse widths outside this range are refused outright, whatever the calibration says.
PULSE_LIMITS_US = (200, 3000)
#: Every length or position lies within +-10 m (0.1 mm units): far beyond any hexapod, and small enough that
#: the model's sums and products of them stay well inside 64-bit integers.
LENGTH_LIMIT = 100_000
#: The largest ``activations_*`` count (a full throw taking 1000 s).
ACTIVATIONS_LIMIT = 10_000
#: Integer fields' ranges (inclusive), checked as each is read, as docs/robot-format.md lists them. Rates,
#: activation counts and pulse widths are checked with the leg they resolve for (see :meth:`_Checker.leg`).
INT_RANGES = {
    "com": (-LENGTH_LIMIT, LENGTH_LIMIT), "foot": (-LENGTH_LIMIT, LENGTH_LIMIT),
    "contact_tolerance": (0, LENGTH_LIMIT), "balance_margin": (0, LENGTH_LIMIT),
    "balance_penalty": (0, LENGTH_LIMIT), "asymmetry_weight": (0, 1000),
    "max_up": (-LENGTH_LIMIT, LENGTH_LIMIT), "max_down": (-LENGTH_LIMIT, LENGTH_LIMIT),
    "start_up": (-LENGTH_LIMIT, LENGTH_LIMIT), "max_back": (-LENGTH_LIMIT, LENGTH_LIMIT),
    "start_back": (-LENGTH_LIMIT, LENGTH_LIMIT), "tipped_percent": (0, 100),
}

_RATE_DIRECTIONS = ("up", "down", "back", "forward")
_LEG_INT_FIELDS = ("max_up", "max_down", "max_back", "start_up", "start_back",
                   "pulse_up", "pulse_down", "pulse_back", "pulse_forward")
_RATE_FIELDS = tuple(f"rate_{d}" for d in _RATE_DIRECTIONS)
_ACTIVATION_FIELDS = tuple(f"activations_{d}" for d in _RATE_DIRECTIONS)
_DEFAULTS_KEYS = frozenset(_LEG_INT_FIELDS + _RATE_FIELDS + _ACTIVATION_FIELDS)
_LEG_KEYS = _DEFAULTS_KEYS | {"foot", "note"}
_BODY_KEYS = frozenset({"com", "contact_tolerance", "balance_margin", "balance_penalty", "asymmetry_weight"})
_TOP_KEYS = frozenset({"format", "name", "description", "body", "defaults", "legs", "model", "physics",
                       "servo_controller"})
_MODEL_KEYS = frozenset({"profile", "tipped_percent"})
_SERVO_CONTROLLER_KEYS = frozenset({"channels"})
#: A servo controller's highest channel number plus one (the SSC-32's 32; docs/robot-format.md).
CONTROLLER_CHANNELS = 32
#: The model profiles (docs/model.md): the paper's Figure 3 as written, and gaitkit's planar model (default).
MODEL_PROFILES = ("paper", "gaitkit")


@dataclass(frozen=True)
class Leg:
    """One leg's resolved capabilities (Figure 2 of the paper), all integers."""

    foot_x: int         #: foot x when the leg is completely forward
    foot_y: int         #: foot y (constant: the leg swings along x)
    max_up: int         #: foot height when completely up
    max_down: int       #: foot height when completely down (below ``max_up``)
    max_back: int       #: horizontal position when completely back
    start_up: int       #: starting vertical position
    start_back: int     #: starting horizontal position
    rate_up: int        #: vertical movement per activation, upward
    rate_down: int
    rate_back: int      #: horizontal movement per activation, backward
    rate_forward: int
    pulse_up: int       #: vertical servo pulse width (us) at ``max_up``
    pulse_down: int     #: ... at ``max_down``
    pulse_back: int     #: horizontal servo pulse width (us) at ``max_back``
    pulse_forward: int  #: ... at 0 (completely forward)

    @property
    def vertical_throw(self):
        return self.max_up - self.max_down


@dataclass(frozen=True)
class Physics:
    """Physical parameters of the MuJoCo stand-in (``sim.physics``); the leg-state model ignores them.

    Unlike the rest of the file these are real numbers, in the unit their name ends with (SI otherwise).
    The defaults describe a plausible ServoBot: a 0.84 kg hexapod with hobby servos on rubber feet.
    """

    timestep_ms: float = 2.0        #: integration step; must divide the 100 ms activation
    settle_ms: float = 500.0        #: the robot stands still this long before the first activation
    body_mass_g: float = 600.0      #: body with its twelve servos and electronics
    leg_mass_g: float = 40.0        #: each leg's moving parts, half swing link and half lift link
    body_height_mm: float = 30.0    #: the body box's height above the belly plane
    leg_reach_mm: float = 60.0      #: hip axis to foot, horizontally (the swing servo's lever)
    foot_radius_mm: float = 5.0     #: feet are spheres
    friction: float = 1.0           #: sliding friction of feet and belly on the floor
    lift_stiffness: float = 5000.0  #: lift servo's position gain, N/m
    lift_force: float = 20.0        #: lift servo's force limit, N
    lift_damping: float = 75.0      #: lift servo's velocity gain, N s/m
    swing_stiffness: float = 20.0   #: swing servo's position gain, N m/rad
    swing_torque: float = 0.4       #: swing servo's torque limit, N m (a 4 kg cm hobby servo)
    swing_damping: float = 0.3      #: swing servo's velocity gain, N m s/rad
    lift_armature: float = 0.5      #: lift servo's gearbox inertia reflected to the foot, kg
    swing_armature: float = 0.001   #: swing servo's gearbox inertia reflected to the hip, kg m^2
    #: Servo motors' no-load speed over the calibrated rate; 0 turns the torque-speed curve off. Above 1: the
    #: force limit falls linearly to zero at that speed (back-EMF), as a DC motor's does.
    motor_speed_factor: float = 2.0


#: [physics] keys: (minimum, minimum exclusive?, maximum) bounds; every value must also be finite.
_PHYSICS_BOUNDS = {
    "timestep_ms": (0.0, True, 10.0), "settle_ms": (0.0, False, 60_000.0), "body_mass_g": (0.0, True, 1e5),
    "leg_mass_g": (0.0, True, 1e5), "body_height_mm": (0.0, True, 1e4), "leg_reach_mm": (0.0, True, 1e4),
    "foot_radius_mm": (0.0, True, 1e4), "friction": (0.0, True, 100.0), "lift_stiffness": (0.0, True, 1e7),
    "lift_force": (0.0, True, 1e5), "lift_damping": (0.0, False, 1e5), "swing_stiffness": (0.0, True, 1e5),
    "swing_torque": (0.0, True, 1e4), "swing_damping": (0.0, False, 1e4), "lift_armature": (0.0, False, 1e3),
    "swing_armature": (0.0, False, 1e3), "motor_speed_factor": (0.0, False, 100.0),
}
#: One activation lasts this long (the paper's 100 ms); the physics timestep must divide it.
ACTIVATION_MS = 100


@dataclass(frozen=True)
class Robot:
    """A whole robot: body constants and six legs, with where it came from."""

    name: str
    com_x: int                  #: centre of mass, x
    com_y: int                  #: centre of mass, y
    contact_tolerance: int      #: feet this close to the lowest foot also bear load
    balance_margin: int         #: the CoM must lie this far inside the support polygon
    balance_penalty: int        #: forward movement lost per out-of-balance activation
    asymmetry_weight: int       #: multiplier of the per-side thrust difference taken off
    legs: tuple                 #: six :class:`Leg`
    source: str = "<robot>"     #: file it was loaded from
    digest: str = ""            #: sha256 of that file's bytes (or of the canonical dict)
    physics: Physics = Physics()  #: the ``[physics]`` table, for the MuJoCo stand-in
    profile: str = "gaitkit"    #: the model's rules, one of :data:`MODEL_PROFILES` (``[model] profile``)
    tipped_percent: int = 50    #: how much of its feet's motion a body out of balance makes (``[model]``)
    #: servo ``s`` (``2 * leg + axis``) -> its channel on a hobby servo controller (``[servo_controller]``)
    channels: tuple = tuple(range(2 * LEG_COUNT))

    def with_profile(self, profile):
        """A copy whose model follows ``profile`` (one of :data:`MODEL_PROFILES`); ``None`` keeps this one."""
        if profile is None or profile == self.profile:
            return self
        if profile not in MODEL_PROFILES:
            raise ValueError(f"model profile must be one of {', '.join(MODEL_PROFILES)}, got {profile!r}")
        return dataclasses.replace(self, profile=profile)

    def with_leg(self, index, **changes):
        """A copy with leg ``index``'s fields changed (for experiments and tests)."""
        legs = list(self.legs)
        legs[index] = dataclasses.replace(legs[index], **changes)
        return dataclasses.replace(self, legs=tuple(legs), digest="")


def default_robot():
    """The bundled nominal ServoBot (``robots/servobot.toml``)."""
    ref = resources.files("gaitkit.robots").joinpath(DEFAULT_ROBOT_NAME)
    return _parse_bytes(ref.read_bytes(), f"robots/{DEFAULT_ROBOT_NAME}")


def load_robot(path):
    """Load and validate a robot TOML file; :class:`InputError` names the file and field."""
    path = Path(path)
    return _parse_bytes(read_bytes(path, "robot file"), str(path))


def _parse_bytes(raw, source):
    try:
        data = tomllib.loads(raw.decode("utf-8"))
    except UnicodeDecodeError:
        raise InputError(source, None, "not UTF-8 text") from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(source, None, f"not valid TOML: {exc}") from None
    except RecursionError:
        raise InputError(source, None, "not valid TOML: nested too deeply") from None
    except ValueError as exc:   # an integer of more than sys.get_int_max_str_digits() digits
        raise InputError(source, None, f"not valid TOML: {str(exc).split(';')[0]}") from None
    robot = parse_robot(data, source)
    return dataclasses.replace(robot, digest=hashlib.sha256(raw).hexdigest())


def parse_robot(data, source="<robot>"):
    """Validate a robot description already read into a dict (the TOML's structure)."""
    check = _Checker(source)
    check.keys(data, _TOP_KEYS, "")
    fmt = check.integer(data, "format", "", required=True)
    if fmt != FORMAT_VERSION:
        raise InputError(source, "format", f"unsupported format version, expected {FORMAT_VERSION}, got {shown(fmt)}")
    name = data.get("name", Path(str(source)).stem)
    if not isinstance(name, str) or not name:
        raise InputError(source, "name", f"must be a non-empty string, got {name!r}")
    if "description" in data and not isinstance(data["description"], str):
        raise InputError(source, "description", "must be a string")

    body = check.table(data, "body", "")
    check.keys(body, _BODY_KEYS, "body.")
    com_x, com_y = check.point(body, "com", "body.")
    tolerance = check.integer(body, "contact_tolerance", "body.")
    margin = check.integer(body, "balance_margin", "body.")
    penalty = check.integer(body, "balance_penalty", "body.")
    weight = check.integer(body, "asymmetry_weight", "body.")

    defaults = check.table(data, "defaults", "", required=False)
    check.keys(defaults, _DEFAULTS_KEYS, "defaults.")
    check.exclusive_rates(defaults, "defaults.")

    legs_data = data.get("legs")
    if not isinstance(legs_data, list) or not all(isinstance(leg, dict) for leg in legs_data):
        raise InputError(source, "legs", "must be an array of tables ([[legs]])")
    if len(legs_data) != LEG_COUNT:
        raise InputError(source, "legs", f"a hexapod needs exactly {LEG_COUNT} legs, got {len(legs_data)}")
    legs = tuple(check.leg(index, leg, defaults) for index, leg in enumerate(legs_data))
    physics = check.physics(check.table(data, "physics", "", required=False))
    model = check.table(data, "model", "", required=False)
    check.keys(model, _MODEL_KEYS, "model.")
    profile = model.get("profile", "gaitkit")
    if profile not in MODEL_PROFILES:
        raise InputError(source, "model.profile", f"must be one of {', '.join(MODEL_PROFILES)}, got {shown(profile)}")
    tipped = check.integer(model, "tipped_percent", "model.", required=False, default=50)
    controller = check.table(data, "servo_controller", "", required=False)
    check.keys(controller, _SERVO_CONTROLLER_KEYS, "servo_controller.")
    channels = check.channels(controller)
    half_throw = max(leg.max_back for leg in legs) / 2
    if physics.leg_reach_mm * 10 <= half_throw:
        raise InputError(source, "physics.leg_reach_mm",
                         f"must exceed half the largest max_back ({half_throw / 10:g} mm), got {physics.leg_reach_mm}")
    return Robot(name=name, com_x=com_x, com_y=com_y, contact_tolerance=tolerance, balance_margin=margin,
                 balance_penalty=penalty, asymmetry_weight=weight, legs=legs, source=str(source),
                 digest=hashlib.sha256(repr(sorted(data.items())).encode()).hexdigest(), physics=physics,
                 profile=profile, tipped_percent=tipped, channels=channels)


class _Checker:
    """Field-by-field validation that names the file and the field in every error."""

    def __init__(self, source):
        self.source = source

    def fail(self, field, problem):
        raise InputError(self.source, field, problem)

    def keys(self, table, allowed, prefix):
        for key in table:
            if key not in allowed:
                self.fail(f"{prefix}{key}", "unknown key")

    def table(self, data, key, prefix, required=True):
        if key not in data:
            if required:
                self.fail(f"{prefix}{key}", "missing table")
            return {}
        if not isinstance(data[key], dict):
            self.fail(f"{prefix}{key}", "must be a table")
        return data[key]

    def integer(self, table, key, prefix, required=True, default=None):
        """An integer field, within its range of :data:`INT_RANGES` when it has one."""
        if key not in table:
            if required and default is None:
                self.fail(f"{prefix}{key}", "missing field")
            return default
        value = table[key]
        if isinstance(value, bool) or not isinstance(value, int):
            self.fail(f"{prefix}{key}", f"must be an integer, got {type(value).__name__} {shown(value)}")
        self.in_range(f"{prefix}{key}", key, value)
        return value

    def in_range(self, field, key, value):
        if key in INT_RANGES:
            low, high = INT_RANGES[key]
            if not low <= value <= high:
                self.fail(field, f"must lie in [{low}, {high}], got {shown(value)}")

    def point(self, table, key, prefix):
        if key not in table:
            self.fail(f"{prefix}{key}", "missing field")
        value = table[key]
        if (not isinstance(value, list) or len(value) != 2
                or any(isinstance(v, bool) or not isinstance(v, int) for v in value)):
            self.fail(f"{prefix}{key}", f"must be [x, y] integers, got {shown(value)}")
        for index, coordinate in enumerate(value):
            self.in_range(f"{prefix}{key}[{index}]", key, coordinate)
        return value[0], value[1]

    def channels(self, table):
        """``[servo_controller] channels``: twelve distinct channel numbers, servo by servo (default 0..11)."""
        field = "servo_controller.channels"
        if "channels" not in table:
            return tuple(range(2 * LEG_COUNT))
        value = table["channels"]
        if (not isinstance(value, list) or len(value) != 2 * LEG_COUNT
                or any(isinstance(v, bool) or not isinstance(v, int) for v in value)):
            self.fail(field, f"must be a list of {2 * LEG_COUNT} integers (one per servo), got {shown(value)}")
        for index, channel in enumerate(value):
            if not 0 <= channel < CONTROLLER_CHANNELS:
                self.fail(f"{field}[{index}]", f"must lie in [0, {CONTROLLER_CHANNELS - 1}], got {shown(channel)}")
            if value.index(channel) != index:
                self.fail(f"{field}[{index}]", f"channel {channel} is already servo {value.index(channel)}'s")
        return tuple(value)

    def physics(self, table):
        self.keys(table, _PHYSICS_BOUNDS, "physics.")
        values = {}
        for key, value in table.items():
            field = f"physics.{key}"
            if isinstance(value, bool) or not isinstance(value, int | float):
                self.fail(field, f"must be a number, got {type(value).__name__} {shown(value)}")
            if isinstance(value, float) and not math.isfinite(value):
                self.fail(field, f"must be finite, got {value}")
            minimum, exclusive, maximum = _PHYSICS_BOUNDS[key]
            if value < minimum or (exclusive and value == minimum):
                self.fail(field, f"must be {'>' if exclusive else '>='} {minimum:g}, got {shown(value)}")
            if value > maximum:
                self.fail(field, f"must be <= {maximum:g}, got {shown(value)}")
            values[key] = float(value)
        physics = Physics(**values)
        steps = ACTIVATION_MS / physics.timestep_ms
        if abs(steps - round(steps)) > 1e-9:
            self.fail("physics.timestep_ms",
                      f"must divide the {ACTIVATION_MS} ms activation, got {physics.timestep_ms}")
        if physics.timestep_ms > 10:
            self.fail("physics.timestep_ms", f"must be <= 10 ms, got {physics.timestep_ms}")
        if 0 < physics.motor_speed_factor <= 1:
            self.fail("physics.motor_speed_factor",
                      f"must be 0 (off) or > 1 (servos reach their rate), got {physics.motor_speed_factor}")
        return physics

    def exclusive_rates(self, table, prefix):
        for direction in _RATE_DIRECTIONS:
            if f"rate_{direction}" in table and f"activations_{direction}" in table:
                self.fail(f"{prefix}rate_{direction}", f"give rate_{direction} or activations_{direction}, not both")

    def leg(self, index, table, defaults):
        prefix = f"legs[{index}]."
        self.keys(table, _LEG_KEYS, prefix)
        self.exclusive_rates(table, prefix)
        if "note" in table and not isinstance(table["note"], str):
            self.fail(f"{prefix}note", "must be a string")
        foot_x, foot_y = self.point(table, "foot", prefix)
        side_ok = foot_y > 0 if index in LEFT_LEGS else foot_y < 0
        if not side_ok:
            side = "left (y > 0)" if index in LEFT_LEGS else "right (y < 0)"
            self.fail(f"{prefix}foot", f"leg {index} is a {side} leg, got y = {foot_y}")

        def field(key):
            if key in table:
                return self.integer(table, key, prefix)
            if key in defaults:
                return self.integer(defaults, key, "defaults.")
            return self.fail(f"{prefix}{key}", "missing field (not in the leg nor in [defaults])")

        values = {key: field(key) for key in _LEG_INT_FIELDS}
        if values["max_up"] <= values["max_down"]:
            self.fail(f"{prefix}max_up", f"must be above max_down ({values['max_down']}), got {values['max_up']}")
        if values["max_back"] <= 0:
            self.fail(f"{prefix}max_back", f"must be > 0, got {values['max_back']}")
        if not values["max_down"] <= values["start_up"] <= values["max_up"]:
            self.fail(f"{prefix}start_up", f"must lie in [max_down, max_up], got {values['start_up']}")
        if not 0 <= values["start_back"] <= values["max_back"]:
            self.fail(f"{prefix}start_back", f"must lie in [0, max_back], got {values['start_back']}")
        for key in ("pulse_up", "pulse_down", "pulse_back", "pulse_forward"):
            low, high = PULSE_LIMITS_US
            if not low <= values[key] <= high:
                self.fail(f"{prefix}{key}", f"must lie in [{low}, {high}] us, got {shown(values[key])}")
        if values["pulse_up"] == values["pulse_down"]:
            self.fail(f"{prefix}pulse_up", "must differ from pulse_down (the servo would not move)")
        if values["pulse_back"] == values["pulse_forward"]:
            self.fail(f"{prefix}pulse_back", "must differ from pulse_forward (the servo would not move)")

        throws = {"up": values["max_up"] - values["max_down"], "down": values["max_up"] - values["max_down"],
                  "back": values["max_back"], "forward": values["max_back"]}
        for direction in _RATE_DIRECTIONS:
            values[f"rate_{direction}"] = self.rate(table, defaults, prefix, direction, throws[direction])
        return Leg(foot_x=foot_x, foot_y=foot_y, **values)

    def rate(self, table, defaults, prefix, direction, throw):
        # The leg's own entry wins over [defaults]; within one table, rate and activations exclude each other.
        for source_table, source_prefix in ((table, prefix), (defaults, "defaults.")):
            if f"rate_{direction}" in source_table:
                key = f"rate_{direction}"
                rate = self.integer(source_table, key, source_prefix)
                if rate <= 0:
                    self.fail(f"{source_prefix}{key}", f"must be > 0, got {shown(rate)}")
                if rate > LENGTH_LIMIT:
                    self.fail(f"{source_prefix}{key}", f"must be <= {LENGTH_LIMIT}, got {shown(rate)}")
                return rate
            if f"activations_{direction}" in source_table:
                key = f"activations_{direction}"
                count = self.integer(source_table, key, source_prefix)
                if count <= 0:
                    self.fail(f"{source_prefix}{key}", f"must be > 0, got {shown(count)}")
                if count > ACTIVATIONS_LIMIT:
                    self.fail(f"{source_prefix}{key}", f"must be <= {ACTIVATIONS_LIMIT}, got {shown(count)}")
                # The paper's rate: maximum throw over the minimum activations to reach it. Rounded up so
                # that the throw is still reached in that many activations, as it was when measured.
                return math.ceil(throw / count)
        return self.fail(f"{prefix}rate_{direction}", f"missing field (rate_{direction} or activations_{direction})")
