"""Fuzzing the ROM image readers (issue 16): random and mutated files in every format either read as an
image that plays, or raise :class:`InputError`; nothing else, and never slowly."""

import json

import pytest
from gaitkit.gait_compiler import FORMATS, compile_sequence, decode, decode_image, encode_image, play
from gaitkit.sim.errors import InputError
from gaitkit.sim.sequence import ActivationSequence

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

SEQUENCE = ActivationSequence((0x969,), (0x696,) * 17 + (0x969, 0x123))
#: Valid files of every format and layout, the seeds of the mutations.
VALID = {(fmt, rle): encode_image(compile_sequence(SEQUENCE, depth=64, rle=rle), fmt, version="fuzz")
         for fmt in FORMATS for rle in (False, True)}
#: Bounded: the whole fuzz file within a few seconds, each example well within its deadline.
FUZZ = settings(max_examples=150, deadline=1000, database=None, derandomize=True,
                suppress_health_check=[HealthCheck.too_slow])


def _read(data, fmt):
    """Decode as the ``decode`` command does; only InputError may come out."""
    try:
        image = decode_image(data, fmt, source="fuzz")
    except InputError as exc:
        assert "\n" not in exc.line()
        return
    sequence = decode(image.words, "fuzz")
    assert play(image, 40) == list(sequence.activations(40))


@st.composite
def mutated(draw):
    fmt, rle = draw(st.sampled_from(sorted(VALID)))
    data = bytearray(VALID[(fmt, rle)])
    for _ in range(draw(st.integers(1, 4))):
        kind = draw(st.sampled_from(["flip", "cut", "insert", "delete", "repeat"]))
        at = draw(st.integers(0, max(len(data) - 1, 0)))
        if kind == "flip" and data:
            data[at] = draw(st.integers(0, 255))
        elif kind == "cut":
            del data[at:]
        elif kind == "insert":
            data[at:at] = draw(st.binary(max_size=16))
        elif kind == "delete":
            del data[at:at + draw(st.integers(1, 8))]
        else:
            data[at:at] = data[at:at + 32] * draw(st.integers(1, 20))
    return bytes(data), fmt


@FUZZ
@given(st.binary(max_size=512), st.sampled_from(sorted(FORMATS)))
def test_random_bytes(data, fmt):
    _read(data, fmt)


@FUZZ
@given(mutated())
def test_mutated_images(case):
    _read(*case)


JSON_VALUES = st.recursive(st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=8)
                           | st.sampled_from([10 ** 12, 10 ** 7, -1, 0, 2 ** 63, "0xFFFF", "0x10000"]),
                           lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=4), inner,
                                                                                      max_size=4),
                           max_leaves=8)


@FUZZ
@given(st.data())
def test_mutated_manifests(data):
    manifest = json.loads(VALID[("json", data.draw(st.booleans()))])
    for _ in range(data.draw(st.integers(1, 3))):
        key = data.draw(st.sampled_from(sorted(manifest)))
        words = manifest.get("words")
        # An earlier mutation may have made "words" anything: only a list of objects has entries to edit.
        if (data.draw(st.booleans()) and key == "words" and isinstance(words, list) and words
                and all(isinstance(entry, dict) for entry in words)):
            index = data.draw(st.integers(0, len(words) - 1))
            field = data.draw(st.sampled_from(["word", "address", "note"]))
            manifest["words"][index][field] = data.draw(JSON_VALUES)
        elif data.draw(st.booleans()):
            del manifest[key]
        else:
            manifest[key] = data.draw(JSON_VALUES)
    _read(json.dumps(manifest).encode(), "json")
