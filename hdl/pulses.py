"""What a simulation of the controller measured, and the one comparison with the golden trace.

Both simulators measure a :class:`Pulses`: :func:`hdl.harness.simulate_controller` (``amaranth.sim``, at
a scaled clock) and :meth:`hdl.cxxrtl.CxxrtlSimulator.run` (CXXRTL, at the real clock). Cycle ``c`` is the
state after ``c`` clock edges since reset was released (or since measuring began): a pulse rises in the
first cycle its bit is high, and its width is the number of cycles until the bit is low again.

Frame ``k``'s pulse of servo ``s`` is the ``k``-th complete pulse on ``pwm[s]``. :func:`compare` requires
one pulse per frame and servo, the first one in the first frame period (at the controller's documented
cycle, given a :class:`FrameTiming` with ``first_rise``) and the others exactly one frame period apart;
each width must equal the golden width times the cycles per step; and where the design reports the
activation it holds, frame ``k`` must hold activation ``k // frames_per_activation`` of the player. The
first difference (earliest frame; within it the held activation, then the lowest servo) raises
:class:`sim.errors.MismatchError`, whichever simulator measured, in one format (one line each)::

    frame 37 (t = 740.0 ms, during activation 7), servo 3 (leg 1 L1, horizontal): HDL pulse 1500 us (18000
    cycles), model 1600 us (19200 cycles)
    frame 5 (t = 100.0 ms, during activation 1): HDL holds activation 0x001, the compiler's player says 0x007
"""

from dataclasses import dataclass
from fractions import Fraction

import numpy as np
from gaitkit.sim.activation import AXES, LEG_LABELS
from gaitkit.sim.errors import MismatchError
from gaitkit.sim.servo import SERVO_COUNT, ServoPlan

__all__ = ["FrameTiming", "Pulses", "Verification", "compare", "servo_name"]


def _frozen_array(values):
    array = np.array(values, dtype=np.int64)
    array.flags.writeable = False
    return array


@dataclass(frozen=True)
class Pulses:
    """Every complete pulse on each bit of ``pwm``, as one simulation measured it."""

    cycles: int                 #: cycles simulated (after reset, or since measuring began)
    rises: tuple                #: per servo, a read-only int64 array: the cycle each pulse rose in
    widths: tuple               #: per servo, a read-only int64 array: each pulse's width in cycles
    held: tuple = ()            #: the ``activation`` output at each falling edge of ``pwm[0]``, if the design has one
    seconds: float = 0.0        #: wall time of the simulation
    cpu_seconds: float = 0.0    #: its CPU time (what an idle machine's wall time would be)
    simulated_cycles: int | None = None  #: cycles really simulated (None: all ``cycles``); the rest proven
    repeat: tuple | None = None  #: ``(i, j)``: the state at frame ``j``'s start was frame ``i``'s (see hdl.cxxrtl)

    def __post_init__(self):
        if self.simulated_cycles is None:
            object.__setattr__(self, "simulated_cycles", self.cycles)
        rises = tuple(_frozen_array(r) for r in self.rises)
        widths = tuple(_frozen_array(w) for w in self.widths)
        if [len(r) for r in rises] != [len(w) for w in widths]:
            raise ValueError(f"rises and widths must pair up per servo, got {self.rises!r} and {self.widths!r}")
        object.__setattr__(self, "rises", rises)
        object.__setattr__(self, "widths", widths)
        object.__setattr__(self, "held", tuple(int(a) for a in self.held))

    @property
    def cycles_per_second(self):
        """Simulated cycles per second of wall time."""
        return self.simulated_cycles / self.seconds if self.seconds else float("inf")


@dataclass(frozen=True)
class FrameTiming:
    """When the pulses must come: ``plan``'s frames (:mod:`sim.servo` owns the units) and, if fixed, the cycle
    each servo's frame-0 pulse rises in (``first_rise``, one per servo)."""

    plan: ServoPlan
    first_rise: tuple | None = None

    def __post_init__(self):
        if not isinstance(self.plan, ServoPlan):
            raise TypeError(f"plan must be a sim.servo.ServoPlan, got {self.plan!r}")
        if self.first_rise is not None and not (
                isinstance(self.first_rise, tuple) and len(self.first_rise) == SERVO_COUNT
                and all(isinstance(c, int) and not isinstance(c, bool) and c >= 0 for c in self.first_rise)):
            raise ValueError(f"first_rise must be None or {SERVO_COUNT} non-negative integers, got "
                             f"{self.first_rise!r}")

    @classmethod
    def of(cls, controller):
        """The timing a :class:`hdl.top.GaitController` keeps (``docs/hdl.md``): frame 0 starts at the
        ``ENGINE_CYCLES + 1``-th clock edge after reset, once the servo bank has written the start posture,
        and the shared comparator updates ``pwm[s]`` in cycle ``s`` of a step."""
        from .servo_bank import ENGINE_CYCLES

        return cls(controller.plan, tuple(ENGINE_CYCLES + 1 + servo for servo in range(SERVO_COUNT)))

    def frame_time(self, frame):
        """``"frame 37 (t = 740.0 ms, during activation 7)"``."""
        ms = Fraction(frame * self.plan.frame_cycles * 1000, self.plan.clock_hz)
        return f"frame {frame} (t = {float(ms):.1f} ms, during activation {frame // self.plan.frames_per_activation})"

    def duration(self, cycles):
        """``"1500 us (18000 cycles)"``."""
        us = Fraction(int(cycles)) * self.plan.step_us / self.plan.cycles_per_step
        return f"{float(us):g} us ({int(cycles)} cycles)"


@dataclass(frozen=True)
class Verification:
    """A passed :func:`compare`: what was checked, and how fast the simulation ran."""

    frames: int                 #: frames whose twelve pulses were checked
    activations: int            #: whole activations in them (``frames // frames_per_activation``)
    activation_frames: int      #: frames whose held activation was checked against the player (0 if none)
    cycles: int                 #: cycles measured (simulated, or proven by a repeat)
    clock_hz: int
    seconds: float              #: simulation wall time
    cpu_seconds: float          #: simulation CPU time (what an idle machine's wall time would be)
    simulated_cycles: int | None = None  #: cycles really simulated (None: all ``cycles``)
    simulated_frames: int | None = None  #: checked frames lying in the simulated cycles (None: all ``frames``)
    repeat: tuple | None = None  #: ``(i, j)`` if the simulation stopped at a repeat (:attr:`Pulses.repeat`)

    def __post_init__(self):
        if self.simulated_cycles is None:
            object.__setattr__(self, "simulated_cycles", self.cycles)
        if self.simulated_frames is None:
            object.__setattr__(self, "simulated_frames", self.frames)

    @property
    def proven_frames(self):
        """Checked frames not simulated: their pulses are the repeat's (:mod:`hdl.cxxrtl`)."""
        return self.frames - self.simulated_frames

    @property
    def cycles_per_second(self):
        """Simulated cycles per second of wall time (the simulator's speed)."""
        return self.simulated_cycles / self.seconds if self.seconds else float("inf")

    @property
    def cycles_per_cpu_second(self):
        """Simulated cycles per second of CPU time."""
        return self.simulated_cycles / self.cpu_seconds if self.cpu_seconds else float("inf")

    @property
    def realtime_ratio(self):
        """Robot time verified over wall time: above 1 is faster than the real board."""
        return (self.cycles / self.seconds if self.seconds else float("inf")) / self.clock_hz


def servo_name(servo):
    """``"servo 3 (leg 1 L1, horizontal)"``: servo ``s = 2 * leg + axis``."""
    if isinstance(servo, bool) or not isinstance(servo, int | np.integer) or not 0 <= servo < SERVO_COUNT:
        raise ValueError(f"servo must be 0..{SERVO_COUNT - 1}, got {servo!r}")
    servo = int(servo)
    leg, axis = divmod(servo, 2)
    return f"servo {servo} (leg {leg} {LEG_LABELS[leg]}, {AXES[axis]})"


def compare(pulses, expected, timing, played=None):
    """Compare ``pulses`` (a :class:`Pulses`) with ``expected[frame][servo]``, the golden widths in steps
    (e.g. :attr:`sim.trace.Trace.widths`), under ``timing`` (a :class:`FrameTiming`); given ``played``
    (the activations the sequencer should play, in order) and pulses that recorded the held activation,
    also each frame's held activation with ``played[frame // frames_per_activation]``.

    Returns a :class:`Verification`; raises :class:`sim.errors.MismatchError` at the first difference.
    """
    if not isinstance(pulses, Pulses):
        raise TypeError(f"pulses must be an hdl.pulses.Pulses, got {pulses!r}")
    if not isinstance(timing, FrameTiming):
        raise TypeError(f"timing must be an hdl.pulses.FrameTiming, got {timing!r}")
    expected = np.asarray(expected, dtype=np.int64)
    if expected.ndim != 2 or expected.shape[1] != SERVO_COUNT or len(pulses.widths) != SERVO_COUNT:
        raise ValueError(f"expected must be (frames, {SERVO_COUNT}) for {len(pulses.widths)} measured servos, "
                         f"got shape {expected.shape}")
    plan = timing.plan
    period = plan.frame_cycles
    frames = len(expected)
    problems = []  # (frame, servo, problem): the earliest is reported; -1 is the held activation
    for servo in range(SERVO_COUNT):
        rises, widths = pulses.rises[servo], pulses.widths[servo]
        count = min(len(rises), frames)
        if count and rises[0] >= period:
            problems.append((0, servo, f"first pulse only at cycle {rises[0]}, after the first frame "
                                       f"({period} cycles)"))
        elif count and timing.first_rise is not None and rises[0] != timing.first_rise[servo]:
            problems.append((0, servo, f"first pulse rises at cycle {rises[0]} after reset, not "
                                       f"{timing.first_rise[servo]}"))
        late = np.nonzero(rises[:count] - rises[0] != np.arange(count) * period)[0] if count else []
        if len(late):
            k = int(late[0])
            problems.append((k, servo, f"pulse starts at cycle {rises[k]}, not {rises[0] + k * period} "
                                       f"(period {period} cycles)"))
        want = expected[:count, servo] * plan.cycles_per_step
        wrong = np.nonzero(widths[:count] != want)[0]
        if len(wrong):
            k = int(wrong[0])
            problems.append((k, servo, f"HDL pulse {timing.duration(widths[k])}, model {timing.duration(want[k])}"))
        if count < frames:
            problems.append((count, servo, f"no pulse (only {count} of {frames} frames measured)"))
    checked = 0
    if played is not None and pulses.held:
        played = tuple(played)
        checked = min(len(pulses.held), frames, len(played) * plan.frames_per_activation)
        for k in range(checked):
            want = played[k // plan.frames_per_activation]
            if pulses.held[k] != want:
                problems.append((k, -1, f"HDL holds activation 0x{pulses.held[k]:03X}, the compiler's player "
                                        f"says 0x{want:03X}"))
                break
    if problems:
        frame, servo, problem = min(problems, key=lambda p: (p[0], p[1]))
        where = timing.frame_time(frame) if servo < 0 else f"{timing.frame_time(frame)}, {servo_name(servo)}"
        raise MismatchError(f"{where}: {problem}")
    # A frame is simulated if the simulation ran to its end; after a repeat, the rest are proven.
    simulated = frames if pulses.repeat is None else min(frames, pulses.simulated_cycles // period)
    return Verification(frames, frames // plan.frames_per_activation, checked, pulses.cycles, plan.clock_hz,
                        pulses.seconds, pulses.cpu_seconds, pulses.simulated_cycles, simulated, pulses.repeat)
