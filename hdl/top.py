"""The top level: a sequencer, a servo bank and their shared timebase, for one robot, gait and clock."""

from amaranth.hdl import Module
from amaranth.lib import wiring
from amaranth.lib.wiring import Out
from gaitkit.gait_compiler import RomImage
from gaitkit.sim.activation import ACTIVATION_BITS
from gaitkit.sim.robot import Robot
from gaitkit.sim.servo import ACTIVATION_US, CYCLES_PER_STEP, SERVO_COUNT, servo_plan

from .sequencer import RawRom, Sequencer, check_words
from .servo_bank import ServoBank, check_plan
from .timebase import Timebase

__all__ = ["GaitController"]


class GaitController(wiring.Component):
    """Plays ``image`` on ``robot``'s twelve servos from a ``clock_hz`` clock (the ``sync`` domain), each
    activation held ``activation_us`` (100 ms by default, a whole number of 20 ms frames).

    Clock and reset are the ``sync`` domain's (``clk``, ``rst`` in Verilog). Timing and units:
    ``docs/hdl.md``; the exact numbers come from :func:`sim.servo.servo_plan` (``self.plan``).

    Members
    -------
    pwm : ``Out(SERVO_COUNT)``
        Servo ``s = 2 * leg + axis`` on bit ``s``, following activation bit ``11 - s``.
    activation : ``Out(ACTIVATION_BITS)``
        Only with ``debug``: the activation being held.
    address : ``Out(range(len(image.words)))``
        Only with ``debug``: the ROM word that activation came from.
    """

    def __init__(self, robot, image, clock_hz, *, cycles_per_step=CYCLES_PER_STEP, activation_us=ACTIVATION_US,
                 debug=True):
        if not isinstance(robot, Robot):
            raise TypeError(f"robot must be a sim.robot.Robot, got {robot!r}")
        if not isinstance(image, RomImage | RawRom):
            raise TypeError(f"image must be a gait_compiler.RomImage (or hdl.RawRom), got {image!r}")
        if not isinstance(debug, bool):
            raise TypeError(f"debug must be a bool, got {debug!r}")
        self.robot = robot
        self.image = image
        self.plan = servo_plan(robot, clock_hz, cycles_per_step, activation_us)
        self.debug = debug
        check_plan(self.plan)
        check_words(image.words, image.rle)
        signature = {"pwm": Out(SERVO_COUNT)}
        if debug:
            signature["activation"] = Out(ACTIVATION_BITS)
            signature["address"] = Out(range(len(image.words)))
        super().__init__(signature)

    def elaborate(self, platform):
        m = Module()
        plan = self.plan
        m.submodules.timebase = timebase = Timebase(plan.cycles_per_step, plan.frame_steps,
                                                    plan.frames_per_activation)
        m.submodules.bank = bank = ServoBank(plan)
        m.submodules.sequencer = sequencer = Sequencer(self.image.words, self.image.rle)
        m.d.comb += [
            timebase.run.eq(bank.ready),
            sequencer.advance.eq(timebase.activation_start),
            bank.activation.eq(sequencer.activation),
            bank.apply.eq(timebase.frame == 0),
            bank.slot.eq(timebase.slot),
            bank.next_slot.eq(timebase.next_slot),
            bank.frame_step.eq(timebase.frame_step),
            self.pwm.eq(bank.pwm),
        ]
        if self.debug:
            m.d.comb += [self.activation.eq(sequencer.activation), self.address.eq(sequencer.address)]
        return m
