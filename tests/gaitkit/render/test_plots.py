"""The matplotlib figures render: real PNGs of the expected size with something drawn, and valid SVG."""

import io
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from gaitkit.sim.analysis import analyse
from gaitkit.sim.robot import default_robot
from gaitkit.sim.sequence import load_sequence

from gaitkit.render.plots import fitness_chart, gait_chart, generations_chart

GAITS = Path(__file__).resolve().parents[3] / "examples" / "gaits"


def pixels(png):
    from PIL import Image

    image = Image.open(io.BytesIO(png))
    assert image.format == "PNG"
    return np.asarray(image.convert("RGB"))


@pytest.fixture(scope="module")
def tripod():
    return analyse(default_robot(), load_sequence(GAITS / "tripod.json"))


def test_gait_chart_png(tripod):
    image = pixels(gait_chart(tripod, "tripod: tripod, 300.0 cm"))
    assert image.shape == (320, 800, 3)
    # The stance colour (#2b6cb0) covers a good part of the picture: bars for 6 legs over two cycles.
    stance = np.all(image == (0x2B, 0x6C, 0xB0), axis=-1).mean()
    assert 0.1 < stance < 0.6
    assert len(np.unique(image.reshape(-1, 3), axis=0)) > 20  # text, axes, legend: not a flat image


def test_gait_chart_svg(tripod):
    svg = gait_chart(tripod, "tripod", fmt="svg")
    root = ET.fromstring(svg)
    assert root.tag.endswith("svg")
    assert gait_chart(tripod, "tripod", fmt="svg") == svg  # no timestamps or random ids


def test_gait_chart_rejects_unknown_format(tripod):
    with pytest.raises(ValueError, match="'gif'"):
        gait_chart(tripod, "tripod", fmt="gif")


def test_fitness_and_generation_charts():
    generations = list(range(1, 11))
    best, mean = [g * 600 for g in generations], [g * 300 for g in generations]
    fitness = pixels(fitness_chart([("a", generations, best, mean)]))
    assert fitness.shape == (600, 800, 3) and fitness.std() > 10
    figure4 = pixels(generations_chart([100, 200, 500], [10.0, 20.0, 40.0], [("a", [10.0, None, 40.0])],
                                       physics=[8.0, 15.0, 30.0]))
    assert figure4.shape == (400, 600, 3) and figure4.std() > 10
