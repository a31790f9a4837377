"""Gait compiler figures: compile and play speed, and the depth the run-length layout saves."""

import timeit
from pathlib import Path

import numpy as np
from gaitkit.gait_compiler import FORMATS, compile_sequence, decode_image, encode_image, play
from gaitkit.sim.sequence import ActivationSequence, load_sequence

GAITS = Path(__file__).resolve().parents[1] / "examples" / "gaits"


def _best(function, repeat=3):
    return min(timeit.repeat(function, number=1, repeat=repeat))


def bench_compiler():
    rng = np.random.default_rng(0)
    sequences = [ActivationSequence(rng.integers(0, 4096, 20).tolist(), rng.integers(0, 4096, 100).tolist())
                 for _ in range(200)]
    compile_time = _best(lambda: [compile_sequence(s) for s in sequences])
    print(f"compiler/compile {len(sequences) / compile_time:10,.0f} images/s  (tail 20, cycle 100, depth 256)")
    image = compile_sequence(sequences[0])
    play_time = _best(lambda: play(image, 100_000))
    print(f"compiler/play    {100_000 / play_time:10,.0f} activations/s  (reference player)")
    for fmt in FORMATS:
        data = encode_image(image, fmt, version="bench")
        seconds = _best(lambda data=data, fmt=fmt: decode_image(data, fmt))
        print(f"compiler/read    {1 / seconds:10,.0f} images/s  {fmt} ({len(data)} bytes)")
    for path in sorted(GAITS.glob("*.json")):
        sequence = load_sequence(path)
        plain, rle = compile_sequence(sequence).used, compile_sequence(sequence, rle=True).used
        print(f"compiler/depth   {path.stem:14} plain {plain:4} words, RLE {rle:4} words, saves {plain - rle}")
