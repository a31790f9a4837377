"""The top level: a sequencer, a servo bank and their shared timebase, for one robot, gait and clock."""

from amaranth.hdl import ClockDomain, ClockSignal, DomainRenamer, Module, ResetSignal, Signal
from amaranth.lib import wiring
from amaranth.lib.wiring import Out
from gaitkit.gait_compiler import RomImage
from gaitkit.sim.activation import ACTIVATION_BITS
from gaitkit.sim.robot import Robot
from gaitkit.sim.servo import ACTIVATION_US, CYCLES_PER_STEP, SERVO_COUNT, check_count, servo_plan

from .loader import Loader
from .sequencer import RawRom, Sequencer, check_words
from .servo_bank import ServoBank, check_plan
from .timebase import Timebase
from .uart import DEFAULT_BAUD, UartRx, UartTx, divisor

#: A frame stalled this long between two bytes is refused (TIMEOUT): ages at 115200 baud (a byte is 87 us),
#: and short enough that a host retrying after its own timeout finds the parser hunting again.
BYTE_TIMEOUT_US = 20_000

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
    rx : ``In(1, init=1)``
        Only with ``loader``: the download line's receive pin (8N1 at ``baud``, idle high).
    tx : ``Out(1, init=1)``
        Only with ``loader``: the download line's transmit pin.
    image_crc : ``Out(16)``
        Only with ``loader`` and ``debug``: the running image's CRC (:func:`hdl.protocol.image_crc`).

    With ``loader`` the gait memory is double-buffered and a gait can be downloaded to the running
    controller (``docs/download.md``): :class:`hdl.uart.UartRx`/:class:`~hdl.uart.UartTx`, an
    :class:`hdl.loader.Loader` and a loadable :class:`hdl.sequencer.Sequencer`. While the sequencer is
    held (HOLD) no activation is applied, so the posture stays.
    """

    def __init__(self, robot, image, clock_hz, *, cycles_per_step=CYCLES_PER_STEP, activation_us=ACTIVATION_US,
                 debug=True, loader=False, baud=DEFAULT_BAUD, byte_timeout_us=BYTE_TIMEOUT_US):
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
        if not isinstance(loader, bool):
            raise TypeError(f"loader must be a bool, got {loader!r}")
        self.loader = loader
        signature = {"pwm": Out(SERVO_COUNT)}
        if debug:
            signature["activation"] = Out(ACTIVATION_BITS)
            signature["address"] = Out(range(len(image.words)))
        if loader:
            self.baud = baud
            self.bit_cycles = divisor(self.plan.clock_hz, baud)
            check_count("byte_timeout_us", byte_timeout_us)
            self.timeout_cycles = max(2, round(byte_timeout_us * self.plan.clock_hz / 1_000_000))
            if self.timeout_cycles < 20 * self.bit_cycles:
                raise ValueError(f"byte_timeout_us must be at least two characters long, got {byte_timeout_us!r}")
            signature.update({"rx": wiring.In(1, init=1), "tx": Out(1, init=1)})
            if debug:
                signature["image_crc"] = Out(16)
        super().__init__(signature)

    def elaborate(self, platform):
        m = Module()
        plan = self.plan
        # Everything runs in "core": the sync clock, and a reset that waits for a quiet moment, so that a
        # reset never cuts a pulse short (a servo given a pulse under its calibrated minimum may slam into
        # its end stop). rst taken mid-pulse is remembered and applied in the frame's dead time, after every
        # pulse has ended and before the next frame's begin; held while rst stays high; released at once.
        m.domains.core = ClockDomain("core", local=True)
        core = DomainRenamer("core")
        timebase = Timebase(plan.cycles_per_step, plan.frame_steps, plan.frames_per_activation)
        bank = ServoBank(plan)
        sequencer = Sequencer(self.image.words, self.image.rle, loadable=self.loader)
        m.submodules.timebase = core(timebase)
        m.submodules.bank = core(bank)
        m.submodules.sequencer = core(sequencer)
        requested = Signal(reset_less=True)     # rst came while a pulse could be high
        applying = Signal(reset_less=True)      # the reset is being applied (rst still high)
        # Dead time: from the step after the longest pulse to the frame's last step (equalities, no carry chains).
        dead = Signal()
        with m.If(timebase.frame_step == plan.max_width + 1):
            m.d.core += dead.eq(1)
        with m.If(timebase.frame_step == plan.frame_steps - 1):
            m.d.core += dead.eq(0)
        quiet = ~bank.ready | dead
        rst = ResetSignal("sync")
        core_rst = Signal()
        m.d.comb += [
            ClockSignal("core").eq(ClockSignal("sync")),
            core_rst.eq((rst | requested) & (quiet | applying)),
            ResetSignal("core").eq(core_rst),
        ]
        m.d.core += [applying.eq(core_rst & rst), requested.eq((requested | rst) & ~core_rst)]
        held = sequencer.held if self.loader else 0
        m.d.comb += [
            timebase.run.eq(bank.ready),
            sequencer.advance.eq(timebase.activation_start),
            bank.activation.eq(sequencer.activation),
            bank.apply.eq((timebase.frame == 0) & ~held),
            bank.slot.eq(timebase.slot),
            bank.next_slot.eq(timebase.next_slot),
            bank.frame_step.eq(timebase.frame_step),
            self.pwm.eq(bank.pwm),
        ]
        if self.debug:
            m.d.comb += [self.activation.eq(sequencer.activation), self.address.eq(sequencer.address)]
        if self.loader:
            self._loader(m, sequencer, core)
        return m

    def _loader(self, m, sequencer, core):
        rx, tx = UartRx(self.bit_cycles), UartTx(self.bit_cycles)
        loader = Loader(len(self.image.words), self.timeout_cycles)
        m.submodules.uart_rx, m.submodules.uart_tx, m.submodules.loader = core(rx), core(tx), core(loader)
        m.d.comb += [
            rx.rx.eq(self.rx), self.tx.eq(tx.tx),
            loader.rx_data.eq(rx.data), loader.rx_valid.eq(rx.valid),
            tx.data.eq(loader.tx_data), tx.valid.eq(loader.tx_valid), loader.tx_ready.eq(tx.ready),
        ]
        for name in ("write_addr", "write_data", "write_en", "load", "load_words", "load_crc", "load_rle", "hold",
                     "run"):
            m.d.comb += getattr(sequencer, name).eq(getattr(loader, name))
        for name in ("image_words", "image_crc", "switching", "held"):
            m.d.comb += getattr(loader, name).eq(getattr(sequencer, name))
        if self.debug:
            m.d.comb += self.image_crc.eq(sequencer.image_crc)
