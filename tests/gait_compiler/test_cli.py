"""``gaitkit compile`` and ``gaitkit decode`` end to end, through subprocesses."""

import hashlib
import json

import pytest
from gaitkit.sim.sequence import load_sequence

from tests.cli import GAITS, gaitkit


def _played(result):
    return [int(line, 16) for line in result.stdout.split()]


@pytest.mark.parametrize("rle", [False, True])
def test_compile_every_format_then_decode_plays_the_gait(tmp_path, rle):
    gait = GAITS / "wave.json"
    sequence = load_sequence(gait)
    for suffix in (".hex", ".bin", ".ihex", ".json"):
        out = tmp_path / f"wave{suffix}"
        result = gaitkit("compile", gait, "-o", out, *(["--rle"] if rle else []))
        assert result.returncode == 0, result.stderr
        assert "of 256 words" in result.stdout
        assert ("RLE saves 14 of the plain layout's 24 words" in result.stdout) == rle
        decoded = gaitkit("decode", out, "--count", 50)
        assert decoded.returncode == 0, decoded.stderr
        assert _played(decoded) == sequence.activations(50)
    manifest = json.loads((tmp_path / "wave.json").read_text())
    assert manifest["source_digest"] == hashlib.sha256(gait.read_bytes()).hexdigest()
    assert manifest["gaitkit_version"] and manifest["rle"] == rle


def test_format_option_overrides_suffix_and_decode_json(tmp_path):
    out = tmp_path / "tripod.rom"
    assert gaitkit("compile", GAITS / "tripod.json", "-o", out, "--format", "ihex", "--depth", 16).returncode == 0
    assert out.read_text().startswith(":")
    result = gaitkit("decode", out, "--json")
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    sequence = load_sequence(GAITS / "tripod.json")
    assert data["format"] == "ihex" and data["depth"] == 16
    assert data["count"] == len(sequence.tail) + 2 * len(sequence.cycle)
    assert [int(a, 16) for a in data["activations"]] == sequence.activations(data["count"])


def _one_line_exit_2(result, *needles):
    assert result.returncode == 2, (result.stdout, result.stderr)
    assert result.stderr.strip().count("\n") == 0 and "Traceback" not in result.stderr
    for needle in needles:
        assert str(needle) in result.stderr


@pytest.mark.parametrize(("items", "problem"), [
    ([1, 2, 3], "needs exactly one -1"),
    ([1, -1, 2, -1, 3], "needs exactly one -1"),
    ([1, -1], "the cycle after -1 is empty"),
    ([1, -1, 4096], "activation outside 12 bits"),
])
def test_bad_gaits_fail_without_output(tmp_path, items, problem):
    gait = tmp_path / "g.json"
    gait.write_text(json.dumps(items))
    out = tmp_path / "out.hex"
    _one_line_exit_2(gaitkit("compile", gait, "-o", out), gait, problem)
    assert list(tmp_path.iterdir()) == [gait]


def test_image_too_deep_says_by_how_much_and_keeps_old_output(tmp_path):
    out = tmp_path / "out.bin"
    out.write_bytes(b"old")
    gait = GAITS / "wave.json"
    _one_line_exit_2(gaitkit("compile", gait, "-o", out, "--depth", 20), gait,
                     "needs 24 words, 4 words more than the depth of 20")
    assert out.read_bytes() == b"old"
    assert gaitkit("compile", gait, "-o", out, "--depth", 24).returncode == 0


def test_unknown_formats_exit_2(tmp_path):
    gait = GAITS / "tripod.json"
    _one_line_exit_2(gaitkit("compile", gait, "-o", tmp_path / "x.mif"), "unknown image format for suffix '.mif'")
    _one_line_exit_2(gaitkit("compile", gait, "-o", tmp_path / "x.hex", "--format", "mif"), "unknown image format")
    assert list(tmp_path.iterdir()) == []


def test_corrupt_image_exit_2(tmp_path):
    image = tmp_path / "x.bin"
    assert gaitkit("compile", GAITS / "tripod.json", "-o", image).returncode == 0
    image.write_bytes(image.read_bytes()[:-1])
    _one_line_exit_2(gaitkit("decode", image), image, "odd byte count")
    ihex = tmp_path / "x.ihex"
    assert gaitkit("compile", GAITS / "tripod.json", "-o", ihex).returncode == 0
    ihex.write_text(ihex.read_text().replace(":10000000FA10", ":10000000FA11", 1))
    _one_line_exit_2(gaitkit("decode", ihex), ihex, "bad Intel HEX checksum")
