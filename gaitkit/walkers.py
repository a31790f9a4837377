"""The true robots ``evolve --anytime-robot`` learns from: the physics stand-in of a robot file, or a person.

Each is a walker (:mod:`gaitkit.cga.anytime`): ``walk(labelled, activations)`` returns one
:class:`~gaitkit.sim.measurements.Walk` per ``(label, sequence)``. :class:`AskWalker` is the interactive one:
it writes the gait to walk as a gait file (for ``gaitkit upload`` or ``gaitkit export``), prints it and asks
for what the robot did; a real robot on a measured floor would answer through the same method.
"""

import json
import math
import sys
from pathlib import Path

import click

from gaitkit.cga.results import NEXT_GAIT
from gaitkit.sim.errors import InputError
from gaitkit.sim.measurements import Walk

__all__ = ["ASK", "NEXT_GAIT", "AnswersEnded", "AskWalker", "true_robot"]

#: ``--anytime-robot ask``: a person walks each gait and types the measurements.
ASK = "ask"


class AnswersEnded(InputError):
    """Standard input ended before a walk was answered: bad input (exit 2), which the command line raises again
    with how to resume after keeping a checkpoint."""

    def __init__(self, label, column):
        super().__init__("<stdin>", label, f"the input ended before its {column} was given")
        self.label, self.column = label, column


class AskWalker:
    """Asks a person for each walk, on standard error, reading the answers from standard input (``read``: a
    function returning the next line, for tests). A Ctrl-C at a question is a KeyboardInterrupt like any other
    (the run keeps the walks answered and says how to resume); input that ends before a walk is answered is bad
    input, naming the walk."""

    def __init__(self, directory, read=None, echo=None):
        for name, value in (("read", read), ("echo", echo)):
            if value is not None and not callable(value):
                raise TypeError(f"{name} must be a function or None, got {value!r}")
        self.directory = Path(directory)
        self._read, self._echo = read, echo

    def echo(self, text, nl=True):
        (self._echo or click.echo)(text, nl=nl, err=True)

    def walk(self, labelled, activations):
        from gaitkit.sim.files import write_atomic
        from gaitkit.sim.robot import ACTIVATION_MS

        walks = []
        for label, sequence in labelled:
            path = self.directory / NEXT_GAIT
            # Any gait command reads it (a gait under "expanded"): upload it, export it, show it.
            write_atomic(path, json.dumps({"label": label, "activations": activations,
                                           "expanded": sequence.marked()}) + "\n")
            words = " ".join(f"0x{a:03X}" if a >= 0 else str(a) for a in sequence.marked())
            seconds = activations * ACTIVATION_MS / 1000
            self.echo(f"walk {label} for {activations} activations ({seconds:g} s) from the start "
                      f"posture: [{words}], written to {path}")
            values = [self._number(label, question, column, required=column == "distance_cm")
                      for question, column in _QUESTIONS]
            walks.append(Walk(sequence, activations, *values, label))
        return walks

    def _number(self, label, question, column, required):
        from gaitkit.sim.measurements import MEASURED_LIMITS, plausible

        limit = MEASURED_LIMITS[column]
        while True:
            self.echo(f"{question}: ", nl=False)
            line = (self._read or _read_line)()
            if line == "":
                self.echo("")       # end the question's line: the error stands on its own
                raise AnswersEnded(label, column)
            answer = line.strip()
            if not answer and not required:
                return None
            try:
                value = float(answer)
            except ValueError:
                value = math.nan
            if plausible(column, value):
                return value
            self.echo(f"expected a number within +-{limit:g}, got {answer!r}")


#: What :class:`AskWalker` asks about each walk, and the measurements column each answer fills.
_QUESTIONS = (("distance along the starting heading (cm)", "distance_cm"),
              ("lateral drift, + to the left (cm; empty: not measured)", "lateral_cm"),
              ("heading change, + counter-clockwise (deg; empty: not measured)", "heading_deg"))


def _read_line():
    """The next line of standard input, "" at its end."""
    return sys.stdin.readline()


def true_robot(spec, directory, recorded=None):
    """The walker and its record (``truth``) for ``--anytime-robot SPEC``: :data:`ASK`, or a robot TOML whose
    physics plays the true robot. ``recorded`` (a resumed run's record) must match: the same kind, and for a
    file the same digest."""
    given = spec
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

        try:
            robot = load_robot(spec)
        except InputError as exc:
            if given is None:       # the checkpoint's path, relative to where the run started
                raise InputError(exc.source, exc.field, f"{exc.problem} (the true robot the checkpoint names; "
                                                        "pass --anytime-robot FILE)") from None
            raise
        truth = {"kind": "physics", "source": str(spec), "name": robot.name, "sha256": robot.digest}
        walker = PhysicsWalker(robot)
    if recorded is not None and (recorded.get("kind"), recorded.get("sha256")) != (truth["kind"], truth.get("sha256")):
        raise InputError(spec, "--anytime-robot", "is not the true robot the run was learning from")
    return walker, truth
