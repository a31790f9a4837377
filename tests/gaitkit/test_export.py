"""``gaitkit export`` end to end: files for both controllers, and the SSC-32 stream read back from a pty."""

import os
import re
import threading
import time

from gaitkit.sim.robot import default_robot
from gaitkit.sim.sequence import load_sequence

from tests.cli import GAITS, gaitkit
from tests.gait_compiler.test_servo_export import by_servo, expected


def test_files_for_both_controllers(tmp_path):
    ssc32, maestro = tmp_path / "gait.ssc", tmp_path / "gait.txt"
    first = gaitkit("export", GAITS / "wave.json", "--to", "ssc32", "-o", ssc32, "--activations", 12)
    second = gaitkit("export", GAITS / "wave.json", "--to", "maestro", "-o", maestro)
    assert first.returncode == 0 and second.returncode == 0, first.stderr + second.stderr
    assert ssc32.read_bytes().count(b"\r") == 13 and b"\n" not in ssc32.read_bytes()
    script = maestro.read_text()
    assert script.startswith("# wave.json on ServoBot (nominal)") and "\nbegin\n" in script and script.endswith(
        "repeat\n")


def test_ssc32_stream_read_back_from_a_pty_equals_the_trace():
    master, slave = os.openpty()
    received = bytearray()

    def read():
        deadline = time.monotonic() + 30
        while received.count(b"\r") < 6 and time.monotonic() < deadline:
            received.extend(os.read(master, 4096))

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    started = time.monotonic()
    result = gaitkit("export", GAITS / "tripod.json", "--to", "ssc32", "--port", os.ttyname(slave),
                     "--activations", 5)
    elapsed = time.monotonic() - started
    reader.join(30)
    os.close(slave)
    os.close(master)
    assert result.returncode == 0, result.stderr
    assert "sent 6 lines" in result.stdout
    assert elapsed >= 0.5      # real time: five activations of 100 ms after the start posture
    robot = default_robot()
    lines = received.decode("ascii").split("\r")[:6]
    got = [by_servo(robot, {int(c): int(w) for c, w in re.findall(r"#(\d+)P(\d+)", line)}) for line in lines]
    assert got == expected(robot, load_sequence(GAITS / "tripod.json"), 5)


def test_bad_requests_are_one_line_exit_2(tmp_path):
    robot = tmp_path / "r.toml"
    robot.write_text((GAITS.parent.parent / "robots" / "servobot.toml").read_text()
                     + "\n[servo_controller]\nchannels = [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 30]\n")
    cases = [
        (["--to", "ssc32"], "give exactly one of -o FILE and --port PORT"),
        (["--to", "maestro", "--port", "/dev/null"], "streaming is for the SSC-32"),
        (["--to", "maestro", "-o", tmp_path / "m.txt", "--activations", 3], "a Maestro script loops forever"),
        (["--to", "maestro", "-o", tmp_path / "m.txt", "--robot", robot], "servo_controller.channels"),
        (["--to", "ssc32", "--port", tmp_path / "no-such-port"],
         f"gaitkit: error: {tmp_path / 'no-such-port'}: --port: cannot open the serial port"),
    ]
    for args, words in cases:
        result = gaitkit("export", GAITS / "tripod.json", *args)
        assert result.returncode == 2 and words in result.stderr and result.stderr.count("\n") == 1, (args, result)
    assert not (tmp_path / "m.txt").exists()
