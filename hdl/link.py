"""The host end of the download line: send a frame over a serial port (pyserial) and wait for the reply,
with a timeout and up to :data:`RETRIES` retries. Frames and replies are :mod:`hdl.protocol`'s.

A port that cannot be opened is an :class:`~sim.errors.InputError` (the user named it); a board that never
answers, keeps answering garbage or refuses the frame is a :class:`~sim.errors.DeviceError`. Both are one
line; the CLI maps them to exit codes 2 and 4.
"""

import time

from gaitkit.sim.errors import DeviceError, InputError

from . import protocol as p

__all__ = ["RETRIES", "Link"]

#: Retries after the first attempt when no well-formed reply comes, or the line garbled the frame.
RETRIES = 3
#: NAK reasons that say the frame was damaged on the way, so sending it again may succeed.
_TRANSIENT = (p.BAD_CRC, p.TIMEOUT, p.BUSY)


class Link:
    """An open serial port to a board (or ``gaitkit sim-board``). ``timeout`` (seconds) is how long to wait
    for a reply after the frame has left; ``opener`` makes the port (``serial.serial_for_url``'s signature)."""

    def __init__(self, port, baud=115_200, timeout=1.0, retries=RETRIES, opener=None):
        import serial

        self.port_name = str(port)
        self.baud = baud
        self.timeout = timeout
        self.retries = retries
        opener = opener or serial.serial_for_url
        try:
            self.serial = opener(self.port_name, baudrate=baud, timeout=0.05, write_timeout=5)
        except (serial.SerialException, OSError, ValueError) as exc:
            raise InputError(self.port_name, "--port", f"cannot open the serial port: {_reason(exc)}") from None

    def close(self):
        self.serial.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def request(self, data, what):
        """Send ``data`` (one frame) and return the board's :class:`~hdl.protocol.Reply`; retried when no
        reply comes in time or the reply says the frame was garbled (bad CRC, timeout, busy)."""
        import serial

        problem = "no reply"
        for attempt in range(1 + self.retries):
            try:
                self.serial.reset_input_buffer()
                self.serial.write(data)
                self.serial.flush()
                reply = self._read_reply(time.monotonic() + self.timeout + 10 * len(data) / self.baud)
            except (serial.SerialException, OSError) as exc:
                raise DeviceError(f"{self.port_name}: {what}: the serial port failed: {_reason(exc)}") from None
            if reply is None:
                problem = f"no reply within {self.timeout:g} s"
                continue
            if reply.ok or reply.reason not in _TRANSIENT:
                return reply
            problem = reply.describe()
            if reply.reason == p.BUSY:
                time.sleep(0.1 * (attempt + 1))     # the previous image is switched in within one activation
        raise DeviceError(f"{self.port_name}: {what}: {problem} after {1 + self.retries} attempts")

    def _read_reply(self, deadline):
        """The first well-formed reply before ``deadline``, or None."""
        size = p.REPLY_LENGTH + 7
        buffer = bytearray()
        while time.monotonic() < deadline:
            buffer += self.serial.read(max(1, size - len(buffer)))
            start = buffer.find(bytes(p.SYNC))
            if start < 0:
                del buffer[:max(0, len(buffer) - 1)]
                continue
            del buffer[:start]
            if len(buffer) < size:
                continue
            try:
                return p.parse_reply(buffer[:size])
            except p.ProtocolError:
                del buffer[:1]      # a sync pattern inside garbage: look further on
        return None

    def query(self):
        """The board's :class:`~hdl.protocol.Status`."""
        return self.request(p.frame(p.QUERY), "QUERY").status

    def load(self, image, settle=2.0):
        """LOAD ``image``, then QUERY until it is switched in (within ``settle`` seconds); the status then.
        :class:`DeviceError` if the board refuses it or plays something else afterwards."""
        reply = self.request(p.load_frame(image), "LOAD")
        if not reply.ok:
            raise DeviceError(f"{self.port_name}: {reply.describe()}")
        expected = p.image_crc(image.words[:image.used])
        deadline = time.monotonic() + settle
        status = reply.status
        while status.switching and time.monotonic() < deadline:
            time.sleep(0.02)
            status = self.query()
        if not status.switching:
            # The board reads its status bytes as it sends them: a reply sent across the switch can mix the
            # old image's CRC with the new one's. No switch is pending any more, so this one is whole.
            status = self.query()
        if status.switching or status.image_crc != expected:
            raise DeviceError(f"{self.port_name}: LOAD acknowledged, but the board plays the image with CRC "
                              f"0x{status.image_crc:04X}, not 0x{expected:04X}")
        return status


def _reason(exc):
    text = str(exc) or type(exc).__name__
    return " ".join(text.split())
