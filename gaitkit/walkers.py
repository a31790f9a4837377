"""The true robots ``evolve --anytime-robot`` learns from: the physics stand-in of a robot file, or a person.

Each is a walker (:mod:`gaitkit.cga.anytime`): ``walk(labelled, activations)`` returns one
:class:`~gaitkit.sim.measurements.Walk` per ``(label, sequence)``. :class:`AskWalker` is the interactive one:
it writes the gait to walk as a gait file (for ``gaitkit upload`` or ``gaitkit export``), prints it and asks
for what the robot did; a real robot on a measured floor would answer through the same method.
"""

import json
from pathlib import Path

import click

from gaitkit.sim.measurements import Walk

__all__ = ["ASK", "NEXT_GAIT", "AskWalker", "true_robot"]

#: ``--anytime-robot ask``: a person walks each gait and types the measurements.
ASK = "ask"
#: The gait file :class:`AskWalker` writes for the walk it asks about, in the run's directory.
NEXT_GAIT = "walk-next.json"
#: Measurements beyond these are typing errors (as in a measurements CSV: 100 m, ten revolutions).
_LIMITS = {"distance": 10_000.0, "lateral": 10_000.0, "heading": 3600.0}


class AskWalker:
    """Asks a person for each walk: ``prompt`` and ``echo`` are click's (a test feeds them answers)."""

    def __init__(self, directory, prompt=None, echo=None):
        self.directory = Path(directory)
        self._prompt, self._echo = prompt, echo

    def prompt(self, *args, **kwargs):
        return (self._prompt or click.prompt)(*args, **kwargs)

    def echo(self, *args, **kwargs):
        return (self._echo or click.echo)(*args, **kwargs)

    def walk(self, labelled, activations):
        from gaitkit.sim.files import write_atomic

        walks = []
        for label, sequence in labelled:
            path = self.directory / NEXT_GAIT
            # Any gait command reads it (a gait under "expanded"): upload it, export it, show it.
            write_atomic(path, json.dumps({"label": label, "activations": activations,
                                           "expanded": sequence.marked()}) + "\n")
            words = " ".join(f"0x{a:03X}" if a >= 0 else str(a) for a in sequence.marked())
            self.echo(f"walk {label} for {activations} activations ({activations / 10:g} s) from the start "
                      f"posture: [{words}], written to {path}", err=True)
            distance = self._number("distance along the starting heading (cm)", "distance", required=True)
            lateral = self._number("lateral drift, + to the left (cm, empty: not measured)", "lateral")
            heading = self._number("heading change, + counter-clockwise (deg, empty: not measured)", "heading")
            walks.append(Walk(sequence, activations, distance, lateral, heading, label))
        return walks

    def _number(self, text, kind, required=False):
        limit = _LIMITS[kind]
        while True:
            answer = self.prompt(text, default="" if not required else None, show_default=False, err=True)
            answer = str(answer).strip()
            if not answer and not required:
                return None
            try:
                value = float(answer)
            except ValueError:
                value = None
            if value is not None and abs(value) <= limit:
                return value
            self.echo(f"expected a number within +-{limit:g}, got {answer!r}", err=True)


def true_robot(spec, directory, recorded=None):
    """The walker and its record (``truth``) for ``--anytime-robot SPEC``: :data:`ASK`, or a robot TOML whose
    physics plays the true robot. ``recorded`` (a resumed run's record) must match: the same kind, and for a
    file the same digest."""
    from gaitkit.sim.errors import InputError

    if recorded is not None and spec is None:
        spec = ASK if recorded.get("kind") == ASK else recorded.get("source")
    if not isinstance(spec, str):
        raise InputError(None, "--anytime-robot", "the checkpoint does not say which true robot the run learns from")
    if spec == ASK:
        truth = {"kind": ASK, "source": ASK}
        walker = AskWalker(directory)
    else:
        from gaitkit.sim.physics.walker import PhysicsWalker
        from gaitkit.sim.robot import load_robot

        robot = load_robot(spec)
        truth = {"kind": "physics", "source": str(spec), "name": robot.name, "sha256": robot.digest}
        walker = PhysicsWalker(robot)
    if recorded is not None and (recorded.get("kind"), recorded.get("sha256")) != (truth["kind"], truth.get("sha256")):
        raise InputError(spec, "--anytime-robot", "is not the true robot the run was learning from")
    return walker, truth
