"""Simulating a :class:`hdl.top.GaitController` in ``amaranth.sim`` and measuring its PWM frames.

The measurer sleeps until an output changes (it does not wake every cycle) and timestamps edges with a
reset-less cycle counter, so a pulse's rise and width are exact in clock cycles: the same
:class:`hdl.pulses.Pulses` the CXXRTL harness measures, compared by the same :func:`hdl.pulses.compare`.
"""

import contextlib
import os
import time

from amaranth.hdl import ClockDomain, Module, Signal
from amaranth.lib import wiring
from amaranth.sim import Simulator
from gaitkit.sim.files import output_path, write_error
from gaitkit.sim.servo import SERVO_COUNT

from .pulses import Pulses

__all__ = ["FrameMeasurer", "Harness", "simulate_controller"]


class Harness(wiring.Component):
    """``dut`` (a component with a ``pwm`` output) in an explicit ``sync`` domain, so a testbench can drive
    ``rst`` (``harness.domain.rst``), and a reset-less cycle counter, ``harness.cycles``.

    It has no ports of its own: a testbench reaches the design's as ``harness.dut.pwm`` and so on.
    """

    def __init__(self, dut):
        if not isinstance(dut, wiring.Component) or "pwm" not in dut.signature.members:
            raise TypeError(f"dut must be a wiring.Component with a pwm output, got {dut!r}")
        self.dut = dut
        self.domain = ClockDomain("sync")
        self.cycles = Signal(48, reset_less=True)
        super().__init__({})

    def elaborate(self, platform):
        m = Module()
        m.domains.sync = self.domain
        m.submodules.dut = self.dut
        m.d.sync += self.cycles.eq(self.cycles + 1)
        return m


class FrameMeasurer:
    """Collects the pulses of ``harness.dut.pwm`` (async), and with the debug outputs the activation held at
    each falling edge of ``pwm[0]``."""

    def __init__(self, harness, progress=None):
        self.harness = harness
        self.debug = hasattr(harness.dut, "activation")
        self.progress = progress        #: called (frames measured, frames) as each of channel 0's pulses ends

    async def measure(self, ctx, frames):
        """Measure from now until every channel has completed ``frames`` pulses; a :class:`hdl.pulses.Pulses`
        whose cycles count from now (a pulse already high now is skipped)."""
        dut = self.harness.dut
        start = ctx.get(self.harness.cycles)
        wall, cpu = time.perf_counter(), time.process_time()
        previous = ctx.get(dut.pwm)
        rising = [None] * SERVO_COUNT  # the cycle the pulse now high on each channel rose in
        rises = [[] for _ in range(SERVO_COUNT)]
        widths = [[] for _ in range(SERVO_COUNT)]
        held = []
        while min(len(w) for w in widths) < frames:
            (value,) = await ctx.changed(dut.pwm)
            now = ctx.get(self.harness.cycles) - start
            for channel in range(SERVO_COUNT):
                mask = 1 << channel
                if not (value ^ previous) & mask:
                    continue
                if value & mask:
                    rising[channel] = now
                elif rising[channel] is not None:
                    rises[channel].append(rising[channel])
                    widths[channel].append(now - rising[channel])
                    if channel == 0 and self.debug:
                        held.append(ctx.get(dut.activation))
                    if channel == 0 and self.progress is not None:
                        self.progress(len(widths[0]), frames)
            previous = value
        return Pulses(ctx.get(self.harness.cycles) - start, tuple(rises), tuple(widths), tuple(held),
                      time.perf_counter() - wall, time.process_time() - cpu)


def simulate_controller(controller, frames, *, vcd=None, gtkw=None, progress=None):
    """Run ``controller`` from reset until ``frames`` frames are measured; a :class:`hdl.pulses.Pulses`.

    With ``vcd`` (a path) the waveforms are written there, and a GTKWave save file to ``gtkw``.
    ``progress(frame, frames)`` is called as each frame's first pulse ends (channel 0's).
    """
    targets = [output_path(p) for p in (vcd, gtkw) if p is not None]    # through links; never over a device
    temporaries = [t.with_name(f".{t.name}.tmp") for t in targets]
    try:
        # Before the simulation: an unwritable path is refused at once, not after minutes of simulating.
        for target, temporary in zip(targets, temporaries, strict=True):
            target.parent.mkdir(parents=True, exist_ok=True)
            temporary.open("wb").close()
    except OSError as exc:
        _remove(temporaries)
        raise write_error(targets[0], exc) from None
    harness = Harness(controller)
    measurer = FrameMeasurer(harness, progress)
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
    try:
        with simulator.write_vcd(str(temporaries[0]), str(temporaries[1]) if gtkw else None, traces=traces):
            simulator.run()
        if gtkw is not None:
            # The save file names the VCD it was written beside: point it at the final name.
            text = temporaries[1].read_text()
            temporaries[1].write_text(text.replace(str(temporaries[0]), str(targets[0])))
        for temporary, target in zip(temporaries, targets, strict=True):
            os.replace(temporary, target)
    except OSError as exc:
        raise write_error(targets[0], exc) from None
    finally:
        _remove(temporaries)
    return result[0]


def _remove(paths):
    for path in paths:
        with contextlib.suppress(OSError):     # under a regular file, say: there is nothing to remove
            path.unlink(missing_ok=True)
