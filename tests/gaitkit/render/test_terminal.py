"""The terminal diagram: one labelled row per leg, stance and swing marks, a legend; then the metrics."""

from pathlib import Path

from gaitkit.sim.activation import LEG_LABELS
from gaitkit.sim.analysis import analyse
from gaitkit.sim.robot import default_robot
from gaitkit.sim.sequence import ActivationSequence, load_sequence

from gaitkit.render.terminal import STANCE_MARK, SWING_MARK, diagram, metrics

GAITS = Path(__file__).resolve().parents[3] / "examples" / "gaits"


def test_tripod_diagram():
    analysis = analyse(default_robot(), load_sequence(GAITS / "tripod.json"))
    lines = diagram(analysis)
    rows = {label: line for line in lines for label in LEG_LABELS if line.strip().startswith("leg") and label in line}
    assert len(rows) == 6
    for leg, label in enumerate(LEG_LABELS):
        assert f"leg {leg} {label}" in rows[label]
        marks = rows[label].split()[-1]
        assert marks == "".join(STANCE_MARK if s else SWING_MARK for s in analysis.stance[leg])
    assert rows["R1"].split()[-1] == "...###" and rows["L1"].split()[-1] == "###..."
    assert "legend" in lines[-1] and STANCE_MARK in lines[-1] and SWING_MARK in lines[-1]
    text = "\n".join(metrics(analysis))
    assert "gait class: tripod (phases)" in text and "stride period: 6 activations" in text
    assert "0 R1       0.50   0.00" in text and "1 L1       0.50   0.50" in text


def test_long_cycles_wrap():
    analysis = analyse(default_robot(), ActivationSequence((), (0x969,) * 50 + (0x696,) * 50))
    lines = diagram(analysis, width=40)
    assert sum(line.strip().startswith("leg 0 R1") for line in lines) == 3
    assert max(len(line) for line in lines[:-1]) <= 12 + 40
