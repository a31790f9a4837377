import pytest
from gaitkit.sim.activation import activation_from_bits, horizontal_bit, mirror, parse_activation, vertical_bit


def test_tripod_phase_encoding_from_the_paper_conventions():
    # Legs 0, 3, 4 up and forward; legs 1, 2, 5 down and back.
    swing = {0, 3, 4}
    word = activation_from_bits([int(i in swing) for i in range(6)], [int(i not in swing) for i in range(6)])
    assert word == 0x969
    assert mirror(word) == 0x696


def test_bit_positions():
    assert vertical_bit(1 << 11, 0) == 1 and horizontal_bit(1 << 10, 0) == 1
    assert vertical_bit(1 << 1, 5) == 1 and horizontal_bit(1 << 0, 5) == 1
    assert all(vertical_bit(0x555, leg) == 0 and horizontal_bit(0x555, leg) == 1 for leg in range(6))


def test_mirror_is_an_involution():
    assert all(mirror(mirror(a)) == a for a in range(4096))


@pytest.mark.parametrize("value", [4096, -2, "0x1000", "zz", 1.5, True, None])
def test_parse_activation_rejects(value):
    with pytest.raises(ValueError):
        parse_activation(value)


def test_parse_activation_accepts_hex_and_int():
    assert parse_activation("0x969") == 0x969 == parse_activation(0x969)
