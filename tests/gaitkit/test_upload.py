"""gaitkit upload / query through a real serial API (pyserial on a pseudo-terminal) against a board played by
the protocol's reference receiver, and their one-line failures with exit codes."""

import contextlib
import os
import threading
import time
import tty

import pytest
from gaitkit.gait_compiler import compile_sequence
from gaitkit.hdl import protocol as p
from gaitkit.sim.sequence import load_sequence

from tests.cli import GAITS, gaitkit


class FakeBoard:
    """A pty whose other end answers like a board (hdl.protocol.Receiver), switching an accepted image in
    after ``switch_s``; ``mode`` "silent" never answers, "refuse" corrupts every frame it reads."""

    def __init__(self, mode="ok", switch_s=0.05):
        self.master, self.slave = os.openpty()
        tty.setraw(self.slave)
        self.name = os.ttyname(self.slave)
        start = compile_sequence(load_sequence(GAITS / "ripple.json"))
        self.receiver = p.Receiver(start.words[:start.used], 256)
        self.mode = mode
        self.switch_s = switch_s
        self.received = bytearray()
        self.stop = False
        self.thread = threading.Thread(target=self._serve, daemon=True)
        self.thread.start()

    def _serve(self):
        import select

        switch_at = None
        while not self.stop:
            ready, _, _ = select.select([self.master], [], [], 0.01)
            if switch_at is not None and time.monotonic() >= switch_at:
                self.receiver.boundary()
                switch_at = None
            if not ready:
                continue
            try:
                data = os.read(self.master, 4096)
            except OSError:
                return
            self.received += data
            if self.mode == "silent":
                continue
            for byte in data:
                reply = self.receiver.byte(byte ^ (1 if self.mode == "refuse" else 0))
                if reply is not None:
                    os.write(self.master, reply.encode())
                    if reply.status.switching and switch_at is None:
                        switch_at = time.monotonic() + self.switch_s

    def close(self):
        self.stop = True
        self.thread.join()
        for fd in (self.master, self.slave):
            with contextlib.suppress(OSError):
                os.close(fd)


@pytest.fixture
def board(request):
    fake = FakeBoard(getattr(request, "param", "ok"))
    yield fake
    fake.close()


def test_upload_then_query(board):
    tripod = compile_sequence(load_sequence(GAITS / "tripod.json"))
    crc = p.image_crc(tripod.words[:tripod.used])
    result = gaitkit("upload", GAITS / "tripod.json", "--port", board.name)
    assert result.returncode == 0, result.stderr
    # The LOAD, then QUERYs until the board has switched (after 50 ms here), and one more.
    polls = bytes(board.received).count(p.frame(p.QUERY))
    assert polls >= 2
    assert result.stdout.splitlines()[-1] == (f"{board.name}: playing an image of {tripod.used} words, "
                                              f"CRC 0x{crc:04X}; {1 + polls} frames accepted, 0 rejected")
    assert bytes(board.received) == p.load_frame(tripod) + p.frame(p.QUERY) * polls
    result = gaitkit("query", "--port", board.name)
    assert result.returncode == 0
    assert f"CRC 0x{crc:04X}" in result.stdout and f"{2 + polls} frames accepted" in result.stdout


def test_dry_run_writes_the_frame(tmp_path):
    out = tmp_path / "frame.bin"
    result = gaitkit("upload", GAITS / "wave.json", "--rle", "--dry-run", "-o", out)
    assert result.returncode == 0
    assert out.read_bytes() == p.load_frame(compile_sequence(load_sequence(GAITS / "wave.json"), rle=True))


@pytest.mark.parametrize("board", ["silent"], indirect=True)
def test_a_board_that_does_not_answer_is_exit_4_after_retries(board):
    result = gaitkit("query", "--port", board.name, "--timeout", "0.05")
    assert result.returncode == 4
    assert result.stderr == f"gaitkit: error: {board.name}: QUERY: no reply within 0.05 s after 4 attempts\n"
    assert bytes(board.received) == p.frame(p.QUERY) * 4


@pytest.mark.parametrize("board", ["refuse"], indirect=True)
def test_a_nak_is_one_line_exit_4(board):
    result = gaitkit("upload", GAITS / "tripod.json", "--port", board.name, "--timeout", "0.2")
    assert result.returncode == 4
    # Every byte arrives with bit 0 flipped, so no sync is ever seen: no reply at all.
    assert result.stderr.count("\n") == 1 and "LOAD: no reply" in result.stderr


def test_missing_port_is_bad_input(tmp_path):
    result = gaitkit("query", "--port", tmp_path / "nothing")
    assert result.returncode == 2
    assert result.stderr.startswith(f"gaitkit: error: {tmp_path / 'nothing'}: --port: cannot open the serial port: ")
    assert result.stderr.count("\n") == 1
    result = gaitkit("upload", GAITS / "tripod.json")
    assert (result.returncode, result.stderr) == (
        2, "gaitkit: error: --port: missing: name the board's serial port (or use --dry-run -o FILE)\n")
