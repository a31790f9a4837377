"""Amaranth HDL: the gait sequencer and the 12-channel servo-PWM generator (``docs/hdl.md``)."""

from .sequencer import RawRom, Sequencer
from .servo_bank import ServoBank
from .timebase import Timebase
from .top import GaitController

__all__ = ["GaitController", "RawRom", "Sequencer", "ServoBank", "Timebase"]
