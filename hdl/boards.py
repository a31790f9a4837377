"""Board targets: which amaranth-boards platform, which pins carry the 12 servos, the reset and the heartbeat.

Each board is a declarative :class:`Board` record, like amaranth-boards' own platforms: the servo pins are
``(connector, number, pin)`` triples on the board's PMOD (and, where one PMOD is not enough, header)
connectors, added to the platform with ``platform.add_resources``. Servo ``s`` is bit ``s`` of the
controller's ``pwm`` output, ``s = 2 * leg + axis`` (axis 0 vertical, 1 horizontal). PMOD pins 5, 6, 11
and 12 are power and never used.
"""

from dataclasses import dataclass

from amaranth.build import Attrs, Pins, Resource, Subsignal
from amaranth.hdl import ClockSignal, Instance, Module, ResetSignal, Signal
from amaranth.lib import io, wiring
from amaranth_boards.icebreaker import ICEBreakerPlatform
from amaranth_boards.icestick import ICEStickPlatform
from gaitkit.sim.activation import AXES, LEG_LABELS
from gaitkit.sim.servo import SERVO_COUNT, check_count

__all__ = ["BOARDS", "Board", "BoardTop", "Heartbeat", "board_by_name", "line_resource", "make_platform", "pinout",
           "pinout_markdown"]

_PMOD_SIGNAL_PINS = (1, 2, 3, 4, 7, 8, 9, 10)


class ICEBreakerServoPlatform(ICEBreakerPlatform):
    """The iCEBreaker with its user button (BTN_N) as the reset, ORed with the power-on reset."""

    default_rst = "button"


class ICEStickServoPlatform(ICEStickPlatform):
    """The iCEstick: it has no button, so only the platform's power-on reset resets the controller."""


@dataclass(frozen=True)
class Board:
    """One board target: its platform and where the servos, the reset and the heartbeat LED are."""

    name: str                   #: the ``--board`` name
    title: str                  #: human name, with the FPGA
    platform: type              #: the amaranth-boards platform class (subclassed for the reset)
    servo_pins: tuple           #: 12 ``(connector, number, pin)`` triples, servo order
    heartbeat: tuple            #: ``(resource, number)`` of the heartbeat LED
    reset: str                  #: where the reset comes from, for the docs
    programmer: tuple           #: programmer commands tried in order, e.g. ``("iceprog",)``
    connector_labels: tuple = ()  #: ``((connector, number), silkscreen label)`` pairs, for the docs

    def __post_init__(self):
        if len(self.servo_pins) != SERVO_COUNT:
            raise ValueError(f"a board needs {SERVO_COUNT} servo pins, got {len(self.servo_pins)}")
        if len(set(self.servo_pins)) != SERVO_COUNT:
            raise ValueError(f"servo pins must be distinct, got {self.servo_pins!r}")
        for connector, _, pin in self.servo_pins:
            if connector == "pmod" and pin not in _PMOD_SIGNAL_PINS:
                raise ValueError(f"PMOD pins 5, 6, 11 and 12 are power, got pin {pin}")

    @property
    def clock_hz(self):
        """The board's default clock frequency in Hz (12 MHz on both iCE40 boards)."""
        return int(self.platform().default_clk_frequency)

    def servo_resources(self):
        """One single-pin output ``Resource("servo", s)`` per servo."""
        return [Resource("servo", s, Pins(str(pin), dir="o", conn=(connector, number)),
                         Attrs(IO_STANDARD="SB_LVCMOS"))
                for s, (connector, number, pin) in enumerate(self.servo_pins)]


def _pmod(number, pins=_PMOD_SIGNAL_PINS):
    return tuple(("pmod", number, pin) for pin in pins)


BOARDS = {
    "icebreaker": Board(
        name="icebreaker", title="1BitSquared iCEBreaker (iCE40UP5K-SG48)", platform=ICEBreakerServoPlatform,
        servo_pins=_pmod(0) + _pmod(1, (1, 2, 3, 4)),
        heartbeat=("led_g", 0), reset="user button BTN_N (pin 10), ORed with the power-on reset",
        programmer=("iceprog", "openFPGALoader"),
        connector_labels=((("pmod", 0), "PMOD1A"), (("pmod", 1), "PMOD1B"))),
    "icestick": Board(
        name="icestick", title="Lattice iCEstick (iCE40HX1K-TQ144)", platform=ICEStickServoPlatform,
        servo_pins=_pmod(0) + tuple(("j", 3, pin) for pin in (3, 4, 5, 6)),
        heartbeat=("led", 4), reset="power-on reset only (the board has no button)",
        programmer=("iceprog", "openFPGALoader"),
        connector_labels=((("pmod", 0), "J2 (PMOD)"), (("j", 3), "J3"))),
}


def board_by_name(name):
    """The :class:`Board` called ``name``; ``ValueError`` naming the known boards otherwise."""
    try:
        return BOARDS[name]
    except KeyError:
        raise ValueError(f"unknown board (known: {', '.join(sorted(BOARDS))}), got {name!r}") from None


def line_resource(platform):
    """``Resource("line", 0)``: the rx and tx pins of the platform's ``uart`` resource (the FTDI serial port)
    alone, so the download line takes two I/O pins, not the seven of the iCEstick's full RS-232 set."""
    uart = platform.resources["uart", 0]
    subsignals = [Subsignal(s.name, *s.ios, *([s.attrs] if s.attrs else [])) for s in uart.ios
                  if s.name in ("rx", "tx")]
    return Resource("line", 0, *subsignals, uart.attrs)


def make_platform(board):
    """A fresh platform instance for ``board`` with the servo and download-line resources added."""
    platform = board.platform()
    platform.add_resources([*board.servo_resources(), line_resource(platform)])
    return platform


def pinout(board):
    """The servo pinout as rows: servo, leg, label, axis, connector, connector pin, FPGA package pin."""
    platform = board.platform()
    labels = dict(board.connector_labels)
    rows = []
    for servo, (connector, number, pin) in enumerate(board.servo_pins):
        leg, axis = divmod(servo, 2)
        rows.append({
            "servo": servo, "leg": leg, "label": LEG_LABELS[leg], "axis": AXES[axis],
            "connector": labels.get((connector, number), f"{connector} {number}"), "pin": pin,
            "fpga_pin": platform.connectors[connector, number].mapping[str(pin)],
        })
    return rows


def pinout_markdown(board):
    """The pinout table of ``board`` as Markdown (docs/fpga.md holds these, a test keeps them in step)."""
    lines = ["| servo | leg | axis | connector | pin | FPGA pin |", "|---|---|---|---|---|---|"]
    for row in pinout(board):
        lines.append(f"| {row['servo']} | {row['leg']} ({row['label']}) | {row['axis']} | {row['connector']} "
                     f"| {row['pin']} | {row['fpga_pin']} |")
    return "\n".join(lines)


class Heartbeat(wiring.Component):
    """A blinking LED that shows the PWM frames are running: it counts the rising edges of one servo's
    pulses (50 per second) in a ``bits``-bit counter and shows its top bit, a blink about every 1.3 s.
    Six flip-flops and a few LUTs, where a free-running one-second counter would take some 24 logic cells
    of a 300-cell budget.

    Members
    -------
    pulse : ``In(1)``
        One servo's PWM output.
    led : ``Out(1)``
        The counter's top bit.
    """

    pulse: wiring.In(1)
    led: wiring.Out(1)

    def __init__(self, bits=6):
        check_count("bits", bits)
        self.bits = bits
        super().__init__()

    def elaborate(self, platform):
        m = Module()
        last = Signal()
        count = Signal(self.bits)
        m.d.sync += last.eq(self.pulse)
        with m.If(self.pulse & ~last):
            m.d.sync += count.eq(count + 1)
        m.d.comb += self.led.eq(count[-1])
        return m


class BoardTop(wiring.Component):
    """The board-level top: the controller, its 12 ``pwm`` bits on the servo pins, and a heartbeat LED
    driven by servo 0's frames; a controller with the download line (``rx`` and ``tx`` ports) gets the
    board's FTDI serial port.

    ``controller`` is any component with a ``pwm`` output of 12 bits in the ``sync`` domain; the platform
    makes that domain from the board clock, its power-on reset and (where the board has one) the reset
    button. With ``verilog`` (a string: the controller as a Verilog module ``verilog_name`` with ports
    ``clk``, ``rst`` and ``pwm``, e.g. from :func:`amaranth.back.verilog.convert`), the build synthesises that
    text instead of elaborating the controller again: the same text :mod:`hdl.cxxrtl` simulates.

    It has no ports of its own: it requests the board's pins from the platform.
    """

    def __init__(self, board, controller, *, verilog=None, verilog_name="gait_top"):
        if not isinstance(board, Board):
            raise TypeError(f"board must be a Board, got {board!r}")
        if not isinstance(controller, wiring.Component):
            raise TypeError(f"controller must be a wiring.Component, got {controller!r}")
        if "pwm" not in controller.signature.members or len(controller.pwm) != SERVO_COUNT:
            raise ValueError(f"controller needs a {SERVO_COUNT}-bit pwm output, got {controller!r}")
        if not isinstance(verilog_name, str):
            raise TypeError(f"verilog_name must be a str, got {verilog_name!r}")
        if verilog is not None and not isinstance(verilog, str):
            raise TypeError(f"verilog must be a str, got {verilog!r}")
        if verilog is not None and f"module {verilog_name}(" not in verilog:
            raise ValueError(f"verilog must define module {verilog_name}, got {verilog[:60]!r}")
        self.board = board
        self.controller = controller
        self.verilog = verilog
        self.verilog_name = verilog_name
        super().__init__({})

    def elaborate(self, platform):
        m = Module()
        line = "rx" in self.controller.signature.members     # a controller with the download line
        if self.verilog is None:
            m.submodules.controller = self.controller
            pwm = self.controller.pwm
            if line:
                rx, tx = self.controller.rx, self.controller.tx
        else:
            platform.add_file(f"{self.verilog_name}.v", self.verilog)
            pwm = Signal(SERVO_COUNT)
            ports = {"i_clk": ClockSignal("sync"), "i_rst": ResetSignal("sync"), "o_pwm": pwm}
            if line:
                rx, tx = Signal(init=1), Signal(init=1)
                ports.update(i_rx=rx, o_tx=tx)
            m.submodules.controller = Instance(self.verilog_name, **ports)
        if line:
            # The board's FTDI serial port: amaranth-boards' "uart" resource on both boards.
            uart = platform.request("line", 0, dir={"rx": "-", "tx": "-"})
            m.submodules.uart_rx = rx_buffer = io.Buffer("i", uart.rx)
            m.submodules.uart_tx = tx_buffer = io.Buffer("o", uart.tx)
            m.d.comb += [rx.eq(rx_buffer.i), tx_buffer.o.eq(tx)]
        for servo in range(SERVO_COUNT):
            m.submodules[f"servo_{servo}"] = pin = io.Buffer("o", platform.request("servo", servo, dir="-"))
            m.d.comb += pin.o.eq(pwm[servo])
        m.submodules.heartbeat = heartbeat = Heartbeat()
        m.d.comb += heartbeat.pulse.eq(pwm[0])
        led = platform.request(*self.board.heartbeat, dir="-")
        m.submodules.heartbeat_led = led_buffer = io.Buffer("o", led)
        m.d.comb += led_buffer.o.eq(heartbeat.led)
        return m
