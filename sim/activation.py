"""The ServoBot's 12-bit activation word, as the paper defines it.

An activation is six pairs of bits, most significant pair first: bits 11,10 belong to leg 0
(vertical, horizontal), bits 9,8 to leg 1, ..., bits 1,0 to leg 5. A vertical bit of 1 moves the
leg up, 0 down; a horizontal bit of 1 moves it back, 0 forward. Legs 0, 2, 4 are the right legs
front to back, legs 1, 3, 5 the left legs front to back.
"""

from .errors import shown

__all__ = [
    "ACTIVATION_BITS",
    "ACTIVATION_MASK",
    "AXES",
    "LEFT_LEGS",
    "LEG_COUNT",
    "LEG_LABELS",
    "RIGHT_LEGS",
    "activation_from_bits",
    "horizontal_bit",
    "mirror",
    "parse_activation",
    "vertical_bit",
]

LEG_COUNT = 6
ACTIVATION_BITS = 2 * LEG_COUNT
ACTIVATION_MASK = (1 << ACTIVATION_BITS) - 1
#: A leg's two axes in bit order (its more significant bit first): axis 0 vertical, 1 horizontal.
AXES = ("vertical", "horizontal")
RIGHT_LEGS = (0, 2, 4)
LEFT_LEGS = (1, 3, 5)
#: Conventional names: R1-R3 are the right legs front to back, L1-L3 the left legs.
LEG_LABELS = ("R1", "L1", "R2", "L2", "R3", "L3")


def vertical_bit(activation, leg):
    """1 if ``activation`` moves ``leg``'s vertical servo up, 0 if down."""
    return (activation >> (ACTIVATION_BITS - 1 - 2 * leg)) & 1


def horizontal_bit(activation, leg):
    """1 if ``activation`` moves ``leg``'s horizontal servo back, 0 if forward."""
    return (activation >> (ACTIVATION_BITS - 2 - 2 * leg)) & 1


def activation_from_bits(vertical, horizontal):
    """Build an activation from six vertical and six horizontal bits (leg order)."""
    word = 0
    for leg in range(LEG_COUNT):
        word |= (vertical[leg] & 1) << (ACTIVATION_BITS - 1 - 2 * leg)
        word |= (horizontal[leg] & 1) << (ACTIVATION_BITS - 2 - 2 * leg)
    return word


def mirror(activation):
    """The same activation with left and right legs swapped (0<->1, 2<->3, 4<->5)."""
    vertical = [vertical_bit(activation, leg ^ 1) for leg in range(LEG_COUNT)]
    horizontal = [horizontal_bit(activation, leg ^ 1) for leg in range(LEG_COUNT)]
    return activation_from_bits(vertical, horizontal)


def parse_activation(value):
    """An activation from an int or a ``"0x..."``/decimal string; ``ValueError`` if not 12 bits."""
    if isinstance(value, bool):
        raise ValueError(f"expected an integer or \"0x...\" string, got {shown(value)}")
    if isinstance(value, str):
        try:
            value = int(value, 0)
        except ValueError:
            raise ValueError(f"not an integer: {shown(value)}") from None
    if not isinstance(value, int):
        raise ValueError(f"expected an integer or \"0x...\" string, got {shown(value)}")
    if not 0 <= value <= ACTIVATION_MASK:
        raise ValueError(f"activation outside 12 bits (0..0xFFF): {shown(value)}")
    return value
