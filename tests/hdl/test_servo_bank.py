# amaranth: UnusedElaboratable=no
"""The update engine at full resolution (1 us steps), read straight from its block RAMs, against the
position rule of :mod:`sim.servo`; and the serial PWM comparator on hand-set widths."""

import numpy as np
import pytest
from amaranth.sim import Simulator
from gaitkit.hdl.servo_bank import ENGINE_CYCLES, ServoBank
from gaitkit.sim.robot import default_robot
from gaitkit.sim.servo import SERVO_COUNT, activation_bit, servo_plan

from tests.robots import random_robot


def run_engine(plan, activations, applied):
    """Positions (q) and widths after each activation; ``applied[i]`` False holds ``apply`` low."""
    dut = ServoBank(plan)
    out = []

    async def testbench(ctx):
        await ctx.tick().until(dut.ready)
        out.append(read(ctx))
        for activation, apply in zip(activations, applied, strict=True):
            ctx.set(dut.activation, activation)
            ctx.set(dut.frame_step, dut.dead_step)
            ctx.set(dut.apply, apply)
            await ctx.tick()
            ctx.set(dut.apply, 0)
            ctx.set(dut.frame_step, 0)
            await ctx.tick().repeat(ENGINE_CYCLES + 1)
            out.append(read(ctx))

    def read(ctx):
        return ([ctx.get(dut.positions[s]) for s in range(SERVO_COUNT)],
                [ctx.get(dut.widths[s]) for s in range(SERVO_COUNT)])

    simulator = Simulator(dut)
    simulator.add_clock(1e-6)
    simulator.add_testbench(testbench)
    simulator.run()
    return out


@pytest.mark.parametrize("seed", range(6))
def test_engine_follows_the_position_rule(seed):
    rng = np.random.default_rng(300 + seed)
    robot = default_robot() if seed == 0 else random_robot(rng)
    plan = servo_plan(robot, 12_000_000)
    activations = rng.integers(0, 4096, size=30).tolist()
    applied = (rng.random(30) < 0.85).tolist()
    result = run_engine(plan, activations, applied)
    positions = [s.start for s in plan.servos]
    for index, (q, widths) in enumerate(result):
        if index:
            activation = activations[index - 1]
            if applied[index - 1]:
                positions = [s.move(p, activation >> activation_bit(s.servo) & 1)
                             for s, p in zip(plan.servos, positions, strict=True)]
        assert q == [s.q(p) for s, p in zip(plan.servos, positions, strict=True)]
        assert widths == [s.width(p) for s, p in zip(plan.servos, positions, strict=True)]


def test_comparator_and_ready():
    plan = servo_plan(default_robot(), 120_000)
    dut = ServoBank(plan)
    cps = plan.cycles_per_step

    async def testbench(ctx):
        assert not ctx.get(dut.ready)
        await ctx.tick().until(dut.ready)
        widths = [ctx.get(dut.widths[s]) for s in range(SERVO_COUNT)]
        for step in range(plan.max_width + 2):
            for slot in range(cps):
                ctx.set(dut.frame_step, step)
                ctx.set(dut.slot, slot)
                ctx.set(dut.next_slot, (slot + 1) % cps)
                await ctx.tick()
                if slot < SERVO_COUNT:
                    assert (ctx.get(dut.pwm) >> slot) & 1 == int(step < widths[slot])

    simulator = Simulator(dut)
    simulator.add_clock(1e-6)
    simulator.add_testbench(testbench)
    simulator.run()


def test_bad_plan():
    with pytest.raises(TypeError, match=r"got 3$"):
        ServoBank(3)
