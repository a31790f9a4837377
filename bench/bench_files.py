"""The files the benchmarks play, in one place: the repository's root and its bundled tripod."""

from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TRIPOD = ROOT / "examples" / "gaits" / "tripod.json"
