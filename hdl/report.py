"""The resource report of an iCE40 build: logic cells, flip-flops, block RAMs, I/O pins and Fmax.

Three sources, all written by the build: nextpnr's ``--report`` JSON (utilisation after packing, achieved
Fmax per clock), Yosys's ``stat -json`` after ``synth_ice40`` (flip-flops, LUT4s and carries before
packing), and nextpnr's log, whose "Device utilisation" table and last "Max frequency" line say the same
as the JSON and are used to cross-check it.
"""

import json
import re
from dataclasses import asdict, dataclass
from pathlib import Path

__all__ = ["ModuleCells", "ReportError", "ResourceReport", "module_breakdown", "parse_module_stat",
           "parse_nextpnr_log", "parse_nextpnr_report", "parse_yosys_stat", "read_report"]

_FLIP_FLOP = re.compile(r"^SB_DFF[A-Z]*$")
_LOG_UTILISATION = re.compile(r"^Info:\s+(\w+):\s+(\d+)/\s*(\d+)\s+\d+%\s*$")
_LOG_FMAX = re.compile(r"^Info: Max frequency for clock '([^']+)': ([\d.]+) MHz \((PASS|FAIL) at ([\d.]+) MHz\)")


class ReportError(ValueError):
    """A tool's report is missing or not in the expected form; names the file and what is wrong."""


@dataclass(frozen=True)
class ResourceReport:
    """What one build used, against what the device has, and how fast it can run."""

    board: str
    device: str
    logic_cells: int            #: ICESTORM_LC used (LUT4 + carry + flip-flop packed per cell)
    logic_cells_available: int
    flip_flops: int             #: SB_DFF* cells after synthesis
    lut4: int                   #: SB_LUT4 cells after synthesis
    carries: int                #: SB_CARRY cells after synthesis
    block_rams: int             #: ICESTORM_RAM used (4 kbit each)
    block_rams_available: int
    io_pins: int                #: SB_IO used (servos, LED, clock, button)
    io_pins_available: int
    fmax_mhz: float             #: the lowest achieved Fmax over the design's clocks
    clock_mhz: float            #: the board clock it was constrained to
    clock: str                  #: the clock net the Fmax belongs to

    @property
    def fmax_ratio(self):
        """Achieved Fmax over the board clock."""
        return self.fmax_mhz / self.clock_mhz

    def to_dict(self):
        """A JSON-ready dict, with the Fmax ratio."""
        return {**asdict(self), "fmax_ratio": round(self.fmax_ratio, 3)}

    def lines(self):
        """The human-readable report, one resource per line."""
        def used(n, of):
            return f"{n:5d} / {of:5d}  ({100 * n / of:4.1f}%)" if of else f"{n:5d}"
        return [
            f"board        {self.board} ({self.device})",
            f"logic cells  {used(self.logic_cells, self.logic_cells_available)}",
            f"flip-flops   {self.flip_flops:5d}          (LUT4 {self.lut4}, carry {self.carries})",
            f"block RAMs   {used(self.block_rams, self.block_rams_available)}",
            f"I/O pins     {used(self.io_pins, self.io_pins_available)}",
            f"Fmax         {self.fmax_mhz:7.2f} MHz vs the {self.clock_mhz:g} MHz board clock "
            f"({self.fmax_ratio:.1f}x, clock {self.clock})",
        ]


def _load_json(path):
    path = Path(path)
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise ReportError(f"{path}: cannot read: {exc.strerror or exc}") from None
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ReportError(f"{path}: not valid JSON: {exc}") from None


def parse_nextpnr_report(path):
    """``(utilisation, fmax)`` from nextpnr's ``--report`` JSON.

    ``utilisation`` maps a bel type (``ICESTORM_LC``, ``ICESTORM_RAM``, ``SB_IO``, ...) to ``(used,
    available)``; ``fmax`` maps each clock to ``(achieved MHz, constraint MHz)``.
    """
    data = _load_json(path)
    try:
        utilisation = {kind: (int(v["used"]), int(v["available"])) for kind, v in data["utilization"].items()}
        fmax = {clock: (float(v["achieved"]), float(v["constraint"])) for clock, v in data["fmax"].items()}
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        raise ReportError(f"{path}: not a nextpnr report (missing or bad {exc})") from None
    if "ICESTORM_LC" not in utilisation:
        raise ReportError(f"{path}: no ICESTORM_LC utilisation: not an iCE40 nextpnr report")
    return utilisation, fmax


def parse_yosys_stat(path):
    """Cell counts by type from Yosys's ``stat -json`` output (the whole flattened design)."""
    data = _load_json(path)
    try:
        cells = data["design"]["num_cells_by_type"]
        return {str(kind): int(count) for kind, count in cells.items()}
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        raise ReportError(f"{path}: not a Yosys stat -json report (missing or bad {exc})") from None


def parse_nextpnr_log(path):
    """``(utilisation, fmax)`` from nextpnr's log, as in :func:`parse_nextpnr_report`.

    The log prints the Fmax after placement and again after routing; the last (routed) one wins.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8", errors="replace")
    except OSError as exc:
        raise ReportError(f"{path}: cannot read: {exc.strerror or exc}") from None
    utilisation, fmax = {}, {}
    in_table = False
    for line in text.splitlines():
        if line.startswith("Info: Device utilisation:"):
            in_table, utilisation = True, {}
            continue
        match = _LOG_UTILISATION.match(line) if in_table else None
        if match:
            utilisation[match[1]] = (int(match[2]), int(match[3]))
            continue
        in_table = False
        match = _LOG_FMAX.match(line)
        if match:
            fmax[match[1]] = (float(match[2]), float(match[4]))
    if "ICESTORM_LC" not in utilisation or not fmax:
        raise ReportError(f"{path}: no device utilisation table or Max frequency line: not a nextpnr-ice40 log")
    return utilisation, fmax


def read_report(build_dir, name, board, device):
    """The :class:`ResourceReport` of build ``name`` in ``build_dir``, cross-checked against the log."""
    build_dir = Path(build_dir)
    utilisation, fmax = parse_nextpnr_report(build_dir / f"{name}.nextpnr.json")
    log_utilisation, log_fmax = parse_nextpnr_log(build_dir / f"{name}.tim")
    if log_utilisation.get("ICESTORM_LC") != utilisation["ICESTORM_LC"]:
        raise ReportError(f"{build_dir / name}.tim: logic cells {log_utilisation.get('ICESTORM_LC')} disagree "
                          f"with the report JSON's {utilisation['ICESTORM_LC']}")
    if not fmax:
        raise ReportError(f"{build_dir / name}.nextpnr.json: no clock constraint, so no Fmax")
    cells = parse_yosys_stat(build_dir / f"{name}.stat.json")
    clock = min(fmax, key=lambda c: fmax[c][0])
    achieved, constraint = fmax[clock]
    if clock in log_fmax and abs(log_fmax[clock][0] - achieved) > 0.01 * achieved:
        raise ReportError(f"{build_dir / name}.tim: Fmax {log_fmax[clock][0]} MHz disagrees with the report "
                          f"JSON's {achieved} MHz")
    lc, lc_of = utilisation["ICESTORM_LC"]
    ram, ram_of = utilisation.get("ICESTORM_RAM", (0, 0))
    pins, pins_of = utilisation.get("SB_IO", (0, 0))
    return ResourceReport(
        board=board, device=device, logic_cells=lc, logic_cells_available=lc_of,
        flip_flops=sum(n for kind, n in cells.items() if _FLIP_FLOP.match(kind)),
        lut4=cells.get("SB_LUT4", 0), carries=cells.get("SB_CARRY", 0),
        block_rams=ram, block_rams_available=ram_of, io_pins=pins, io_pins_available=pins_of,
        fmax_mhz=round(achieved, 2), clock_mhz=round(constraint, 3), clock=clock)


@dataclass(frozen=True)
class ModuleCells:
    """One module's own iCE40 cells (its submodules not included), from an unflattened synthesis."""

    module: str
    lut4: int
    carries: int
    flip_flops: int
    block_rams: int

    @property
    def total(self):
        return self.lut4 + self.carries + self.flip_flops


def parse_module_stat(path):
    """Per-module :class:`ModuleCells` from a Yosys ``stat -json`` of an unflattened design, biggest first."""
    data = _load_json(path)
    try:
        modules = data["modules"]
        rows = []
        for name, stat in modules.items():
            cells = stat.get("num_cells_by_type", {})
            rows.append(ModuleCells(
                module=name.lstrip("\\"), lut4=int(cells.get("SB_LUT4", 0)), carries=int(cells.get("SB_CARRY", 0)),
                flip_flops=sum(int(n) for kind, n in cells.items() if _FLIP_FLOP.match(kind)),
                block_rams=sum(int(n) for kind, n in cells.items() if kind.startswith("SB_RAM40"))))
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        raise ReportError(f"{path}: not a Yosys stat -json report (missing or bad {exc})") from None
    return sorted(rows, key=lambda row: -row.total)


def module_breakdown(component, work_dir, family="hx", name="top"):
    """Synthesise ``component`` for the iCE40 ``family`` (``synth_ice40 -device``: ``hx``, ``lp`` or ``u``)
    without flattening and return each module's :class:`ModuleCells`, biggest first: where the cells go."""
    if family not in ("hx", "lp", "u"):
        raise ValueError(f"family must be hx, lp or u, got {family!r}")
    from amaranth.back import verilog

    from .toolchain import run_tool

    work_dir = Path(work_dir)
    work_dir.mkdir(parents=True, exist_ok=True)
    (work_dir / f"{name}.v").write_text(verilog.convert(component, name=name), encoding="utf-8")
    run_tool("yosys", ["-q", "-p", f"read_verilog {name}.v; synth_ice40 -device {family} -noflatten -top {name}; "
                                   f"tee -q -o {name}.modules.json stat -json"],
             cwd=work_dir, log_path=work_dir / "breakdown.log")
    return parse_module_stat(work_dir / f"{name}.modules.json")
