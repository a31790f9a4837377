"""Expansion of a chromosome to the activation-per-gene form (paper p. 4).

To each gene's activation first the inhibitors, then the coordinators are applied (:func:`affect`); then the
activation is repeated ``repetitions`` times; a ``-1`` separates the tail from the cycle.

* Inhibitors: one bit per leg pair, most significant first, in the order (0,1), (0,2), ..., (0,5), (1,2), ...,
  (4,5). A set inhibitor (i, j) whose legs i and j would both move back makes leg j move forward instead; the
  pairs are processed in that order on the word as updated so far.
* Coordinators: one bit pair per leg, most significant pair first, laid out like the activation. The
  back-down coordinator (first bit) of a leg that moves back sets its vertical bit to 0 (down); then the
  forward-up coordinator (second bit) of a leg whose vertical bit is 1 (up) sets its horizontal bit to 0
  (forward).

:func:`affect` uses only integer arithmetic so that the compiled fitness kernel runs this very function.
"""

from gaitkit.sim.sequence import ActivationSequence

__all__ = ["INHIBITOR_PAIRS", "affect", "expand", "inhibitor_mask"]

#: The inhibitors' leg pairs, most significant bit first (the paper's five groups).
INHIBITOR_PAIRS = tuple((i, j) for i in range(6) for j in range(i + 1, 6))

_VERTICAL = 0xAAA
_HORIZONTAL = 0x555


def inhibitor_mask(i, j):
    """The inhibitors bit of leg pair ``(i, j)``, e.g. ``(2, 3)`` -> ``0x0020``."""
    return 1 << (len(INHIBITOR_PAIRS) - 1 - INHIBITOR_PAIRS.index((i, j)))


def affect(activation, coordinators, inhibitors):
    """The activation a gene plays: ``activation`` after the inhibitors, then the coordinators."""
    word = activation
    bit = 14
    for i in range(6):
        for j in range(i + 1, 6):
            if (inhibitors >> bit) & 1:
                back_j = 1 << (10 - 2 * j)
                if (word >> (10 - 2 * i)) & 1 and word & back_j:
                    word &= ~back_j
            bit -= 1
    word &= ~(((word & _HORIZONTAL) << 1) & coordinators & _VERTICAL)
    word &= ~(((word & _VERTICAL) >> 1) & coordinators & _HORIZONTAL)
    return word


def expand(chromosome):
    """The :class:`sim.sequence.ActivationSequence` a chromosome plays (``.marked()`` gives the -1 form)."""
    def played(genes):
        out = []
        for activation, repetitions in genes:
            out.extend([affect(activation, chromosome.coordinators, chromosome.inhibitors)] * repetitions)
        return tuple(out)

    return ActivationSequence(played(chromosome.tail), played(chromosome.cycle))
