# amaranth: UnusedElaboratable=no
"""The whole controller, simulated cycle by cycle at scaled clocks, against the golden trace and the player."""

import re
from pathlib import Path

import numpy as np
import pytest
from amaranth.hdl import Shape
from amaranth.sim import Simulator
from gaitkit.gait_compiler import compile_sequence, play
from gaitkit.hdl import GaitController, RawRom
from gaitkit.hdl.harness import FrameMeasurer, Harness, simulate_controller
from gaitkit.hdl.pulses import FrameTiming, compare
from gaitkit.hdl.servo_bank import ENGINE_CYCLES
from gaitkit.hdl.verify import verify
from gaitkit.sim.errors import MismatchError
from gaitkit.sim.robot import default_robot
from gaitkit.sim.sequence import load_sequence
from gaitkit.sim.servo import SERVO_COUNT
from gaitkit.sim.trace import frame_count, golden_trace

from tests.gait_compiler.sequences import random_sequence
from tests.robots import random_robot

GAITS = sorted((Path(__file__).resolve().parents[2] / "examples" / "gaits").glob("*.json"))
#: 200 us steps: an activation is 6000 cycles.
CLOCK = 60_000


def activations_for(sequence, limit):
    """Enough activations to reach the cycle's first repeat, at most ``limit``."""
    return min(len(sequence.tail) + len(sequence.cycle) + 1, limit)


@pytest.mark.parametrize(("path", "rle"), [(p, bool(n % 2)) for n, p in enumerate(GAITS)],
                         ids=[f"{p.stem}-{('plain', 'rle')[n % 2]}" for n, p in enumerate(GAITS)])
def test_bundled_gaits(path, rle):
    # Each bundled gait in one layout, the layouts alternating: the random gaits below and the sequencer's own
    # tests (tests/hdl/test_sequencer.py) cover both layouts on many more images, at a fraction of the cycles.
    sequence = load_sequence(path)
    image = compile_sequence(sequence, rle=rle)
    activations = activations_for(sequence, 4)
    result = verify(GaitController(default_robot(), image, CLOCK), activations)
    assert (result.frames, result.activations, result.activation_frames) == (1 + 5 * activations, activations,
                                                                             5 * activations)


@pytest.mark.parametrize("seed", range(16))
def test_random_gaits_on_random_robots(seed):
    rng = np.random.default_rng(1000 + seed)
    robot = random_robot(rng)
    sequence = random_sequence(rng, max_tail=3, max_cycle=4)
    image = compile_sequence(sequence, rle=bool(seed % 2))
    clock = int(rng.choice([60_000, 72_000, 96_000]))
    # A robot and a gait change widths and the words played, not the sequencer's timing: three quarters of
    # the cases hold each activation one 20 ms frame (a fifth of the cycles), the rest the usual 100 ms.
    activation_us = 100_000 if seed % 4 == 0 else 20_000
    verify(GaitController(robot, image, clock, activation_us=activation_us), activations_for(sequence, 4))


@pytest.mark.parametrize("activation_us", [20_000, 60_000])
def test_other_activation_times(activation_us):
    rng = np.random.default_rng(activation_us)
    sequence = random_sequence(rng, max_tail=2, max_cycle=3)
    dut = GaitController(random_robot(rng), compile_sequence(sequence, rle=True), CLOCK, activation_us=activation_us)
    assert dut.plan.frames_per_activation == activation_us // 20_000
    verify(dut, activations_for(sequence, 6))


def test_fine_resolution():
    # 40 us steps: every pulse width is resolved to 1/25 of the 1000 us span.
    rng = np.random.default_rng(5)
    robot = random_robot(rng)
    sequence = random_sequence(rng, max_tail=1, max_cycle=3)
    verify(GaitController(robot, compile_sequence(sequence), 300_000), 2)


@pytest.mark.parametrize("seed", range(3))
def test_widths_stay_in_range_whatever_the_rom_holds(seed):
    rng = np.random.default_rng(2000 + seed)
    robot = random_robot(rng)
    words = tuple(int(w) for w in rng.integers(0, 1 << 16, size=int(rng.integers(2, 40))))
    dut = GaitController(robot, RawRom(words, rle=bool(seed % 2)), CLOCK)
    pulses = simulate_controller(dut, frame_count(4))
    steps = dut.plan.cycles_per_step
    for servo, rises, widths in zip(dut.plan.servos, pulses.rises, pulses.widths, strict=True):
        assert len(widths) == frame_count(4) and set(np.diff(rises)) == {dut.plan.frame_cycles}
        assert not (widths % steps).any()
        assert servo.low <= (widths // steps).min() and (widths // steps).max() <= servo.high


def test_reset_returns_to_the_start_posture():
    robot = default_robot()
    image = compile_sequence(load_sequence(GAITS[0].parent / "tripod.json"))
    dut = GaitController(robot, image, CLOCK)
    harness = Harness(dut)
    measurer = FrameMeasurer(harness)
    frames = frame_count(2)
    measured = []

    async def testbench(ctx):
        measured.append(await measurer.measure(ctx, frames))
        # Reset in the middle of a pulse, well into the gait.
        await ctx.tick().repeat(dut.plan.frame_cycles // 2 + 3)
        ctx.set(harness.domain.rst, 1)
        for _ in range(5):
            await ctx.tick()
            assert ctx.get(dut.pwm) == 0
        ctx.set(harness.domain.rst, 0)
        measured.append(await measurer.measure(ctx, frames))

    simulator = Simulator(harness)
    simulator.add_clock(1 / CLOCK)
    simulator.add_testbench(testbench)
    simulator.run()
    trace = golden_trace(robot, dut.plan, play(image, 2))
    for pulses in measured:
        compare(pulses, trace.widths, FrameTiming.of(dut), play(image, 2))


def test_a_reset_mid_pulse_never_cuts_a_pulse():
    # The reset is taken in the frame's dead time: the pulse in progress ends with its full width.
    robot = default_robot()
    image = compile_sequence(load_sequence(GAITS[0].parent / "tripod.json"))
    dut = GaitController(robot, image, CLOCK)
    harness = Harness(dut)
    measurer = FrameMeasurer(harness)
    steps = dut.plan.cycles_per_step
    frames = frame_count(1)
    measured, cut = [], []

    async def testbench(ctx):
        await measurer.measure(ctx, frames)             # frames 0..5; frame 6 comes next
        while not ctx.get(dut.pwm) & 1:
            await ctx.changed(dut.pwm)
        rise = ctx.get(harness.cycles)
        await ctx.tick().repeat(2 * steps)              # two steps into frame 6's pulse on servo 0
        ctx.set(harness.domain.rst, 1)
        for _ in range(5):
            await ctx.tick()        # (repeat() would raise DomainReset)
        ctx.set(harness.domain.rst, 0)
        while ctx.get(dut.pwm) & 1:
            await ctx.changed(dut.pwm)
        cut.append(ctx.get(harness.cycles) - rise)
        measured.append(await measurer.measure(ctx, frames))

    simulator = Simulator(harness)
    simulator.add_clock(1 / CLOCK)
    simulator.add_testbench(testbench)
    simulator.run()
    trace = golden_trace(robot, dut.plan, play(image, 2))
    assert cut == [trace.widths[frames][0] * steps]
    # After it, the gait starts again from the start posture, frame periods exact.
    compare(measured[0], trace.widths[:frames], FrameTiming(dut.plan), play(image, 1))


def test_first_frame_starts_after_the_start_posture_is_written():
    image = compile_sequence(load_sequence(GAITS[0].parent / "tripod.json"))
    dut = GaitController(default_robot(), image, CLOCK)
    harness = Harness(dut)
    edges = []

    async def testbench(ctx):
        for edge in range(1, 60):
            await ctx.tick()
            edges.append((edge, ctx.get(harness.cycles), ctx.get(dut.pwm), ctx.get(dut.activation)))

    simulator = Simulator(harness)
    simulator.add_clock(1 / CLOCK)
    simulator.add_testbench(testbench)
    simulator.run()
    first = ENGINE_CYCLES + 1  # the 37th edge: docs/hdl.md
    assert all(pwm == 0 and activation == 0 for edge, _, pwm, activation in edges if edge < first)
    assert [(pwm, activation) for edge, _, pwm, activation in edges if first <= edge < first + 12] == \
        [((1 << (n + 1)) - 1, 0x969) for n in range(12)]
    assert all(edge == cycles for edge, cycles, _, _ in edges)


def test_compare_names_the_first_differing_frame_and_servo():
    robot = default_robot()
    image = compile_sequence(load_sequence(GAITS[0].parent / "tripod.json"))
    dut = GaitController(robot, image, CLOCK)
    pulses = simulate_controller(dut, frame_count(1))
    trace = golden_trace(robot, dut.plan, play(image, 1))
    timing = FrameTiming.of(dut)
    compare(pulses, trace.widths, timing, play(image, 1))
    widths = [list(frame) for frame in trace.widths]
    widths[3][7] += 1
    message = ("frame 3 (t = 60.0 ms, during activation 0), servo 7 (leg 3 L2, horizontal): HDL pulse 1000 us "
               "(60 cycles), model 1200 us (72 cycles)")
    with pytest.raises(MismatchError, match=f"^{re.escape(message)}$"):
        compare(pulses, widths, timing, play(image, 1))
    message = ("frame 0 (t = 0.0 ms, during activation 0): HDL holds activation 0x969, the compiler's player "
               "says 0x000")
    with pytest.raises(MismatchError, match=f"^{re.escape(message)}$"):
        compare(pulses, trace.widths, timing, (0,))


def test_constructor_checks_arguments():
    robot = default_robot()
    image = compile_sequence(load_sequence(GAITS[0].parent / "tripod.json"))
    with pytest.raises(TypeError, match=r"got 'x'$"):
        GaitController(robot, "x", CLOCK)
    with pytest.raises(TypeError, match=r"got None$"):
        GaitController(None, image, CLOCK)
    with pytest.raises(ValueError, match=r"got 1000$"):
        GaitController(robot, image, 1000)
    with pytest.raises(TypeError, match=r"got 1$"):
        GaitController(robot, image, CLOCK, debug=1)
    with pytest.raises(TypeError, match=r"^dut must be a wiring.Component with a pwm output, got 'x'$"):
        Harness("x")
    members = GaitController(robot, image, CLOCK, debug=False).signature.members
    assert set(members) == {"pwm"} and Shape.cast(members["pwm"].shape).width == SERVO_COUNT
