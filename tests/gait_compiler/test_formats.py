import json

import numpy as np
import pytest
from gaitkit.gait_compiler import (
    FORMATS,
    compile_sequence,
    decode,
    decode_image,
    detect_format,
    encode_image,
    format_for_path,
    play,
    read_image,
    write_image,
)
from gaitkit.gait_compiler.image import MAX_DEPTH
from gaitkit.gait_compiler.manifest import manifest
from gaitkit.sim.errors import InputError
from gaitkit.sim.sequence import ActivationSequence

from .sequences import random_sequence

SEQUENCE = ActivationSequence((0x969, 0x969), (0x696,) * 17 + (0x969,))


@pytest.mark.parametrize("rle", [False, True])
def test_random_sequences_through_every_format(rle):
    rng = np.random.default_rng(20 + rle)
    for _ in range(700):
        sequence = random_sequence(rng)
        image = compile_sequence(sequence, rle=rle, depth=int(rng.integers(100, 300)), source_digest="abc")
        count = len(sequence.tail) + 2 * len(sequence.cycle) + 3
        expected = sequence.activations(count)
        for fmt in FORMATS:
            back = decode_image(encode_image(image, fmt, version="test"), fmt)
            assert back.words == image.words and back.rle == rle
            assert play(back, count) == expected
            assert decode(back.words) == sequence


@pytest.mark.parametrize("fmt", sorted(FORMATS))
@pytest.mark.parametrize("rle", [False, True])
def test_files_round_trip_and_detection(tmp_path, fmt, rle):
    image = compile_sequence(SEQUENCE, rle=rle, depth=64, source_digest="d1")
    path = tmp_path / f"image.{fmt}"
    assert write_image(path, image, version="9.9") == fmt
    back, found = read_image(path)
    assert found == fmt and back.words == image.words
    assert play(back, 100) == SEQUENCE.activations(100)
    renamed = path.rename(tmp_path / "image.rom")
    assert read_image(renamed)[1] == fmt
    assert back.source_digest == ("d1" if fmt == "json" else "")


def test_hex_file_with_intel_records_is_intel_hex(tmp_path):
    path = tmp_path / "x.hex"
    write_image(path, compile_sequence(SEQUENCE, depth=32), "ihex")
    assert read_image(path)[1] == "ihex"


def test_readmemh_text_and_binary_bytes():
    image = compile_sequence(ActivationSequence((1,), (0xABC,)), depth=5)
    assert encode_image(image, "hex") == b"FA10\n0001\nFFFF\n0ABC\nFFFE\n"
    assert encode_image(image, "bin") == bytes.fromhex("FA10 0001 FFFF 0ABC FFFE")
    assert decode_image(b"// comment\nFA10 0001\n\nFFFF 0abc // cycle\nFFFE\n", "hex").words == image.words


def test_intel_hex_records():
    image = compile_sequence(ActivationSequence((1,), (0xABC,)), depth=5)
    assert encode_image(image, "ihex") == b":0A000000FA100001FFFF0ABCFFFE2A\n:00000001FF\n"


def test_intel_hex_past_64k_uses_linear_address_records():
    sequence = ActivationSequence((), [i % 4096 for i in range(33000)])
    image = compile_sequence(sequence, depth=33100)
    text = encode_image(image, "ihex")
    assert b":020000040001F9\n" in text
    assert decode_image(text, "ihex").words == image.words


def test_manifest_fields():
    image = compile_sequence(SEQUENCE, rle=True, depth=64, source_digest="feed")
    data = manifest(image, version="1.2.3")
    assert data["word_width"] == 16 and data["depth_available"] == 64
    assert data["depth_used"] == 7 and data["plain_depth_used"] == 23 and data["depth_saved"] == 16
    assert (data["loop_start"], data["cycle_end"], data["tail_length"], data["cycle_length"]) == (3, 6, 2, 18)
    assert data["source_digest"] == "feed" and data["gaitkit_version"] == "1.2.3"
    assert [w["note"] for w in data["words"]] == ["header RLE v1", "tail[0] 0x969 x2", "LOOP", "cycle[0] 0x696 x15",
                                                 "cycle[15] 0x696 x2", "cycle[17] 0x969 x1", "END"]
    assert data["words"][3] == {"address": 3, "word": "0xE696", "note": "cycle[0] 0x696 x15"}
    assert data["image_sha256"] == image.digest


def _manifest_bytes(**changes):
    data = manifest(compile_sequence(SEQUENCE, depth=64), version="x")
    data.update(changes)
    return json.dumps(data).encode()


def _ihex_lines():
    return encode_image(compile_sequence(SEQUENCE, depth=64), "ihex").decode().splitlines()


def _good_bin():
    return encode_image(compile_sequence(SEQUENCE, depth=64), "bin")


@pytest.mark.parametrize(("fmt", "data", "problem"), [
    ("bin", _good_bin()[:-1], "truncated image: odd byte count 127"),
    ("bin", b"", "empty image"),
    ("bin", _good_bin()[:40], "truncated image: no END after the LOOP at word 3"),
    ("bin", b"\x12\x34" + _good_bin()[2:], "word 0: bad header 0x1234"),
    ("hex", b"FA10\nFFFF\n1\nFFFE\nxyz\n", "line 5: not a hex word: 'xyz'"),
    ("hex", b"FA10\n@10\n", "line 2: address directive '@10' is not supported"),
    ("hex", b"FA10\n12345\n", "line 2: not a 16-bit hex word: '12345'"),
    ("hex", b"FA10\nFFFF\nFFFE\n", "word 2: empty cycle"),
    ("hex", b"\xff\xfe", "not $readmemh text"),
    ("ihex", "\n".join(_ihex_lines()[:-1]).encode(), "truncated Intel HEX: no end-of-file record"),
    ("ihex", "\n".join([_ihex_lines()[0][:-2] + "00", *_ihex_lines()[1:]]).encode(), "line 1: bad Intel HEX checksum"),
    ("ihex", "\n".join([_ihex_lines()[0][:-4], *_ihex_lines()[1:]]).encode(), "line 1: truncated Intel HEX record"),
    ("ihex", "\n".join(_ihex_lines()[1:]).encode(), "gap in the Intel HEX data at byte address 0x0"),
    ("ihex", "\n".join([_ihex_lines()[0], *_ihex_lines()]).encode(), "line 2: byte address 0x0 written twice"),
    ("ihex", "\n".join([*_ihex_lines(), _ihex_lines()[0]]).encode(), "record after the end-of-file record"),
    ("ihex", b"FA10\n", "line 1: not an Intel HEX record"),
    ("ihex", b":0000000GFF\n", "line 1: not an Intel HEX record (bad hex digits)"),
    ("json", b"{", "not valid JSON"),
    ("json", b"[]", "format: not a gaitkit ROM manifest"),
    ("json", _manifest_bytes(loop_start=3), "loop_start: says 3 but the words give 4"),
    ("json", _manifest_bytes(word_width=8), "word_width: expected 16, got 8"),
    ("json", _manifest_bytes(depth_available=5), "words: 23 words listed but the depth is 5"),
    ("json", _manifest_bytes(depth_available="64"), "depth_available: expected int"),
    ("json", _manifest_bytes(words=[{"word": "0xFA10"}, {"word": "0xFFFF"}]), "truncated image: no END"),
    ("json", _manifest_bytes(words=[{"word": "FA1Q"}]), "words[0].word: not a hex word"),
])
def test_corrupt_images_are_one_line_input_errors(fmt, data, problem):
    with pytest.raises(InputError) as info:
        decode_image(data, fmt, source="img")
    assert "\n" not in info.value.line()
    assert info.value.line().startswith("img: ")
    assert problem in info.value.line()


def test_unknown_formats():
    with pytest.raises(InputError, match=r"^out\.rom: format: unknown image format for suffix '\.rom'"):
        format_for_path("out.rom")
    with pytest.raises(InputError, match="unknown image format 'mif'"):
        encode_image(compile_sequence(SEQUENCE), "mif")
    assert [format_for_path(f"a{s}") for s in (".hex", ".bin", ".ihex", ".ihx", ".json", ".HEX")] == [
        "hex", "bin", "ihex", "ihex", "json", "hex"]
    assert detect_format("a.rom", b"\xfa\x10\xff\xff") == "bin"
    assert detect_format("a.rom", b"FA10\n") == "hex"


def test_numpy_words_are_accepted():
    image = compile_sequence(SEQUENCE, depth=32)
    assert decode(np.array(image.words, dtype=np.uint16)) == SEQUENCE


def test_read_missing_file(tmp_path):
    with pytest.raises(InputError, match="cannot read"):
        read_image(tmp_path / "none.hex")


# Issue 16: no image is deeper than a ROM can be; deeper files are refused before any padding is allocated.
def _manifest_bytes(**changes):
    data = manifest(compile_sequence(SEQUENCE), version="test")
    data.update(changes)
    return json.dumps(data).encode()


@pytest.mark.parametrize("depth", [10 ** 7, 10 ** 12, 0, -1, MAX_DEPTH + 1])
def test_manifest_depth_is_bounded_by_a_rom(depth):
    import time

    start = time.process_time()
    with pytest.raises(InputError, match=rf"depth_available: must lie in \[1, {MAX_DEPTH}\] words, got"):
        decode_image(_manifest_bytes(depth_available=depth), "json", source="m.json")
    assert time.process_time() - start < 0.5   # was 9 s and 250 MB at 10^7, MemoryError at 10^12


def test_deepest_images_still_read():
    image = compile_sequence(SEQUENCE, depth=MAX_DEPTH)
    for fmt in FORMATS:
        assert decode_image(encode_image(image, fmt), fmt).depth == MAX_DEPTH
    with pytest.raises(InputError, match="at most 65536 words, got 65537"):
        decode_image(encode_image(image, "bin") + b"\0\0", "bin")
    with pytest.raises(InputError, match="--depth: must be at most 65536 words, got 65537"):
        compile_sequence(SEQUENCE, depth=MAX_DEPTH + 1)


@pytest.mark.parametrize(("data", "problem"), [
    (b"[" * 200_000, "nested too deeply"),
    (b'{"format": "gaitkit-rom-image", "word_width": ' + b"1" * 5000 + b"}", "4300"),
    (_manifest_bytes(format_version=True, word_width=True), "word_width: expected int, got True"),
], ids=["nested", "5000 digits", "bool width"])
def test_unparseable_manifests_are_one_line(data, problem):
    with pytest.raises(InputError, match=problem) as info:
        decode_image(data, "json", source="m.json")
    assert "\n" not in info.value.line()


def test_fifo_image_is_refused_without_blocking(tmp_path):
    import os

    path = tmp_path / "rom.hex"
    os.mkfifo(path)
    with pytest.raises(InputError, match="not a regular file"):
        read_image(path)


def test_an_image_saves_itself_as_write_image_writes_it(tmp_path):
    image = compile_sequence(SEQUENCE, depth=32)
    assert image.save(tmp_path / "a.ihex") == "ihex"
    write_image(tmp_path / "b.ihex", image)
    assert (tmp_path / "a.ihex").read_bytes() == (tmp_path / "b.ihex").read_bytes()
