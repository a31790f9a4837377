"""Measured walks: what a robot did when it played a gait, from a tape measure or from the physics stand-in.

A measurements CSV (docs/calibration.md) has one row per walk and a header naming its columns::

    gait,activations,distance_cm,lateral_cm,heading_deg
    gaits/tripod.json,100,24.8,-0.4,1.5
    gaits/wave.json,100,4.1,,

``gait`` is a gait file (relative to the CSV's folder, or absolute), ``activations`` how many it played,
``distance_cm`` how far the body moved along its starting heading. ``lateral_cm`` (positive to the robot's left)
and ``heading_deg`` (positive counter-clockwise, a left turn) are optional columns; an empty cell means "not
measured". Lines whose first cell starts with ``#`` are comments. Every problem is one line naming the file,
the row (its line number) and the column.
"""

import csv
import io
import math
from dataclasses import dataclass
from pathlib import Path

from .errors import InputError, shown
from .files import read_bytes

__all__ = ["COLUMNS", "MAX_WALK_ACTIVATIONS", "MEASURED_LIMITS", "REQUIRED_COLUMNS", "Walk", "plausible",
           "read_measurements", "walk_problem"]

#: The columns a measurements CSV may have, and those it must.
COLUMNS = ("gait", "activations", "distance_cm", "lateral_cm", "heading_deg")
REQUIRED_COLUMNS = ("gait", "activations", "distance_cm")
#: The longest walk a row may describe (10,000 activations: 17 minutes of walking).
MAX_WALK_ACTIVATIONS = 10_000
#: Measured values beyond these are typing errors, not walks (100 m; ten revolutions).
MEASURED_LIMITS = {"distance_cm": 10_000.0, "lateral_cm": 10_000.0, "heading_deg": 3600.0}


def plausible(column, value):
    """True if ``value`` can be a measured ``column`` (a :data:`MEASURED_LIMITS` key): a finite number within
    its limit. The one rule the CSV reader, the asking walker and anytime learning's checks apply."""
    return (not isinstance(value, bool) and isinstance(value, (int, float)) and math.isfinite(value)
            and abs(value) <= MEASURED_LIMITS[column])


def walk_problem(walk):
    """Why ``walk`` cannot be a measured :class:`Walk` (a distance that is not :func:`plausible`, a drift or
    turn that is neither ``None`` nor plausible), or None."""
    for column, value in zip(("distance_cm", "lateral_cm", "heading_deg"), walk.measured(), strict=True):
        if (value is not None or column == "distance_cm") and not plausible(column, value):
            return f"{column} must be finite and within +-{MEASURED_LIMITS[column]:g}, got {value!r}"
    return None


@dataclass(frozen=True)
class Walk:
    """One walk: the gait played, for how long, and what was measured (``None``: not measured)."""

    sequence: object            #: the :class:`~sim.sequence.ActivationSequence` played
    activations: int            #: activations played from the start posture
    distance_cm: float          #: along the starting heading
    lateral_cm: float | None = None     #: across it, positive to the left
    heading_deg: float | None = None    #: heading change, positive counter-clockwise
    label: str = ""             #: where it came from (a gait file, a probe's name)

    def measured(self):
        """``(distance, lateral, heading)`` with ``None`` for what was not measured."""
        return self.distance_cm, self.lateral_cm, self.heading_deg


def read_measurements(path, load_gait):
    """The :class:`Walk` of every row of the measurements CSV at ``path``; ``load_gait(path)`` turns a gait
    file into an activation sequence (the CLI's loader, which knows every gait format)."""
    path = Path(path)
    raw = read_bytes(path, "measurements file")
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise InputError(path, None, "not UTF-8 text") from None
    rows = []
    reader = csv.reader(io.StringIO(text))
    try:
        # Numbered by the line each row starts on (a quoted cell may span lines), as an editor shows it.
        start = 1
        for row in reader:
            if row and any(cell.strip() for cell in row) and not row[0].lstrip().startswith("#"):
                rows.append((start, row))
            start = reader.line_num + 1
    except csv.Error as exc:
        raise InputError(path, f"row {reader.line_num}", f"not CSV: {exc}") from None
    if not rows:
        raise InputError(path, None, f"empty: expected a header ({','.join(REQUIRED_COLUMNS)}, ...) and walks")
    header_line, header = rows[0]
    names = [cell.strip() for cell in header]
    for index, name in enumerate(names):
        if name not in COLUMNS:
            raise InputError(path, f"row {header_line}, column {index + 1}",
                             f"unknown column {shown(name)}; known: {', '.join(COLUMNS)}")
        if names.index(name) != index:
            raise InputError(path, f"row {header_line}, column {index + 1}", f"column {name} given twice")
    for name in REQUIRED_COLUMNS:
        if name not in names:
            raise InputError(path, f"row {header_line}", f"missing column {name}")
    if len(rows) == 1:
        raise InputError(path, None, "no walks: only a header")
    return [_walk(path, line, names, row, load_gait) for line, row in rows[1:]]


def _walk(path, line, names, row, load_gait):
    if len(row) != len(names):
        raise InputError(path, f"row {line}", f"has {len(row)} cells, the header {len(names)}")
    cells = {name: cell.strip() for name, cell in zip(names, row, strict=True)}

    def where(column):
        return f"row {line}, column {column}"

    gait = cells["gait"]
    if not gait:
        raise InputError(path, where("gait"), "empty: name a gait file")
    gait_path = Path(gait) if Path(gait).is_absolute() else path.parent / gait
    if not gait_path.is_file():
        raise InputError(path, where("gait"), f"no such gait file {shown(str(gait_path))}")
    try:
        activations = int(cells["activations"])
    except ValueError:
        raise InputError(path, where("activations"),
                         f"must be an integer, got {shown(cells['activations'])}") from None
    if not 1 <= activations <= MAX_WALK_ACTIVATIONS:
        raise InputError(path, where("activations"), f"must lie in [1, {MAX_WALK_ACTIVATIONS}], got {activations}")
    values = {}
    for column in ("distance_cm", "lateral_cm", "heading_deg"):
        cell = cells.get(column, "")
        if not cell:
            if column == "distance_cm":
                raise InputError(path, where(column), "empty: every walk needs its distance")
            values[column] = None
            continue
        try:
            value = float(cell)
        except ValueError:
            raise InputError(path, where(column), f"must be a number, got {shown(cell)}") from None
        if not plausible(column, value):
            raise InputError(path, where(column),
                             f"must be finite and within +-{MEASURED_LIMITS[column]:g}, got {shown(cell)}")
        values[column] = value
    try:
        sequence = load_gait(gait_path)
    except InputError as exc:       # the gait file's own problem, said with the row that names it
        raise InputError(path, where("gait"), f"{gait}: {exc.line()}") from None
    return Walk(sequence=sequence, activations=activations, label=gait, **values)
