"""A small stand-in controller with the real one's ports (``pwm: Out(12)``, ``sync`` domain), for testing
the board, build and full-rate machinery independently of the controller's internals.

Every 20 ms frame, servo ``s`` outputs a pulse of :func:`standin_width_us` microseconds at 1 us resolution,
from a shared timebase; ``glitch=(frame, servo)`` adds one microsecond to that one pulse, so that a test can
check that a mismatch is found and named. With ``activation=True`` it also has the real controller's
``activation`` output, counting up by one every five frames.
"""

from amaranth.hdl import Array, Const, Module, Mux, Signal
from amaranth.lib import wiring
from amaranth.lib.wiring import Out
from gaitkit.sim.activation import ACTIVATION_BITS
from gaitkit.sim.servo import SERVO_COUNT

__all__ = ["FRAME_US", "StandIn", "standin_widths", "standin_width_us"]

FRAME_US = 20_000
_PATTERN = 11


def standin_width_us(frame, servo):
    """The stand-in's pulse width (us) for ``servo`` in ``frame``."""
    return 1000 + 90 * ((7 * frame + 13 * servo) % _PATTERN)


def standin_widths(frames, servos=12):
    """``[frame][servo]`` widths (us) for the first ``frames`` frames."""
    return [[standin_width_us(k, s) for s in range(servos)] for k in range(frames)]


class StandIn(wiring.Component):
    """Ports: ``pwm`` (Out 12), and with ``activation`` also ``activation`` (Out 12)."""

    def __init__(self, clock_hz, glitch=None, activation=False):
        if clock_hz % 1_000_000:
            raise ValueError(f"clock_hz must be a whole number of MHz, got {clock_hz!r}")
        self.clock_hz = clock_hz
        self.glitch = glitch
        signature = {"pwm": Out(SERVO_COUNT)}
        if activation:
            signature["activation"] = Out(ACTIVATION_BITS)
        super().__init__(signature)

    def elaborate(self, platform):
        m = Module()
        per_us = self.clock_hz // 1_000_000
        prescaler = Signal(range(per_us))
        tick = Signal()
        us = Signal(range(FRAME_US))
        frame = Signal(16)
        phase = Signal(range(_PATTERN))
        m.d.comb += tick.eq(prescaler == per_us - 1)
        m.d.sync += prescaler.eq(Mux(tick, 0, prescaler + 1))
        end_of_frame = tick & (us == FRAME_US - 1)
        with m.If(tick):
            m.d.sync += us.eq(Mux(us == FRAME_US - 1, 0, us + 1))
        with m.If(end_of_frame):
            m.d.sync += [frame.eq(frame + 1), phase.eq(Mux(phase == _PATTERN - 1, 0, phase + 1))]
        if "activation" in self.signature.members:
            fifth = Signal(range(5))
            with m.If(end_of_frame):
                m.d.sync += fifth.eq(Mux(fifth == 4, 0, fifth + 1))
                with m.If(fifth == 4):
                    m.d.sync += self.activation.eq(self.activation + 1)
        for s in range(12):
            table = Array(Const(standin_width_us(p, s), 12) for p in range(_PATTERN))
            width = Signal(12)
            m.d.comb += width.eq(table[phase])
            if self.glitch is not None and self.glitch[1] == s:
                with m.If(frame == self.glitch[0]):
                    m.d.comb += width.eq(table[phase] + 1)
            m.d.comb += self.pwm[s].eq(us < width)
        return m
