"""The resource report parsers, on real nextpnr-ice40 and Yosys output (tests/hdl/data, from an iCEstick
build of the stand-in controller; the nextpnr JSON with its critical paths left out)."""

import json
import shutil
from pathlib import Path

import pytest
from gaitkit.hdl.report import ReportError, parse_nextpnr_log, parse_nextpnr_report, parse_yosys_stat, read_report

DATA = Path(__file__).parent / "data"


@pytest.fixture
def build_dir(tmp_path):
    for suffix in ("nextpnr.json", "tim", "stat.json"):
        shutil.copy(DATA / f"icestick.{suffix}", tmp_path / f"gaitkit.{suffix}")
    return tmp_path


def test_nextpnr_report_json():
    utilisation, fmax = parse_nextpnr_report(DATA / "icestick.nextpnr.json")
    assert utilisation["ICESTORM_LC"] == (345, 1280)
    assert utilisation["ICESTORM_RAM"] == (0, 16)
    assert utilisation["SB_IO"] == (14, 96)
    assert fmax == {"cd_sync.clk": (pytest.approx(165.04, abs=0.01), pytest.approx(12.0, abs=1e-3))}


def test_nextpnr_log_takes_the_routed_fmax():
    utilisation, fmax = parse_nextpnr_log(DATA / "icestick.tim")
    assert utilisation["ICESTORM_LC"] == (345, 1280)
    assert utilisation["SB_GB"] == (2, 8)
    # The log has the placed estimate (197.59 MHz) first, the routed figure last.
    assert fmax == {"cd_sync.clk": (165.04, 12.0)}


def test_yosys_stat_counts_cells():
    cells = parse_yosys_stat(DATA / "icestick.stat.json")
    assert cells["SB_LUT4"] == 190 and cells["SB_CARRY"] == 199


def test_read_report(build_dir):
    report = read_report(build_dir, "gaitkit", "icestick", "iCE40HX1K-TQ144")
    assert (report.logic_cells, report.logic_cells_available) == (345, 1280)
    assert report.flip_flops == 56
    assert (report.block_rams, report.io_pins) == (0, 14)
    assert report.fmax_mhz == 165.04 and report.clock_mhz == 12.0
    data = report.to_dict()
    assert data["fmax_ratio"] == pytest.approx(165.04 / 12, abs=1e-3)
    json.dumps(data)
    assert any(line.startswith("logic cells    345 /  1280") for line in report.lines())


def test_log_and_json_must_agree(build_dir):
    log = build_dir / "gaitkit.tim"
    log.write_text(log.read_text().replace("ICESTORM_LC:     345/", "ICESTORM_LC:     346/"))
    with pytest.raises(ReportError, match="logic cells .346, 1280. disagree"):
        read_report(build_dir, "gaitkit", "icestick", "iCE40HX1K-TQ144")


@pytest.mark.parametrize(("name", "content", "message"), [
    ("gaitkit.nextpnr.json", "{", "not valid JSON"),
    ("gaitkit.nextpnr.json", '{"utilization": {}}', "not a nextpnr report"),
    ("gaitkit.nextpnr.json", '{"utilization": {}, "fmax": {}}', "no ICESTORM_LC"),
    ("gaitkit.stat.json", '{"modules": {}}', "not a Yosys stat -json report"),
    ("gaitkit.tim", "Info: Program finished normally.\n", "not a nextpnr-ice40 log"),
])
def test_bad_reports_are_named(build_dir, name, content, message):
    (build_dir / name).write_text(content)
    with pytest.raises(ReportError, match=message) as info:
        read_report(build_dir, "gaitkit", "icestick", "iCE40HX1K-TQ144")
    assert name in str(info.value)


def test_missing_report(tmp_path):
    with pytest.raises(ReportError, match="cannot read"):
        read_report(tmp_path, "gaitkit", "icestick", "iCE40HX1K-TQ144")
