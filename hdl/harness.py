"""Simulating a :class:`hdl.top.GaitController` in ``amaranth.sim`` and measuring its PWM frames.

The measurer sleeps until an output changes (it does not wake every cycle) and timestamps edges with a
reset-less cycle counter, so a pulse's width is exact in clock cycles.
"""

import os
from dataclasses import dataclass
from pathlib import Path

from amaranth.hdl import ClockDomain, Elaboratable, Module, Signal
from amaranth.sim import Simulator
from gaitkit.sim.servo import SERVO_COUNT

__all__ = ["FrameMeasurer", "Harness", "Measurement", "simulate_controller"]


class Harness(Elaboratable):
    """``dut`` in an explicit ``sync`` domain (so a testbench can drive ``rst``) with a cycle counter."""

    def __init__(self, dut):
        self.dut = dut
        self.domain = ClockDomain("sync")
        self.cycles = Signal(48, reset_less=True)

    def elaborate(self, platform):
        m = Module()
        m.domains.sync = self.domain
        m.submodules.dut = self.dut
        m.d.sync += self.cycles.eq(self.cycles + 1)
        return m


@dataclass(frozen=True)
class Measurement:
    """What the outputs did, frame by frame (frame ``f`` = every channel's ``f``-th complete pulse)."""

    widths: tuple       #: per frame, the twelve pulse widths in clock cycles
    periods: tuple      #: channel 0's rising-edge-to-rising-edge intervals in clock cycles
    activations: tuple  #: per frame, the debug ``activation`` output at channel 0's falling edge
    addresses: tuple    #: ... and the ``address`` output then
    cycles: int         #: clock cycles simulated


class FrameMeasurer:
    """Collects pulses from ``harness.dut.pwm`` until ``frames`` complete frames are seen (async)."""

    def __init__(self, harness):
        self.harness = harness
        self.debug = hasattr(harness.dut, "activation")

    async def measure(self, ctx, frames):
        """Measure ``frames`` frames from now on; a pulse already high when called is skipped."""
        dut = self.harness.dut
        previous = ctx.get(dut.pwm)
        rises = [None] * SERVO_COUNT
        widths = [[] for _ in range(SERVO_COUNT)]
        channel0_rises, activations, addresses = [], [], []
        while min(len(w) for w in widths) < frames:
            (value,) = await ctx.changed(dut.pwm)
            now = ctx.get(self.harness.cycles)
            for channel in range(SERVO_COUNT):
                mask = 1 << channel
                if not (value ^ previous) & mask:
                    continue
                if value & mask:
                    rises[channel] = now
                    if channel == 0:
                        channel0_rises.append(now)
                elif rises[channel] is not None:
                    widths[channel].append(now - rises[channel])
                    if channel == 0 and self.debug:
                        activations.append(ctx.get(dut.activation))
                        addresses.append(ctx.get(dut.address))
            previous = value
        periods = tuple(b - a for a, b in zip(channel0_rises, channel0_rises[1:], strict=False))
        return Measurement(
            widths=tuple(tuple(widths[c][f] for c in range(SERVO_COUNT)) for f in range(frames)),
            periods=periods[:frames - 1], activations=tuple(activations[:frames]),
            addresses=tuple(addresses[:frames]), cycles=ctx.get(self.harness.cycles))


def simulate_controller(controller, frames, *, vcd=None, gtkw=None):
    """Run ``controller`` from reset until ``frames`` frames are measured; a :class:`Measurement`.

    With ``vcd`` (a path) the waveforms are written there, and a GTKWave save file to ``gtkw``.
    """
    harness = Harness(controller)
    measurer = FrameMeasurer(harness)
    result = []

    async def testbench(ctx):
        result.append(await measurer.measure(ctx, frames))

    simulator = Simulator(harness)
    simulator.add_clock(1 / controller.plan.clock_hz)
    simulator.add_testbench(testbench)
    if vcd is None:
        simulator.run()
        return result[0]
    traces = [controller.pwm]
    if controller.debug:
        traces += [controller.activation, controller.address]
    # Written beside their targets and renamed when complete, so no half-written file is ever seen.
    targets = [Path(p) for p in (vcd, gtkw) if p is not None]
    temporaries = [t.with_name(f".{t.name}.tmp") for t in targets]
    for target in targets:
        target.parent.mkdir(parents=True, exist_ok=True)
    try:
        with simulator.write_vcd(str(temporaries[0]), str(temporaries[1]) if gtkw else None, traces=traces):
            simulator.run()
        if gtkw is not None:
            # The save file names the VCD it was written beside: point it at the final name.
            text = temporaries[1].read_text()
            temporaries[1].write_text(text.replace(str(temporaries[0]), str(targets[0])))
        for temporary, target in zip(temporaries, targets, strict=True):
            os.replace(temporary, target)
    finally:
        for temporary in temporaries:
            temporary.unlink(missing_ok=True)
    return result[0]
