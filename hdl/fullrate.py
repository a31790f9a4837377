"""Full-rate verification: the CXXRTL pulse trace of the controller against the golden per-frame trace.

Frame ``k``'s pulse of servo ``s`` is the ``k``-th complete pulse measured on ``pwm[s]`` after reset. Every
servo must produce one pulse per frame, the first at the documented cycle after reset and the others exactly
one frame period apart, and each pulse's width (in clock cycles) must equal the golden width times the
cycles per PWM step.
"""

from dataclasses import dataclass

import numpy as np
from gaitkit.sim.activation import LEG_LABELS
from gaitkit.sim.errors import MismatchError

__all__ = ["FrameTiming", "VerifyResult", "compare_frames", "servo_name", "verify_full_rate"]

#: Cycles simulated past the last compared frame, so that its pulses have surely ended.
MARGIN_CYCLES = 1000



def servo_name(servo):
    """``"servo 3 (leg 1 L1, horizontal)"``: servo ``s = 2 * leg + axis``."""
    leg, axis = divmod(servo, 2)
    label = LEG_LABELS[leg] if leg < len(LEG_LABELS) else "?"
    return f"servo {servo} (leg {leg} {label}, {('vertical', 'horizontal')[axis]})"


@dataclass(frozen=True)
class FrameTiming:
    """The clock-cycle timing of the PWM frames and activations."""

    clock_hz: int
    frame_cycles: int               #: one PWM frame (20 ms)
    frames_per_activation: int      #: frames in one activation (100 ms / 20 ms = 5)
    cycles_per_step: int            #: one PWM step (1 us)
    first_rise: tuple | None = None  #: per servo, the cycle after reset at which frame 0's pulse rises, if fixed

    def __post_init__(self):
        for name in ("clock_hz", "frame_cycles", "frames_per_activation", "cycles_per_step"):
            value = getattr(self, name)
            if not isinstance(value, int) or value <= 0:
                raise ValueError(f"{name} must be a positive integer, got {value!r}")
        if self.first_rise is not None and not all(isinstance(c, int) and c >= 0 for c in self.first_rise):
            raise ValueError(f"first_rise must be None or non-negative integers, got {self.first_rise!r}")

    @property
    def activation_cycles(self):
        return self.frame_cycles * self.frames_per_activation

    @property
    def step_us(self):
        return self.cycles_per_step * 1e6 / self.clock_hz

    def frame_time(self, frame):
        """``"frame 37 (t = 740.0 ms, during activation 7)"``."""
        ms = frame * self.frame_cycles * 1e3 / self.clock_hz
        return f"frame {frame} (t = {ms:.1f} ms, during activation {frame // self.frames_per_activation})"


@dataclass(frozen=True)
class VerifyResult:
    """A passed full-rate comparison."""

    frames: int
    activations: int
    cycles: int
    seconds: float                  #: simulation wall time
    cpu_seconds: float              #: simulation CPU time (what an idle machine's wall time would be)
    clock_hz: int
    activation_frames: int = 0      #: frames whose held activation was checked against the player

    @property
    def cycles_per_second(self):
        """Simulated cycles per second of wall time."""
        return self.cycles / self.seconds

    @property
    def cycles_per_cpu_second(self):
        """Simulated cycles per second of CPU time."""
        return self.cycles / self.cpu_seconds if self.cpu_seconds else float("inf")

    @property
    def realtime_ratio(self):
        """Simulated time over wall time: above 1 is faster than the real board."""
        return self.cycles_per_second / self.clock_hz


def compare_frames(trace, expected, timing, played=None):
    """Compare a :class:`hdl.cxxrtl.PulseTrace` with ``expected[frame][servo]`` (widths in PWM steps) and,
    given ``played`` (the activations the sequencer should play, in order) and a trace that recorded the
    held activation, each frame's held activation with ``played[frame // frames_per_activation]``.

    Returns a :class:`VerifyResult`; raises :class:`sim.errors.MismatchError` naming the first differing
    frame and servo (earliest in time; a wrong activation before the servos of its frame) otherwise.
    """
    expected = np.asarray(expected, dtype=np.int64)
    if expected.ndim != 2 or expected.shape[1] != len(trace.widths):
        raise ValueError(f"expected must be (frames, {len(trace.widths)}), got shape {expected.shape}")
    frames, servos = expected.shape
    problems = []  # (frame, servo, message): the earliest one is reported
    for servo in range(servos):
        rises, widths = trace.rises[servo], trace.widths[servo]
        count = min(len(rises), frames)
        if count and rises[0] >= timing.frame_cycles:
            problems.append((0, servo, f"{timing.frame_time(0)}, {servo_name(servo)}: first pulse only at cycle "
                                       f"{rises[0]}, after the first frame ({timing.frame_cycles} cycles)"))
        elif count and timing.first_rise is not None and rises[0] != timing.first_rise[servo]:
            problems.append((0, servo, f"{timing.frame_time(0)}, {servo_name(servo)}: first pulse rises at cycle "
                                       f"{rises[0]} after reset, not {timing.first_rise[servo]}"))
        late = np.nonzero(rises[:count] - rises[0] != np.arange(count) * timing.frame_cycles)[0] if count else []
        if len(late):
            k = int(late[0])
            problems.append((k, servo, f"{timing.frame_time(k)}, {servo_name(servo)}: pulse starts at cycle "
                                       f"{rises[k]}, not {rises[0] + k * timing.frame_cycles} (period "
                                       f"{timing.frame_cycles} cycles)"))
        want = expected[:count, servo] * timing.cycles_per_step
        wrong = np.nonzero(widths[:count] != want)[0]
        if len(wrong):
            k = int(wrong[0])
            problems.append((k, servo, f"{timing.frame_time(k)}, {servo_name(servo)}: HDL pulse "
                                       f"{_us(widths[k], timing)}, model {_us(want[k], timing)}"))
        if count < frames:
            problems.append((count, servo, f"{timing.frame_time(count)}, {servo_name(servo)}: no pulse (only "
                                           f"{count} of {frames} frames measured)"))
    checked = 0
    if played is not None and trace.held:
        played = tuple(played)
        checked = min(len(trace.held), frames, len(played) * timing.frames_per_activation)
        for k in range(checked):
            want = played[k // timing.frames_per_activation]
            if trace.held[k] != want:
                problems.append((k, -1, f"{timing.frame_time(k)}: HDL holds activation 0x{trace.held[k]:03X}, "
                                        f"the compiler's player says 0x{want:03X}"))
                break
    if problems:
        frame, servo, message = min(problems, key=lambda p: (p[0], p[1]))
        raise MismatchError(f"full-rate mismatch at {message}")
    return VerifyResult(frames, frames // timing.frames_per_activation, trace.cycles, trace.seconds,
                        trace.cpu_seconds, timing.clock_hz, checked)


def _us(cycles, timing):
    return f"{cycles * 1e6 / timing.clock_hz:g} us ({int(cycles)} cycles)"


def verify_full_rate(robot, sequence, activations, work_dir, clock_hz=12_000_000, *, rle=False,
                     source="<sequence>"):
    """Play ``activations`` activations of ``sequence`` (a :class:`sim.sequence.ActivationSequence`,
    compiled to a ROM image, run-length with ``rle``; ``source`` names it in errors) on a
    :class:`hdl.top.GaitController` for ``robot`` at ``clock_hz`` in CXXRTL (built in ``work_dir``) and
    compare every frame with :func:`sim.trace.golden_trace` (the model's own expansion of ``sequence``), and
    the activation held in each frame with :func:`gait_compiler.play` (the image's). The Verilog simulated is
    :func:`hdl.verilog.to_verilog`'s, the text ``gaitkit verilog`` writes and ``gaitkit build`` synthesises.

    Returns ``(VerifyResult, CxxrtlSimulator)``; raises :class:`sim.errors.MismatchError` on the first
    difference.
    """
    from gaitkit.gait_compiler import compile_sequence, play
    from gaitkit.sim.trace import frame_count, golden_trace

    from .cxxrtl import compile_simulator
    from .servo_bank import ENGINE_CYCLES
    from .top import GaitController
    from .verilog import TOP_NAME, to_verilog

    image = compile_sequence(sequence, rle=rle, source=source)
    controller = GaitController(robot, image, clock_hz, debug=True)
    plan = controller.plan
    # docs/hdl.md: frame 0 starts at the (ENGINE_CYCLES + 1)-th clock edge after reset, once the servo
    # bank has written the start posture, and the shared comparator updates pwm[c] in cycle c of a step.
    timing = FrameTiming(clock_hz, plan.frame_cycles, plan.frames_per_activation, plan.cycles_per_step,
                         first_rise=tuple(ENGINE_CYCLES + 1 + servo for servo in range(len(controller.pwm))))
    trace = golden_trace(robot, plan, sequence.activations(activations))
    frames = frame_count(activations, plan.frames_per_activation)
    simulator = compile_simulator(controller, work_dir, TOP_NAME, to_verilog(controller))
    pulses = simulator.run(frames * timing.frame_cycles + MARGIN_CYCLES)
    return compare_frames(pulses, trace.widths[:frames], timing, tuple(play(image, activations))), simulator
