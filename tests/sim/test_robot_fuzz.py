"""Fuzzing the robot loader (issue 16): mutated robot files either load as a robot the model can walk, or
raise :class:`InputError`; nothing else, and never slowly."""

import re
from importlib import resources

import pytest
from gaitkit.sim import batch
from gaitkit.sim.errors import InputError
from gaitkit.sim.model import distance
from gaitkit.sim.robot import load_robot
from gaitkit.sim.sequence import ActivationSequence

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

TEXT = resources.files("gaitkit.robots").joinpath("servobot.toml").read_text(encoding="utf-8")
#: Every "key = value" line of the bundled robot: the places values are mutated.
ASSIGNMENTS = [m.span(2) for m in re.finditer(r"^(\w+\s*=\s*)([^#\n]+)", TEXT, re.MULTILINE)]
TRIPOD = ActivationSequence((), (0x969, 0x696))
FUZZ = settings(max_examples=150, deadline=1000, database=None, derandomize=True,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])

VALUES = st.one_of(
    st.integers(), st.integers(-10 ** 30, 10 ** 30), st.floats(allow_nan=False).map(repr),
    st.sampled_from(["inf", "nan", "-inf", "true", '"x"', "[]", "[1, 2, 3]", "{}", "9" * 5000, "[" * 3000,
                     "99999999999999999999999", "-0", "0x7FFFFFFFFFFFFFFF", "1e400", "[99999999999999999999999, 0]"]),
    st.text(max_size=12),
)


def _load(tmp_path, text):
    path = tmp_path / "robot.toml"
    path.write_bytes(text.encode("utf-8", "surrogatepass") if isinstance(text, str) else text)
    try:
        robot = load_robot(path)
    except InputError as exc:
        assert "\n" not in exc.line()
        return
    # Loaded values never overflow the model, exact or in 64-bit arrays (compare and evolve use those).
    assert isinstance(distance(robot, TRIPOD, 20), int)
    batch.total_movement(robot, batch.expand([TRIPOD], 20))


@FUZZ
@given(st.lists(st.tuples(st.sampled_from(ASSIGNMENTS), VALUES), min_size=1, max_size=3))
def test_mutated_values(tmp_path, changes):
    text = TEXT
    for (start, end), value in sorted(changes, key=lambda c: -c[0][0]):
        text = text[:start] + str(value) + text[end:]
    _load(tmp_path, text)


@FUZZ
@given(st.integers(0, len(TEXT)), st.integers(0, 64), st.binary(max_size=32))
def test_mutated_bytes(tmp_path, at, cut, insert):
    _load(tmp_path, TEXT.encode()[:at] + insert + TEXT.encode()[at + cut:])


@FUZZ
@given(st.binary(max_size=256))
def test_random_bytes(tmp_path, data):
    _load(tmp_path, data)
