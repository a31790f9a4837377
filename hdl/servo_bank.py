"""The 12-channel servo bank: a serial update engine for the positions and a serial PWM comparator.

Per servo the bank keeps ``q`` (see :mod:`sim.servo`) in one block RAM and the pulse width ``q >> shift``
in another; a read-only block RAM holds, per servo and activation bit, the step ``delta``, the clamp
threshold ``thr``, the clamp value ``bound`` and its polarity ``pol``. Updating one servo is

    sat = (q >= thr) == pol;   q' = bound if sat else q + delta          (mod 2**q_bits)

which is ``min(q + inc, top)`` toward the long-pulse end (``thr = top - inc``, ``pol = 1``) and
``max(q - dec, bottom)`` toward the short-pulse end (``thr = bottom + dec + 1``, ``pol = 0``). A third
entry per servo (``thr = 0``, ``pol = 1``, ``bound`` = start) writes the start posture after reset, as block
RAM contents survive a reset.

The comparator shares one ``frame_step < width`` comparison among the channels: in cycle ``c`` of every
step it updates ``pwm[c]``. Pulse widths are therefore exact multiples of a step, channel ``c`` lagging
channel 0 by ``c`` cycles. The engine runs in the dead time of a frame, from step ``max_width`` on, when
every output is low whatever the widths, so new widths first show in the next frame and no pulse is cut.
"""

from amaranth.hdl import Cat, Module, Mux, Signal
from amaranth.lib import memory, wiring
from amaranth.lib.wiring import In, Out
from gaitkit.sim.activation import ACTIVATION_BITS
from gaitkit.sim.servo import SERVO_COUNT, ServoPlan, activation_bit

__all__ = ["ENGINE_CYCLES", "ServoBank", "check_plan", "constant_words"]

#: Cycles the update engine spends per servo (read, compute, write).
_PHASES = 3
#: Cycles of one full update pass over the twelve servos.
ENGINE_CYCLES = _PHASES * SERVO_COUNT
#: Constant-table entries per servo: activation bit 0, bit 1, start posture, unused.
_ENTRIES = 4
_INIT_ENTRY = 2
#: Servo-indexed memories are padded to a power of two so any 4-bit address reads defined contents.
_DEPTH = 16


def _entry(plan, calibration, select):
    """``(delta, thr, bound, pol)`` of one servo for activation bit ``select`` (or the start entry)."""
    mask = (1 << plan.q_bits) - 1
    bottom, top = calibration.q(0), calibration.q(calibration.throw)
    if select == _INIT_ENTRY:
        return 0, 0, calibration.q(calibration.start), 1
    if select ^ calibration.inverted:
        inc = calibration.rate_high * calibration.scale
        return inc, top - inc, top, 1
    dec = calibration.rate_low * calibration.scale
    return -dec & mask, bottom + dec + 1, bottom, 0


def constant_words(plan):
    """The constant table's words, ``delta | thr << Q | bound << 2Q | pol << 3Q``, at ``4 * servo + select``."""
    q = plan.q_bits
    words = []
    for calibration in plan.servos:
        for select in range(_ENTRIES):
            if select > _INIT_ENTRY:
                words.append(0)
                continue
            delta, thr, bound, pol = _entry(plan, calibration, select)
            words.append(delta | thr << q | bound << 2 * q | pol << 3 * q)
    return words


def check_plan(plan):
    """``TypeError``/``ValueError`` unless a :class:`ServoBank` can be built for ``plan``."""
    if not isinstance(plan, ServoPlan):
        raise TypeError(f"plan must be a sim.servo.ServoPlan, got {plan!r}")
    engine_steps = -(-ENGINE_CYCLES // plan.cycles_per_step)
    if plan.max_width + engine_steps + 1 > plan.frame_steps:
        raise ValueError(f"no dead time left for pulses up to {plan.max_width} steps and a {engine_steps}-step "
                         f"update, frame_steps={plan.frame_steps}")


class ServoBank(wiring.Component):
    """Twelve servo positions and their PWM outputs, for one :class:`sim.servo.ServoPlan`.

    Members
    -------
    activation : ``In(ACTIVATION_BITS)``
        The activation to apply, from the sequencer; servo ``s`` follows bit ``11 - s``.
    apply : ``In(1)``
        High during a frame: apply ``activation`` in that frame's dead time.
    slot : ``In(range(plan.cycles_per_step))``
        The cycle within a step, from a :class:`hdl.timebase.Timebase`.
    next_slot : ``In(range(plan.cycles_per_step))``
        The timebase's ``slot`` of the next cycle.
    frame_step : ``In(range(plan.frame_steps))``
        The step within a frame, from the timebase.
    pwm : ``Out(SERVO_COUNT)``
        Servo ``s``'s pulse on bit ``s``.
    ready : ``Out(1)``
        Rises once the start posture is written after reset; until then every output is low (run the
        timebase from it).
    """

    def __init__(self, plan):
        check_plan(plan)
        self.plan = plan
        self.dead_step = plan.max_width
        qb = plan.q_bits
        #: The memories' contents (testbenches may read them): per-servo constants, ``q``, widths in steps.
        self.constants = memory.MemoryData(shape=3 * qb + 1, depth=_ENTRIES * SERVO_COUNT,
                                           init=constant_words(plan))
        self.positions = memory.MemoryData(shape=qb, depth=_DEPTH, init=[])
        self.widths = memory.MemoryData(shape=plan.width_bits, depth=_DEPTH, init=[])
        super().__init__({
            "activation": In(ACTIVATION_BITS),
            "apply": In(1),
            "slot": In(range(plan.cycles_per_step)),
            "next_slot": In(range(plan.cycles_per_step)),
            "frame_step": In(range(plan.frame_steps)),
            "pwm": Out(SERVO_COUNT),
            "ready": Out(1),
        })

    def elaborate(self, platform):
        plan = self.plan
        qb = plan.q_bits
        m = Module()
        # Left alone, yosys would build the read-only table from logic cells.
        m.submodules.constants = constants = memory.Memory(data=self.constants, attrs={"ram_style": "block"})
        m.submodules.positions = positions = memory.Memory(data=self.positions)
        m.submodules.widths = widths = memory.Memory(data=self.widths)
        const_rd = constants.read_port()
        q_rd, q_wr = positions.read_port(), positions.write_port()
        w_rd, w_wr = widths.read_port(), widths.write_port()

        # Update engine.
        servo = Signal(range(SERVO_COUNT))
        phase = Signal(range(_PHASES))
        busy = Signal(init=1)
        init = Signal(init=1)
        result = Signal(qb)
        bits = Cat(*(self.activation[activation_bit(s)] for s in range(SERVO_COUNT)))
        select = Mux(init, _INIT_ENTRY, bits.bit_select(servo, 1))
        delta, thr, bound, pol = (const_rd.data[0:qb], const_rd.data[qb:2 * qb],
                                  const_rd.data[2 * qb:3 * qb], const_rd.data[3 * qb])
        m.d.comb += [
            const_rd.addr.eq(Cat(select[:2], servo)),
            q_rd.addr.eq(servo),
            q_wr.addr.eq(servo),
            w_wr.addr.eq(servo),
            q_wr.data.eq(result),
            # Never read where the same cycle writes: spares yosys emulating read-first block RAM.
            q_rd.en.eq(~q_wr.en),
            w_rd.en.eq(~w_wr.en),
            w_wr.data.eq(result[plan.shift:]),
        ]
        with m.If(busy):
            m.d.sync += phase.eq(phase + 1)
            with m.If(phase == 1):
                saturate = (q_rd.data >= thr) == pol
                m.d.sync += result.eq(Mux(saturate, bound, q_rd.data + delta))
            with m.Elif(phase == 2):
                m.d.comb += [q_wr.en.eq(1), w_wr.en.eq(1)]
                m.d.sync += [phase.eq(0), servo.eq(servo + 1)]
                with m.If(servo == SERVO_COUNT - 1):
                    m.d.sync += [servo.eq(0), busy.eq(0), init.eq(0), self.ready.eq(1)]
        with m.Elif(self.ready & self.apply & (self.frame_step == self.dead_step) & (self.slot == 0)):
            m.d.sync += busy.eq(1)

        # PWM comparator: the width of channel c is read in cycle c - 1 and compared in cycle c.
        m.d.comb += w_rd.addr.eq(self.next_slot)
        high = self.ready & (self.frame_step < w_rd.data)
        for channel in range(SERVO_COUNT):
            with m.If(self.slot == channel):
                m.d.sync += self.pwm[channel].eq(high)
        return m
