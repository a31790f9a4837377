import numpy as np
import pytest
from gaitkit.gait_compiler import (
    END,
    FORMATS,
    HEADER_PLAIN,
    HEADER_RLE,
    LOOP,
    RomImage,
    annotations,
    compile_sequence,
    decode,
    decode_image,
    encode_image,
    image_from_words,
    plain_size,
    play,
)
from gaitkit.sim.errors import InputError
from gaitkit.sim.sequence import ActivationSequence

from .sequences import random_sequence

TRIPOD = ActivationSequence((0x969,), (0x696, 0x969))


def test_plain_layout_words():
    image = compile_sequence(TRIPOD, depth=8)
    assert image.words == (HEADER_PLAIN, 0x969, LOOP, 0x696, 0x969, END, 0, 0)
    assert (image.used, image.loop_start, image.cycle_end, image.rle) == (6, 3, 5, False)


def test_empty_tail_layout():
    image = compile_sequence(ActivationSequence((), (0x123,)), depth=4)
    assert image.words == (HEADER_PLAIN, LOOP, 0x123, END)
    assert play(image, 5) == [0x123] * 5


def test_rle_layout_splits_long_runs_and_keeps_tail_and_cycle_apart():
    sequence = ActivationSequence((7,) * 16, (7,) * 3 + (8,) + (7,) * 2)
    image = compile_sequence(sequence, rle=True, depth=10)
    assert image.words[:image.used] == (HEADER_RLE, 0xE007, 0x0007, LOOP, 0x2007, 0x0008, 0x1007, END)
    assert annotations(image) == ["header RLE v1", "tail[0] 0x007 x15", "tail[15] 0x007 x1", "LOOP",
                                  "cycle[0] 0x007 x3", "cycle[3] 0x008 x1", "cycle[4] 0x007 x2", "END"]


def test_plain_annotations():
    assert annotations(compile_sequence(TRIPOD, depth=6)) == [
        "header plain v1", "tail[0] 0x969", "LOOP", "cycle[0] 0x696", "cycle[1] 0x969", "END"]


@pytest.mark.parametrize("rle", [False, True])
def test_random_sequences_play_back_exactly(rle):
    rng = np.random.default_rng(4 + rle)
    for _ in range(1500):
        sequence = random_sequence(rng)
        image = compile_sequence(sequence, rle=rle)
        count = len(sequence.tail) + 3 * len(sequence.cycle) + int(rng.integers(0, 20))
        assert play(image, count) == sequence.activations(count)
        assert decode(image.words) == sequence
        assert image_from_words(image.words) == image
        if rle:
            assert image.used <= plain_size(sequence)


@pytest.mark.parametrize("rle", [False, True])
def test_image_fills_depth_exactly_and_one_more_word_fails(rle):
    rng = np.random.default_rng(11)
    sequence = random_sequence(rng, max_tail=200, max_cycle=200)
    used = compile_sequence(sequence, rle=rle, depth=4096).used
    image = compile_sequence(sequence, rle=rle, depth=used)
    assert image.used == image.depth == used and image.words[-1] == END
    assert play(image, 1000) == sequence.activations(1000)
    for fmt in FORMATS:
        assert play(decode_image(encode_image(image, fmt), fmt), 1000) == sequence.activations(1000)
    with pytest.raises(InputError, match=rf"needs {used} words, 1 word more than the depth of {used - 1}$"):
        compile_sequence(sequence, rle=rle, depth=used - 1)


def test_plain_fill_256():
    sequence = ActivationSequence(range(100), range(100, 253))
    image = compile_sequence(sequence)
    assert image.used == 256 and image.words[-1] == END
    with pytest.raises(InputError, match="needs 257 words, 1 word more than the depth of 256"):
        compile_sequence(ActivationSequence(range(101), range(100, 253)))
    with pytest.raises(InputError, match="needs 266 words, 10 words more"):
        compile_sequence(ActivationSequence(range(110), range(100, 253)))


def test_rle_saves_depth():
    sequence = ActivationSequence((1,) * 40, (2,) * 30 + (3,) * 30)
    plain = compile_sequence(sequence)
    rle = compile_sequence(sequence, rle=True)
    assert plain.used == 103 and rle.used == 3 + 3 + 4
    assert play(plain, 500) == play(rle, 500) == sequence.activations(500)


def test_play_count_zero_and_inside_a_run():
    image = compile_sequence(ActivationSequence((5,) * 15, (6,)), rle=True, depth=8)
    assert play(image, 0) == []
    assert play(image, 7) == [5] * 7
    with pytest.raises(ValueError, match="-1$"):
        play(image, -1)
    assert play(list(image.words), 20) == [5] * 15 + [6] * 5
    with pytest.raises(InputError, match="empty cycle"):
        play((HEADER_PLAIN, LOOP, END), 3)


def test_rom_image_fields_checked_against_words():
    image = compile_sequence(TRIPOD, depth=8)
    with pytest.raises(ValueError, match="disagree"):
        RomImage(image.words, 8, False, 6, 4, 5)
    with pytest.raises(ValueError, match="got 7"):
        RomImage(image.words[:7], 8, False, 6, 3, 5)
    with pytest.raises(ValueError, match="0$"):
        compile_sequence(TRIPOD, depth=0)
    with pytest.raises(TypeError, match=r"\[1, -1, 2\]$"):
        compile_sequence([1, -1, 2])


@pytest.mark.parametrize(("words", "problem"), [
    ((), "empty image"),
    ((0x1234, LOOP, 1, END), "word 0: bad header 0x1234"),
    ((0xFA20, LOOP, 1, END), "word 0: unsupported header 0xFA20 (format version 2"),
    ((HEADER_PLAIN, 1, 2, END), "word 3: END before any LOOP"),
    ((HEADER_PLAIN, 1, 2), "truncated image: no LOOP and no END"),
    ((HEADER_PLAIN, LOOP, 1, 2), "truncated image: no END after the LOOP at word 1"),
    ((HEADER_PLAIN, LOOP, 1, LOOP, 2, END), "word 3: duplicate LOOP"),
    ((HEADER_PLAIN, 3, LOOP, END), "word 3: empty cycle"),
    ((HEADER_PLAIN, LOOP, 1, 0xF123, END), "word 3: reserved control word 0xF123"),
    ((HEADER_PLAIN, LOOP, 1, HEADER_PLAIN, END), "word 3: reserved control word 0xFA10"),
    ((HEADER_PLAIN, LOOP, 0x1001, END), "word 2: 0x1001 is not a plain-layout activation"),
    ((HEADER_PLAIN, LOOP, 1, END, 0, LOOP), "word 5: control word 0xFFFF after END"),
    ((HEADER_PLAIN, LOOP, 1, END, 0x10000), "word 4: not a 16-bit word"),
])
def test_decode_rejects_corrupt_words(words, problem):
    with pytest.raises(InputError, match="^img: " + problem.replace("(", r"\(")):
        decode(words, "img")


def test_decode_ignores_activation_words_after_end():
    assert decode((HEADER_RLE, LOOP, 0x2001, END, 0x0123, 0xE000)) == ActivationSequence((), (1, 1, 1))
