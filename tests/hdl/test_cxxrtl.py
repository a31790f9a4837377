# amaranth: UnusedElaboratable=no
"""CXXRTL full-rate simulation and the frame comparison, on the stand-in controller at the real 12 MHz."""

import re

import numpy as np
import pytest
from gaitkit.hdl.cxxrtl import PulseTrace, compile_simulator
from gaitkit.hdl.fullrate import FrameTiming, compare_frames, servo_name
from gaitkit.sim.errors import MismatchError

from .standin import FRAME_US, StandIn, standin_widths

CLOCK_HZ = 12_000_000
TIMING = FrameTiming(CLOCK_HZ, FRAME_US * 12, 5, 12)
FRAMES = 12


@pytest.fixture(scope="module")
def clean_trace(tmp_path_factory):
    simulator = compile_simulator(StandIn(CLOCK_HZ), tmp_path_factory.mktemp("clean"))
    return simulator.run(FRAMES * TIMING.frame_cycles + 100)


@pytest.fixture(scope="module")
def glitch_trace(tmp_path_factory):
    simulator = compile_simulator(StandIn(CLOCK_HZ, glitch=(7, 5)), tmp_path_factory.mktemp("glitch"))
    return simulator.run(FRAMES * TIMING.frame_cycles + 100)


def test_pulses_measured_in_cycles(clean_trace):
    assert clean_trace.cycles == FRAMES * TIMING.frame_cycles + 100
    for servo in range(12):
        assert len(clean_trace.widths[servo]) == FRAMES
        assert clean_trace.widths[servo][0] == standin_widths(1)[0][servo] * 12
    assert clean_trace.cycles_per_second > 1e6


def test_matching_trace_passes(clean_trace):
    result = compare_frames(clean_trace, standin_widths(FRAMES), TIMING)
    assert result.frames == FRAMES and result.activations == FRAMES // 5
    assert result.realtime_ratio == pytest.approx(result.cycles_per_second / CLOCK_HZ)


def test_glitch_is_named(glitch_trace):
    with pytest.raises(MismatchError, match=r"frame 7 \(t = 140.0 ms, during activation 1\), servo 5 \(leg 2 R2, "
                                            r"horizontal\): HDL pulse .*model "):
        compare_frames(glitch_trace, standin_widths(FRAMES), TIMING)


@pytest.mark.parametrize(("frame", "servo"), [(0, 0), (4, 11), (11, 6)])
def test_model_difference_is_named(clean_trace, frame, servo):
    expected = standin_widths(FRAMES)
    expected[frame][servo] += 3
    with pytest.raises(MismatchError, match=rf"frame {frame} .*{re.escape(servo_name(servo))}"):
        compare_frames(clean_trace, expected, TIMING)


def test_missing_frames_are_a_mismatch(clean_trace):
    with pytest.raises(MismatchError, match=r"frame 12 .*no pulse \(only 12 of 13 frames"):
        compare_frames(clean_trace, standin_widths(FRAMES + 1), TIMING)


def test_wrong_period_is_a_mismatch(clean_trace):
    timing = FrameTiming(CLOCK_HZ, FRAME_US * 12 + 1, 5, 12)
    with pytest.raises(MismatchError, match=r"frame 1 .*servo 0 .*period 240001 cycles"):
        compare_frames(clean_trace, standin_widths(FRAMES), timing)


def test_first_rise_is_checked(clean_trace):
    compare_frames(clean_trace, standin_widths(FRAMES), FrameTiming(CLOCK_HZ, FRAME_US * 12, 5, 12, (0,) * 12))
    late = (0,) * 4 + (1,) + (0,) * 7
    with pytest.raises(MismatchError, match=r"frame 0 .*servo 4 .*first pulse rises at cycle 0 after reset, not 1$"):
        compare_frames(clean_trace, standin_widths(FRAMES), FrameTiming(CLOCK_HZ, FRAME_US * 12, 5, 12, late))


def test_held_activation_is_checked(tmp_path):
    trace = compile_simulator(StandIn(CLOCK_HZ, activation=True), tmp_path).run(FRAMES * TIMING.frame_cycles + 100)
    assert trace.held == tuple(k // 5 for k in range(FRAMES))
    result = compare_frames(trace, standin_widths(FRAMES), TIMING, played=(0, 1, 2))
    assert result.activation_frames == FRAMES
    with pytest.raises(MismatchError, match=r"^full-rate mismatch at frame 5 .*: HDL holds activation 0x001, the "
                                            r"compiler's player says 0x007$"):
        compare_frames(trace, standin_widths(FRAMES), TIMING, played=(0, 7, 2))


def test_bad_arguments(clean_trace, tmp_path):
    with pytest.raises(ValueError, match=r"shape \(3,\)$"):
        compare_frames(clean_trace, [1, 2, 3], TIMING)
    with pytest.raises(ValueError, match=r"got 0$"):
        FrameTiming(CLOCK_HZ, 0, 5, 12)


def test_late_first_pulse_is_a_mismatch():
    """A synthetic trace whose pulses start only in the second frame period."""
    rises = tuple(np.array([TIMING.frame_cycles + 5, 2 * TIMING.frame_cycles + 5]) for _ in range(12))
    widths = tuple(np.array([12_000, 12_000]) for _ in range(12))
    trace = PulseTrace(3 * TIMING.frame_cycles, rises, widths)
    with pytest.raises(MismatchError, match=r"frame 0 .*servo 0 .*first pulse only at cycle 240005, after the "
                                            r"first frame \(240000 cycles\)"):
        compare_frames(trace, [[1000] * 12] * 2, TIMING)
