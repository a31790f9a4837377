"""Archived physics of the gait families: what physics measured for each gait, kept so the model can be judged
against it without running physics again.

Physics does not depend on the model, and 96 gaits take about 47 s in it on a 2-core machine; the model plays
them in a fraction of a second. An archive is a folder of JSON documents, one per family seed and set of robot
variants (``scripts/archive_families.py`` writes the project's, in ``tests/data/families``):

* ``format`` (1), ``seed``, ``count`` (gaits per family), ``activations``, ``mujoco`` (version), ``families``;
* ``robots``: variant name -> sha256 of the MJCF text physics built for it (:func:`mjcf_digest`);
* ``gaits``: per gait ``family``, ``index``, ``robot``, ``tail`` and ``cycle`` (hex words) and the
  :data:`KEPT` results, rounded to 1e-6.

An archive is valid while the families generate the same gaits, every MJCF digest matches and replaying its gaits
gives its numbers (``tests/sim/physics/test_archive.py`` checks all three).
"""

import hashlib
import json
from pathlib import Path

from ..sequence import ActivationSequence
from .mjcf import mjcf

__all__ = ["FORMAT", "KEPT", "ArchivedGait", "archive_document", "hex_words", "mjcf_digest", "read_archive"]

FORMAT = 1
#: What is kept of each :class:`sim.physics.simulate.PhysicsResult`.
KEPT = ("distance_cm", "lateral_cm", "heading_deg")


def mjcf_digest(robot):
    """sha256 of the MJCF text physics is built from for ``robot``."""
    return hashlib.sha256(mjcf(robot).encode()).hexdigest()


def hex_words(words):
    """Activation words as the archive writes them: ``"0x969"``."""
    return [f"0x{w:03X}" for w in words]


class ArchivedGait:
    """One archived gait: where it came from, its sequence and what physics measured."""

    __slots__ = ("family", "index", "physics", "robot", "seed", "sequence")

    def __init__(self, seed, family, index, robot, sequence, physics):
        self.seed, self.family, self.index, self.robot = seed, family, index, robot
        self.sequence, self.physics = sequence, physics

    @property
    def key(self):
        """``seed/robot/family/index``: unique within an archive."""
        return f"{self.seed}/{self.robot}/{self.family}/{self.index}"


def archive_document(seed, count, activations, robots, gaits):
    """The JSON-ready document of one seed: ``robots`` maps variant names to robots; ``gaits`` is
    ``(family, index, robot name, sequence, result dict)`` per gait."""
    import mujoco

    from .families import FAMILIES

    return {"format": FORMAT, "seed": seed, "count": count, "activations": activations,
            "mujoco": mujoco.__version__, "families": list(FAMILIES),
            "robots": {name: mjcf_digest(robot) for name, robot in robots.items()},
            "gaits": [{"family": f, "index": i, "robot": name, "tail": hex_words(s.tail), "cycle": hex_words(s.cycle),
                       **{k: round(float(result[k]), 6) for k in KEPT}} for f, i, name, s, result in gaits]}


def read_archive(folder):
    """``(documents, gaits)``: every document of ``folder`` (sorted by file name), and every gait of them as an
    :class:`ArchivedGait`."""
    documents, gaits = [], []
    for path in sorted(Path(folder).glob("*.json")):
        document = json.loads(path.read_text())
        if document.get("format") != FORMAT:
            raise ValueError(f"{path}: format must be {FORMAT}, got {document.get('format')!r}")
        documents.append(document)
        for g in document["gaits"]:
            sequence = ActivationSequence([int(w, 16) for w in g["tail"]], [int(w, 16) for w in g["cycle"]])
            gaits.append(ArchivedGait(document["seed"], g["family"], g["index"], g["robot"], sequence,
                                      {k: g[k] for k in KEPT}))
    return documents, gaits
