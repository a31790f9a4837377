# amaranth: UnusedElaboratable=no
"""The shared timebase's counters and strobes, on small counts."""

import pytest
from amaranth.sim import Simulator
from gaitkit.hdl.timebase import Timebase


def test_counts_and_strobes():
    dut = Timebase(cycles_per_step=3, frame_steps=4, frames_per_activation=2)
    seen = []

    async def testbench(ctx):
        for _ in range(4):
            await ctx.tick()
            assert ctx.get(dut.slot) == 0 and ctx.get(dut.frame_step) == 0 and not ctx.get(dut.activation_start)
        ctx.set(dut.run, 1)
        for _ in range(3 * 4 * 2 * 2):
            seen.append((ctx.get(dut.slot), ctx.get(dut.next_slot), ctx.get(dut.frame_step), ctx.get(dut.frame),
                         ctx.get(dut.activation_start)))
            await ctx.tick()

    simulator = Simulator(dut)
    simulator.add_clock(1e-6)
    simulator.add_testbench(testbench)
    simulator.run()
    expected = []
    for cycle in range(48):
        slot, step, frame = cycle % 3, cycle // 3 % 4, cycle // 12 % 2
        expected.append((slot, (slot + 1) % 3, step, frame, int(slot == step == frame == 0)))
    assert seen == expected


def test_bad_counts():
    with pytest.raises(ValueError, match=r"frame_steps must be >= 2, got 1$"):
        Timebase(12, 1, 5)
    with pytest.raises(TypeError, match=r"got 2.0$"):
        Timebase(12, 100, 2.0)
