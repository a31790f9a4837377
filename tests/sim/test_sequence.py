import pytest
from gaitkit.sim.errors import InputError
from gaitkit.sim.sequence import ActivationSequence, load_sequence


def test_activations_play_tail_once_then_cycle():
    seq = ActivationSequence((1, 2), (3, 4, 5))
    assert seq.activations(9) == [1, 2, 3, 4, 5, 3, 4, 5, 3]
    assert seq.activations(1) == [1]
    assert seq.marked() == [1, 2, -1, 3, 4, 5]


def test_from_marked_round_trip_and_hex():
    seq = ActivationSequence.from_marked(["0x969", -1, "0x696", 5])
    assert seq == ActivationSequence((0x969,), (0x696, 5))
    assert ActivationSequence.from_marked(seq.marked()) == seq


@pytest.mark.parametrize(("items", "words"), [
    ([1, 2, 3], "exactly one -1"),
    ([1, -1, 2, -1, 3], "exactly one -1 between tail and cycle, found 2"),
    ([1, -1], "cycle after -1 is empty"),
    ([-1, 4096], "outside 12 bits"),
    ({"a": 1}, "JSON list"),
])
def test_bad_sequences(items, words):
    with pytest.raises(InputError, match=words):
        ActivationSequence.from_marked(items, "g.json")


def test_load_sequence_names_file(tmp_path):
    path = tmp_path / "g.json"
    path.write_text("[1, -1,")
    with pytest.raises(InputError, match="g.json: not valid JSON"):
        load_sequence(path)
