# amaranth: UnusedElaboratable=no
"""The sequencer alone, advanced every few cycles, against the compiler's reference player."""

from pathlib import Path

import numpy as np
import pytest
from amaranth.sim import Simulator
from gaitkit.gait_compiler import LOOP, compile_sequence, play
from gaitkit.hdl.sequencer import Sequencer, loop_target
from gaitkit.sim.sequence import load_sequence

from tests.gait_compiler.sequences import random_sequence

GAITS = sorted((Path(__file__).resolve().parents[2] / "examples" / "gaits").glob("*.json"))
#: Cycles between advances: enough for the fetch engine to skip END and reach the next activation.
GAP = 6


def run_sequencer(words, rle, count):
    """``(activation, address)`` after each of ``count`` advances."""
    dut = Sequencer(words, rle)
    out = []

    async def testbench(ctx):
        await ctx.tick().repeat(GAP)
        for _ in range(count):
            ctx.set(dut.advance, 1)
            await ctx.tick()
            ctx.set(dut.advance, 0)
            out.append((ctx.get(dut.activation), ctx.get(dut.address)))
            await ctx.tick().repeat(GAP)

    simulator = Simulator(dut)
    simulator.add_clock(1e-6)
    simulator.add_testbench(testbench)
    simulator.run()
    return out


def check_image(image, count):
    played = run_sequencer(image.words, image.rle, count)
    assert [a for a, _ in played] == play(image, count)
    for activation, address in played:
        assert image.words[address] & 0xFFF == activation and image.words[address] >> 12 != 0xF


@pytest.mark.parametrize("rle", [False, True], ids=["plain", "rle"])
def test_bundled_gaits(rle):
    for path in GAITS:
        sequence = load_sequence(path)
        image = compile_sequence(sequence, rle=rle)
        check_image(image, len(sequence.tail) + 2 * len(sequence.cycle) + 3)


@pytest.mark.parametrize("rle", [False, True], ids=["plain", "rle"])
def test_random_gaits(rle):
    rng = np.random.default_rng(11 + rle)
    for _ in range(25):
        sequence = random_sequence(rng, max_tail=20, max_cycle=30)
        image = compile_sequence(sequence, rle=rle, depth=int(rng.choice([64, 100, 256])))
        check_image(image, len(sequence.tail) + 2 * len(sequence.cycle) + 2)


def test_random_words_play_only_activation_words():
    rng = np.random.default_rng(12)
    for case in range(10):
        words = [int(w) for w in rng.integers(0, 1 << 16, size=int(rng.integers(2, 30)))]
        if case % 2:
            words = [w | 0xF000 if rng.random() < 0.5 else w for w in words]
        played = run_sequencer(words, bool(case % 3), 40)
        for activation, address in played:
            assert activation == 0 or (words[address] >> 12 != 0xF and words[address] & 0xFFF == activation)


def test_loop_target():
    assert loop_target([0xFA10, 1, LOOP, 2, 0xFFFE]) == 3
    assert loop_target([0xFA10, 1, 2]) == 1


def test_bad_words_are_refused():
    with pytest.raises(ValueError, match=r"words\[1\] must be a 16-bit integer, got 65536$"):
        Sequencer([0xFA10, 1 << 16], False)
    with pytest.raises(TypeError, match=r"got 1$"):
        Sequencer([0xFA10, 0], 1)
    with pytest.raises(ValueError, match=r"got \(64016,\)$"):
        Sequencer([0xFA10], False)


def run_script(dut, script):
    """Run ``script`` on a loadable sequencer: ``"advance"``, ``("load", image)`` (written word by word into
    the inactive bank, then ``load``), ``"hold"``, ``"run"``. Returns, per advance, the activation held
    ``GAP`` cycles after it and the status ``(image_words, image_crc, switching, held)``."""
    from gaitkit.hdl.protocol import image_crc

    out = []

    async def testbench(ctx):
        await ctx.tick().repeat(GAP)
        for step in script:
            if step == "advance":
                ctx.set(dut.advance, 1)
                await ctx.tick()
                ctx.set(dut.advance, 0)
                await ctx.tick().repeat(GAP)
                out.append((ctx.get(dut.activation), (ctx.get(dut.image_words), ctx.get(dut.image_crc),
                                                      ctx.get(dut.switching), ctx.get(dut.held))))
            elif step in ("hold", "run"):
                ctx.set(getattr(dut, step), 1)
                await ctx.tick()
                ctx.set(getattr(dut, step), 0)
            else:
                image = step[1]
                for address, word in enumerate(image.words[:image.used]):
                    ctx.set(dut.write_addr, address)
                    ctx.set(dut.write_data, word)
                    ctx.set(dut.write_en, 1)
                    await ctx.tick()
                ctx.set(dut.write_en, 0)
                ctx.set(dut.load_words, image.used)
                ctx.set(dut.load_crc, image_crc(image.words[:image.used]))
                ctx.set(dut.load_rle, image.rle)
                ctx.set(dut.load, 1)
                await ctx.tick()
                ctx.set(dut.load, 0)
                await ctx.tick().repeat(GAP)

    simulator = Simulator(dut)
    simulator.add_clock(1e-6)
    simulator.add_testbench(testbench)
    simulator.run()
    return out


def test_loaded_images_switch_at_the_next_advance():
    from gaitkit.hdl.protocol import image_crc

    rng = np.random.default_rng(21)
    images = [compile_sequence(random_sequence(rng, max_tail=5, max_cycle=9), rle=rle, depth=64)
              for rle in (True, False, True, True)]
    dut = Sequencer(images[0].words, images[0].rle, loadable=True)
    script, expected = [], []
    for index, image in enumerate(images):
        # Switch mid-run too: the first image is RLE and 7 advances rarely end on a run's end.
        count = 7 + index
        if index:
            script.append(("load", image))
        script += ["advance"] * count
        status = (image.used, image_crc(image.words[:image.used]), 0, 0)
        expected += [(a, status) for a in play(image, count)]
    assert run_script(dut, script) == expected


def test_hold_and_run_take_effect_at_the_next_advance():
    image = compile_sequence(load_sequence(GAITS[0].parent / "wave.json"))
    dut = Sequencer(image.words, image.rle, loadable=True)
    out = run_script(dut, ["advance", "advance", "hold", "advance", "advance", "run", "advance", "advance"])
    played = play(image, 4)
    assert [a for a, _ in out] == [played[0], played[1], played[1], played[1], played[2], played[3]]
    assert [status[3] for _, status in out] == [0, 0, 1, 1, 0, 0]


def test_a_first_activation_far_from_word_1_is_not_one_activation_late():
    # 18 reserved control words push the first activation to word 19: 36 cycles of fetching.
    words = [0xFA10, *([0xF123] * 18), LOOP, 0x111, 0x222, 0xFFFE, 0, 0, 0]
    dut = Sequencer(words, False)
    out = []

    async def testbench(ctx):
        for _ in range(4):
            ctx.set(dut.advance, 1)
            await ctx.tick()
            ctx.set(dut.advance, 0)
            await ctx.tick().repeat(60)
            out.append(ctx.get(dut.activation))

    simulator = Simulator(dut)
    simulator.add_clock(1e-6)
    simulator.add_testbench(testbench)
    simulator.run()
    assert out == [0x111, 0x222, 0x111, 0x222]
