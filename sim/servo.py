"""The servo definition the model and the HDL share: timing constants, the servo mapping, and per-servo
calibration in pulse-resolution steps, all as exact integers.

Servo ``s = 2 * leg + axis`` (axis 0 vertical, 1 horizontal) follows activation bit ``11 - s``. Its
position ``p`` is measured in model units (0.1 mm) from the end where its pulse is *shortest*:

* vertical: ``up - max_down`` if ``pulse_up > pulse_down``, else ``max_up - up``;
* horizontal: ``back`` if ``pulse_back > pulse_forward``, else ``max_back - back``.

The pulse resolution is one *step* of ``cycles_per_step`` clock cycles, ``step_us = cycles_per_step *
1e6 / clock_hz`` (1 us at 12 MHz with 12 cycles a step). Each calibrated end is quantised to the nearest
step (halves rounded up), ``low`` and ``high`` steps. With ``throw`` the servo's full travel in model
units and ``shift`` one fixed-point shift for the whole bank,

    scale = ceil(((high - low) << shift) / throw)
    q     = (low << shift) + p * scale                (what the hardware keeps, ``q_bits`` wide)
    width = q >> shift                                (the pulse width in steps)

``shift`` is the bit length of the longest throw, so ``2**shift > throw``: rounding the scale up then
overshoots by less than one step over the whole travel, and ``width(0) = low``, ``width(throw) = high``
exactly, monotonic in between, never beyond ``high``.

Moving toward the long-pulse end adds ``min(rate, throw) * scale`` to ``q`` and clamps at the far end;
moving toward the short-pulse end subtracts and clamps at ``low << shift``. Clamping commutes with the
positive scale, so ``q`` stays exactly ``(low << shift) + p * scale``: the hardware needs no multiplier,
and ``width`` can never leave ``[low, high]`` whatever activations it is given.
"""

from dataclasses import dataclass
from fractions import Fraction

from .activation import ACTIVATION_BITS, AXES, LEG_COUNT
from .robot import PULSE_LIMITS_US, Robot

__all__ = [
    "ACTIVATION_US",
    "CYCLES_PER_STEP",
    "FRAMES_PER_ACTIVATION",
    "FRAME_US",
    "SERVO_COUNT",
    "ServoCalibration",
    "ServoPlan",
    "activation_bit",
    "check_count",
    "servo_index",
    "servo_plan",
    "step_us",
]

#: One PWM frame (50 Hz servos).
FRAME_US = 20_000
#: One activation is held this long ...
ACTIVATION_US = 100_000
#: ... that is, for this many whole frames.
FRAMES_PER_ACTIVATION = ACTIVATION_US // FRAME_US
#: Two servos per leg.
SERVO_COUNT = 2 * LEG_COUNT
#: Clock cycles per pulse-resolution step by default: 1 us at 12 MHz; the PWM compares one servo a cycle.
CYCLES_PER_STEP = 12
#: Axis numbers within a leg, indices into :data:`sim.activation.AXES`.
VERTICAL, HORIZONTAL = AXES.index("vertical"), AXES.index("horizontal")


def servo_index(leg, axis):
    """The servo number of ``leg``'s ``axis`` (0 vertical, 1 horizontal)."""
    return 2 * leg + axis


def activation_bit(servo):
    """The activation bit servo ``servo`` follows: 1 moves it up (vertical) or back (horizontal)."""
    return ACTIVATION_BITS - 1 - servo


def check_count(name, value, minimum=1):
    """``TypeError`` unless ``value`` is an int (not a bool), ``ValueError`` unless it is ``>= minimum``;
    both messages end in the offending value. The one checker for the plan's counts and the HDL's."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise TypeError(f"{name} must be an integer, got {value!r}")
    if value < minimum:
        raise ValueError(f"{name} must be >= {minimum}, got {value!r}")


def _clock(clock_hz):
    """``clock_hz`` as an exact positive integer (an integral float such as 12e6 is accepted)."""
    if isinstance(clock_hz, bool) or not isinstance(clock_hz, int | float | Fraction):
        raise TypeError(f"clock_hz must be a number, got {clock_hz!r}")
    if clock_hz != int(clock_hz) or clock_hz <= 0:
        raise ValueError(f"clock_hz must be a positive whole number of hertz, got {clock_hz!r}")
    return int(clock_hz)


def step_us(clock_hz, cycles_per_step=CYCLES_PER_STEP):
    """The pulse resolution in microseconds, as an exact :class:`~fractions.Fraction`."""
    return Fraction(cycles_per_step * 1_000_000, _clock(clock_hz))


def _steps(us, step):
    """``us`` microseconds in whole steps, halves rounded up."""
    return int(Fraction(us) / step + Fraction(1, 2))


@dataclass(frozen=True)
class ServoCalibration:
    """One servo in hardware units. ``p`` is the position from the short-pulse end (model units)."""

    servo: int          #: servo number, ``2 * leg + axis``
    leg: int
    axis: int           #: 0 vertical, 1 horizontal
    throw: int          #: full travel in model units
    inverted: bool      #: True if the model's up/back direction shortens the pulse
    origin: int         #: model coordinate (``up`` or ``back``) at ``p = 0``
    low: int            #: pulse width in steps at ``p = 0``
    high: int           #: pulse width in steps at ``p = throw``
    rate_high: int      #: movement per activation toward the long-pulse end, at most ``throw``
    rate_low: int       #: movement per activation toward the short-pulse end, at most ``throw``
    start: int          #: ``p`` of the start posture
    scale: int          #: ``ceil(((high - low) << shift) / throw)``
    shift: int

    def position(self, value):
        """``p`` for a model coordinate ``value`` (``up`` for vertical servos, ``back`` for horizontal)."""
        return self.origin - value if self.inverted else value - self.origin

    def q(self, p):
        """The hardware's fixed-point state for position ``p``."""
        return (self.low << self.shift) + p * self.scale

    def width(self, p):
        """The pulse width in steps at position ``p``."""
        return self.q(p) >> self.shift

    def move(self, p, bit):
        """``p`` after one activation whose bit for this servo is ``bit`` (the model's rule, clamped)."""
        if bit ^ self.inverted:
            return min(p + self.rate_high, self.throw)
        return max(p - self.rate_low, 0)

    @property
    def max_width(self):
        """The longest pulse this servo can produce, in steps."""
        return self.width(self.throw)


@dataclass(frozen=True)
class ServoPlan:
    """Everything the servo bank needs, derived from one robot at one clock."""

    clock_hz: int
    cycles_per_step: int
    step_us: Fraction       #: pulse resolution
    frame_steps: int        #: steps per PWM frame, ``FRAME_US`` rounded to whole steps
    frames_per_activation: int
    shift: int
    q_bits: int             #: width of the hardware state ``q``
    servos: tuple           #: twelve :class:`ServoCalibration`, in servo order

    @property
    def width_bits(self):
        """Bits of a pulse width in steps."""
        return max(s.high for s in self.servos).bit_length()

    @property
    def max_width(self):
        """The longest pulse any servo can produce, in steps."""
        return max(s.max_width for s in self.servos)

    @property
    def frame_cycles(self):
        """Clock cycles per PWM frame."""
        return self.frame_steps * self.cycles_per_step

    @property
    def activation_cycles(self):
        """Clock cycles each activation is held."""
        return self.frame_cycles * self.frames_per_activation

    def widths(self, state):
        """The twelve pulse widths (steps) for a :class:`sim.model.LegsState`."""
        out = []
        for calibration in self.servos:
            coordinate = (state.up if calibration.axis == VERTICAL else state.back)[calibration.leg]
            out.append(calibration.width(calibration.position(coordinate)))
        return tuple(out)

    def width_us(self, steps):
        """A width in steps as microseconds (exact :class:`~fractions.Fraction`)."""
        return steps * self.step_us


def _calibration(leg_index, leg, axis, step, shift):
    if axis == VERTICAL:
        throw, start = leg.max_up - leg.max_down, leg.start_up
        positive_us, zero_us, zero_at, positive_at = leg.pulse_up, leg.pulse_down, leg.max_down, leg.max_up
        rate_positive, rate_negative = leg.rate_up, leg.rate_down
    else:
        throw, start = leg.max_back, leg.start_back
        positive_us, zero_us, zero_at, positive_at = leg.pulse_back, leg.pulse_forward, 0, leg.max_back
        rate_positive, rate_negative = leg.rate_back, leg.rate_forward
    inverted = positive_us < zero_us
    origin = positive_at if inverted else zero_at
    low, high = sorted((_steps(positive_us, step), _steps(zero_us, step)))
    rate_high, rate_low = (rate_negative, rate_positive) if inverted else (rate_positive, rate_negative)
    return ServoCalibration(
        servo=servo_index(leg_index, axis), leg=leg_index, axis=axis, throw=throw, inverted=inverted,
        origin=origin, low=low, high=high, rate_high=min(rate_high, throw), rate_low=min(rate_low, throw),
        start=origin - start if inverted else start - origin, scale=-(-((high - low) << shift) // throw),
        shift=shift)


def servo_plan(robot, clock_hz, cycles_per_step=CYCLES_PER_STEP, activation_us=ACTIVATION_US):
    """Derive the :class:`ServoPlan` of ``robot`` at ``clock_hz``, each activation held ``activation_us``
    (a whole number of frames). ``ValueError`` if the clock is too slow to resolve the shortest allowed
    pulse, ``PULSE_LIMITS_US[0]``, as at least one step."""
    if not isinstance(robot, Robot):
        raise TypeError(f"robot must be a sim.robot.Robot, got {robot!r}")
    check_count("cycles_per_step", cycles_per_step, SERVO_COUNT)
    check_count("activation_us", activation_us, FRAME_US)
    if activation_us % FRAME_US:
        raise ValueError(f"activation_us must be a multiple of the {FRAME_US} us frame, got {activation_us!r}")
    clock = _clock(clock_hz)
    step = step_us(clock, cycles_per_step)
    if step > PULSE_LIMITS_US[0]:
        slowest = Fraction(cycles_per_step * 1_000_000, PULSE_LIMITS_US[0])
        raise ValueError(f"clock_hz too slow: a {float(step):g} us step cannot resolve {PULSE_LIMITS_US[0]} us "
                         f"pulses, need >= {float(slowest):g} Hz, got {clock_hz!r}")
    throws = [t for leg in robot.legs for t in (leg.max_up - leg.max_down, leg.max_back)]
    shift = max(throws).bit_length()
    servos = tuple(_calibration(i, leg, axis, step, shift) for i, leg in enumerate(robot.legs)
                   for axis in (VERTICAL, HORIZONTAL))
    frame_steps = _steps(FRAME_US, step)
    # The update engine compares against thresholds up to one past the top of the range.
    q_bits = max((s.q(s.throw) + 1).bit_length() for s in servos)
    return ServoPlan(clock_hz=clock, cycles_per_step=cycles_per_step, step_us=step, frame_steps=frame_steps,
                     frames_per_activation=activation_us // FRAME_US, shift=shift, q_bits=q_bits, servos=servos)
