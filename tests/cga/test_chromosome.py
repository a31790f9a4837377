import json

import pytest
from gaitkit.cga.chromosome import Chromosome, Layout, is_chromosome_data, load_chromosome, parse_chromosome
from gaitkit.sim.errors import InputError

TRIPOD = {"tail": [["0x969", 0]], "cycle": [["0x969", 3], [1686, 3]], "coordinators": 0, "inhibitors": "0x0000"}


def test_parse_accepts_ints_and_hex_strings():
    chromosome = parse_chromosome(TRIPOD)
    assert chromosome == Chromosome([(0x969, 0)], [(0x969, 3), (0x696, 3)], 0, 0)


def test_file_round_trip(tmp_path):
    chromosome = Chromosome([(0x123, 2)], [(0xABC, 1), (0x000, 0)], 0xFFF, 0x7FFF)
    path = tmp_path / "c.json"
    path.write_text(chromosome.dumps())
    assert load_chromosome(path) == chromosome
    data = json.loads(path.read_text())
    assert data["format"] == "gaitkit-chromosome" and data["version"] == 1
    assert is_chromosome_data(data)


@pytest.mark.parametrize(("change", "field", "words"), [
    ({"tail": [["0x1000", 1]]}, "tail[0][0]", "0..4095"),
    ({"cycle": [["0x969", -1]]}, "cycle[0][1]", "repetitions"),
    ({"cycle": [["0x969"]]}, "cycle[0]", "[activation, repetitions]"),
    ({"cycle": [["0x969", 0], [5, 0]]}, "cycle", "expands to no activation"),
    ({"cycle": []}, "cycle", "at least one gene"),
    ({"cycle": "0x969"}, "cycle", "must be a list"),
    ({"coordinators": 0x1000}, "coordinators", "0..4095"),
    ({"inhibitors": "0x8000"}, "inhibitors", "0..32767"),
    ({"inhibitors": "lots"}, "inhibitors", "not an integer"),
    ({"inhibitors": True}, "inhibitors", "integer"),
    ({"version": 2}, "version", "unsupported"),
    ({"version": True}, "version", "got True"),          # bool is an int in Python; was read as version 1
    ({"version": 1.0}, "version", "got 1.0"),
    ({"coordinators": "0x" + "F" * 5000}, "coordinators", "an integer of about 6021 digits"),  # was ValueError
    ({"colour": "red"}, "colour", "unknown key"),
])
def test_bad_fields_name_the_field(change, field, words):
    with pytest.raises(InputError) as info:
        parse_chromosome({**TRIPOD, **change}, "c.json")
    assert info.value.field == field
    assert words in str(info.value) and str(info.value).startswith("c.json: ")


def test_missing_field():
    data = dict(TRIPOD)
    del data["coordinators"]
    with pytest.raises(InputError, match="coordinators: missing field"):
        parse_chromosome(data, "c.json")


def test_layout_checks_lengths_and_repetitions():
    layout = Layout(tail_length=1, cycle_length=2, max_repetitions=3)
    assert layout.fits(parse_chromosome(TRIPOD, layout=layout))
    with pytest.raises(InputError, match=r"cycle\[0\]\[1\]: repetitions must lie in 0..2"):
        parse_chromosome(TRIPOD, "c.json", Layout(1, 2, 2))
    with pytest.raises(InputError, match="cycle: must hold 12 genes"):
        parse_chromosome(TRIPOD, "c.json", Layout())


@pytest.mark.parametrize("bad", [{"tail_length": -1}, {"cycle_length": 0}, {"max_repetitions": 0}])
def test_layout_rejects_bad_values(bad):
    with pytest.raises(ValueError, match="got"):
        Layout(**bad)


def test_unreadable_and_malformed_files(tmp_path):
    with pytest.raises(InputError, match="cannot read"):
        load_chromosome(tmp_path / "missing.json")
    broken = tmp_path / "broken.json"
    broken.write_text("{")
    with pytest.raises(InputError, match="not valid JSON"):
        load_chromosome(broken)
