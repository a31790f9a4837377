"""The shared timebase: cycle slot within a pulse step, step within a PWM frame, frame within an activation."""

from amaranth.hdl import Module, Signal
from amaranth.lib import wiring
from amaranth.lib.wiring import In, Out
from gaitkit.sim.servo import check_count

__all__ = ["Timebase"]


class Timebase(wiring.Component):
    """Three cascaded counters that stand still at zero while ``run`` is low.

    Members
    -------
    run : ``In(1)``
        Count while high; every counter stays at zero while low.
    slot : ``Out(range(cycles_per_step))``
        The cycle within a step.
    next_slot : ``Out(range(cycles_per_step))``
        The value ``slot`` takes at the next cycle (for memories with one cycle of read latency).
    frame_step : ``Out(range(frame_steps))``
        The step within a frame.
    frame : ``Out(range(frames_per_activation))``
        The frame within an activation.
    activation_start : ``Out(1)``
        High for the first cycle of every activation, including the first cycle ``run`` is high.
    """

    def __init__(self, cycles_per_step, frame_steps, frames_per_activation):
        check_count("cycles_per_step", cycles_per_step, 2)
        check_count("frame_steps", frame_steps, 2)
        check_count("frames_per_activation", frames_per_activation)
        self.cycles_per_step = cycles_per_step
        self.frame_steps = frame_steps
        self.frames_per_activation = frames_per_activation
        super().__init__({
            "run": In(1),
            "slot": Out(range(cycles_per_step)),
            "next_slot": Out(range(cycles_per_step)),
            "frame_step": Out(range(frame_steps)),
            "frame": Out(range(frames_per_activation)),
            "activation_start": Out(1),
        })

    def elaborate(self, platform):
        m = Module()
        last_slot = self.slot == self.cycles_per_step - 1
        last_step = self.frame_step == self.frame_steps - 1
        last_frame = self.frame == self.frames_per_activation - 1
        # Whether every counter is at zero, kept in a register of its own: comparing the 22 counter bits with
        # zero took three LUT levels at the head of the iCEBreaker build's critical path (activation_start
        # into the sequencer's switch and the description memory's read address). While counting, all
        # three wrap to zero together exactly when all are at their last value; while not, they stand still.
        at_zero = Signal(init=1)
        with m.If(self.run):
            m.d.sync += at_zero.eq(last_slot & last_step & last_frame)
        m.d.comb += [
            self.next_slot.eq(0),
            self.activation_start.eq(self.run & at_zero),
        ]
        with m.If(self.run & ~last_slot):
            m.d.comb += self.next_slot.eq(self.slot + 1)
        with m.If(self.run):
            m.d.sync += self.slot.eq(self.next_slot)
            with m.If(last_slot):
                m.d.sync += self.frame_step.eq(self.frame_step + 1)
                with m.If(last_step):
                    m.d.sync += self.frame_step.eq(0)
                    m.d.sync += self.frame.eq(self.frame + 1)
                    with m.If(last_frame):
                        m.d.sync += self.frame.eq(0)
        return m
