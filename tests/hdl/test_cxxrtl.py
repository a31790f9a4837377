# amaranth: UnusedElaboratable=no
"""CXXRTL full-rate simulation and the frame comparison, on the stand-in controller at the real 12 MHz."""

import dataclasses
import re

import numpy as np
import pytest
from amaranth.hdl import Array, Const, Module, Mux, Signal
from amaranth.lib import wiring
from amaranth.lib.wiring import Out
from gaitkit.hdl.cxxrtl import compile_simulator, hidden_state, masked_writes
from gaitkit.hdl.pulses import FrameTiming, Pulses, compare, servo_name
from gaitkit.sim.errors import MismatchError
from gaitkit.sim.robot import default_robot
from gaitkit.sim.servo import servo_plan

from .standin import FRAME_US, StandIn, standin_widths

CLOCK_HZ = 12_000_000
#: Any robot's plan at 12 MHz: 1 us steps of 12 cycles, 20 ms frames, 5 frames an activation.
PLAN = servo_plan(default_robot(), CLOCK_HZ)
TIMING = FrameTiming(PLAN)
FRAMES = 12


def test_the_plan_is_the_standins():
    assert (PLAN.frame_cycles, PLAN.cycles_per_step, PLAN.frames_per_activation) == (FRAME_US * 12, 12, 5)


def whole(message):
    """A ``match=`` pattern for exactly ``message``."""
    return f"^{re.escape(message)}$"


@pytest.fixture(scope="module")
def clean_simulator(tmp_path_factory):
    return compile_simulator(StandIn(CLOCK_HZ), tmp_path_factory.mktemp("clean"))


@pytest.fixture(scope="module")
def clean_trace(clean_simulator):
    return clean_simulator.run(FRAMES * PLAN.frame_cycles + 100)


@pytest.fixture(scope="module")
def glitch_trace(tmp_path_factory):
    simulator = compile_simulator(StandIn(CLOCK_HZ, glitch=(7, 5)), tmp_path_factory.mktemp("glitch"))
    return simulator.run(FRAMES * PLAN.frame_cycles + 100)


def test_pulses_measured_in_cycles(clean_trace):
    assert clean_trace.cycles == FRAMES * PLAN.frame_cycles + 100
    for servo in range(12):
        assert len(clean_trace.widths[servo]) == FRAMES
        assert clean_trace.widths[servo][0] == standin_widths(1)[0][servo] * 12
    assert clean_trace.cycles_per_second > 1e6


def test_matching_trace_passes(clean_trace):
    result = compare(clean_trace, standin_widths(FRAMES), TIMING)
    assert (result.frames, result.activations, result.activation_frames) == (FRAMES, FRAMES // 5, 0)
    assert result.realtime_ratio == pytest.approx(result.cycles_per_second / CLOCK_HZ)


def test_glitch_is_named(glitch_trace):
    with pytest.raises(MismatchError, match=whole("frame 7 (t = 140.0 ms, during activation 1), servo 5 (leg 2 R2, "
                                                  "horizontal): HDL pulse 1361 us (16332 cycles), model 1360 us "
                                                  "(16320 cycles)")):
        compare(glitch_trace, standin_widths(FRAMES), TIMING)


@pytest.mark.parametrize(("frame", "servo"), [(0, 0), (4, 11), (11, 6)])
def test_model_difference_is_named(clean_trace, frame, servo):
    expected = standin_widths(FRAMES)
    measured = expected[frame][servo]
    expected[frame][servo] += 3
    message = (f"{TIMING.frame_time(frame)}, {servo_name(servo)}: HDL pulse {measured} us ({measured * 12} cycles), "
               f"model {measured + 3} us ({(measured + 3) * 12} cycles)")
    with pytest.raises(MismatchError, match=whole(message)):
        compare(clean_trace, expected, TIMING)


def test_servo_name():
    assert [servo_name(s) for s in (0, 3, 11)] == ["servo 0 (leg 0 R1, vertical)", "servo 3 (leg 1 L1, horizontal)",
                                                   "servo 11 (leg 5 L3, horizontal)"]
    with pytest.raises(ValueError, match=r"^servo must be 0..11, got 12$"):
        servo_name(12)


def test_missing_frames_are_a_mismatch(clean_trace):
    with pytest.raises(MismatchError, match=whole("frame 12 (t = 240.0 ms, during activation 2), servo 0 (leg 0 R1, "
                                                  "vertical): no pulse (only 12 of 13 frames measured)")):
        compare(clean_trace, standin_widths(FRAMES + 1), TIMING)


def test_wrong_period_is_a_mismatch(clean_trace):
    timing = FrameTiming(dataclasses.replace(PLAN, frame_steps=PLAN.frame_steps + 1))
    with pytest.raises(MismatchError, match=whole("frame 1 (t = 20.0 ms, during activation 0), servo 0 (leg 0 R1, "
                                                  "vertical): pulse starts at cycle 240000, not 240012 (period "
                                                  "240012 cycles)")):
        compare(clean_trace, standin_widths(FRAMES), timing)


def test_first_rise_is_checked(clean_trace):
    compare(clean_trace, standin_widths(FRAMES), FrameTiming(PLAN, (0,) * 12))
    late = (0,) * 4 + (1,) + (0,) * 7
    with pytest.raises(MismatchError, match=whole("frame 0 (t = 0.0 ms, during activation 0), servo 4 (leg 2 R2, "
                                                  "vertical): first pulse rises at cycle 0 after reset, not 1")):
        compare(clean_trace, standin_widths(FRAMES), FrameTiming(PLAN, late))


def test_held_activation_is_checked(tmp_path):
    pulses = compile_simulator(StandIn(CLOCK_HZ, activation=True), tmp_path).run(FRAMES * PLAN.frame_cycles + 100)
    assert pulses.held == tuple(k // 5 for k in range(FRAMES))
    result = compare(pulses, standin_widths(FRAMES), TIMING, played=(0, 1, 2))
    assert result.activation_frames == FRAMES
    with pytest.raises(MismatchError, match=whole("frame 5 (t = 100.0 ms, during activation 1): HDL holds activation "
                                                  "0x001, the compiler's player says 0x007")):
        compare(pulses, standin_widths(FRAMES), TIMING, played=(0, 7, 2))


def test_bad_arguments(clean_trace):
    with pytest.raises(ValueError, match=r"^expected must be \(frames, 12\) for 12 measured servos, got shape "
                                         r"\(3,\)$"):
        compare(clean_trace, [1, 2, 3], TIMING)
    with pytest.raises(TypeError, match=r"^plan must be a sim.servo.ServoPlan, got 12000000$"):
        FrameTiming(CLOCK_HZ)
    with pytest.raises(ValueError, match=r"^first_rise must be None or 12 non-negative integers, got \(0, -1\)$"):
        FrameTiming(PLAN, (0, -1))
    with pytest.raises(ValueError, match=r"^rises and widths must pair up per servo, got \(\[1\],\) and "
                                         r"\(\[\],\)$"):
        Pulses(10, ([1],), ([],))


def test_late_first_pulse_is_a_mismatch():
    """Synthetic pulses that start only in the second frame period."""
    rises = tuple(np.array([PLAN.frame_cycles + 5, 2 * PLAN.frame_cycles + 5]) for _ in range(12))
    widths = tuple(np.array([12_000, 12_000]) for _ in range(12))
    pulses = Pulses(3 * PLAN.frame_cycles, rises, widths)
    with pytest.raises(MismatchError, match=whole("frame 0 (t = 0.0 ms, during activation 0), servo 0 (leg 0 R1, "
                                                  "vertical): first pulse only at cycle 240005, after the first frame "
                                                  "(240000 cycles)")):
        compare(pulses, [[1000] * 12] * 2, TIMING)


# Proving frames by a repeated state (hdl.cxxrtl's harness with frame_cycles): the result must be exactly what
# simulating every cycle measures.

F = PLAN.frame_cycles


class Cyclic(wiring.Component):
    """Pulses whose widths cycle through ``period`` patterns, one a 20 ms frame at 12 MHz, and beside them a
    ``hidden``-bit frame counter that no output depends on: the state repeats every ``lcm(period, 2**hidden)``
    frames, the outputs every ``period``."""

    def __init__(self, period, hidden=0):
        self.period, self.hidden = period, hidden
        super().__init__({"pwm": Out(12)})

    def elaborate(self, platform):
        m = Module()
        cycle = Signal(range(F))
        phase = Signal(range(max(self.period, 2)))
        end = cycle == F - 1
        m.d.sync += cycle.eq(Mux(end, 0, cycle + 1))
        with m.If(end):
            m.d.sync += phase.eq(Mux(phase == self.period - 1, 0, phase + 1))
            if self.hidden:
                counter = Signal(self.hidden)
                m.d.sync += counter.eq(counter + 1)
        for s in range(12):
            table = Array(Const(12_000 + 1200 * s + 600 * p, 18) for p in range(self.period))
            m.d.comb += self.pwm[s].eq(cycle < table[phase])
        return m


@pytest.fixture(scope="module")
def cyclic(tmp_path_factory):
    """Compiled :class:`Cyclic` models, by ``(period, hidden)``."""
    made = {}

    def simulator(period, hidden=0):
        if (period, hidden) not in made:
            made[period, hidden] = compile_simulator(Cyclic(period, hidden), tmp_path_factory.mktemp("cyclic"))
        return made[period, hidden]

    return simulator


def same(a, b):
    """Two :class:`Pulses` measured the same: every rise, width and held activation, and the cycles covered."""
    return (a.cycles == b.cycles and a.held == b.held
            and all(np.array_equal(x, y) for x, y in zip(a.rises + a.widths, b.rises + b.widths, strict=True)))


def test_the_state_repeats_only_when_every_register_does(cyclic):
    """Outputs that repeat every 3 frames, beside a 2-bit counter: the state first repeats at frame 12."""
    simulator = cyclic(3, hidden=2)
    cycles = 40 * F + 5
    skipped = simulator.run(cycles, frame_cycles=F)
    assert skipped.repeat == (0, 12) and skipped.simulated_cycles == 12 * F
    full = simulator.run(cycles)
    assert full.repeat is None and full.simulated_cycles == cycles
    assert same(skipped, full)


def test_a_register_that_never_repeats_is_simulated_in_full(clean_simulator):
    """The stand-in's widths repeat every 11 frames, but its 16-bit frame counter (which only a glitch would
    read) does not within the run: nothing may be proven."""
    cycles = 25 * F + 100
    skipped = clean_simulator.run(cycles, frame_cycles=F)
    assert skipped.repeat is None and skipped.simulated_cycles == cycles
    assert same(skipped, clean_simulator.run(cycles))


def test_a_repeat_from_frame_0_to_frame_1(cyclic):
    simulator = cyclic(1)
    skipped = simulator.run(7 * F, frame_cycles=F)
    assert skipped.repeat == (0, 1) and skipped.simulated_cycles == F
    assert same(skipped, simulator.run(7 * F))
    assert [len(w) for w in skipped.widths] == [7] * 12


@pytest.mark.parametrize("tail", [0, 1, 12_000, 12_001, 12_000 + 1200 * 5 + 1, 30_000, F - 1])
def test_the_partial_tail_after_the_last_whole_frame(cyclic, tail):
    """Cycles that end inside a frame, before, during and after its pulses end: a pulse still high at the end
    is not measured, as when every cycle is simulated."""
    simulator = cyclic(3, hidden=2)
    cycles = 14 * F + tail
    skipped = simulator.run(cycles, frame_cycles=F)
    assert skipped.repeat == (0, 12)
    assert same(skipped, simulator.run(cycles))


def test_a_run_that_ends_before_the_repeat_is_simulated(cyclic):
    simulator = cyclic(3, hidden=2)
    for cycles in (12 * F, 12 * F + 1):
        skipped = simulator.run(cycles, frame_cycles=F)
        assert skipped.repeat == (None if cycles == 12 * F else (0, 12))
        assert same(skipped, simulator.run(cycles))


def test_a_period_longer_than_the_window_is_not_found(cyclic):
    simulator = cyclic(3, hidden=2)
    assert simulator.run(30 * F, frame_cycles=F, window=11).repeat is None
    assert simulator.run(30 * F, frame_cycles=F, window=12).repeat == (0, 12)


def test_the_debug_information_names_every_committed_member(cyclic):
    """The build refuses a design whose state the snapshot would not see; here, the model as built, and the
    same text with one register's debug entry deleted."""
    design = (cyclic(3, hidden=2).executable.parent / "design.cc").read_text()
    assert hidden_state(design, "p_top") == []
    lines = design.splitlines(keepends=True)
    entry = next(i for i, line in enumerate(lines) if 'items->add(path, "counter"' in line)
    member = re.search(r", (p_\w+), 0, debug_item::DRIVEN_SYNC", lines[entry]).group(1)
    assert hidden_state("".join(lines[:entry] + lines[entry + 1:]), "p_top") == [member]


def test_memory_writes_are_queued_only_with_a_mask():
    """The rewriting of write_cxxrtl's write ports (the controller's simulations exercise it: the servo
    tables every frame, the gait memory in tests/hdl/test_simboard.py): each update is guarded by its own
    mask, and nothing else changes."""
    line = "\t\t\tmemory_p_rom.update(tmp_12.index, i_procmux_24_3291__Y, i_procmux_24_3288__Y, 0);\n"
    other = "\tp_dead.next = p_core__rst ? value<1>{0u} : p_dead.curr;\n"
    assert masked_writes(other + line) == other + (
        "\t\t\tif (!i_procmux_24_3288__Y.is_zero()) memory_p_rom.update(tmp_12.index, i_procmux_24_3291__Y, "
        "i_procmux_24_3288__Y, 0);\n")
