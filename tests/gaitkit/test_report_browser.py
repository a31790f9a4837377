"""The report as a browser shows it: headless Chromium loads the page, every image decodes, nothing is wider
than the window, and a screenshot is kept for review (build/test-report/report.png).

The checks run in the page itself: a copy of report.html gets a script that, once the page has loaded, counts
the images that failed to decode and the elements reaching past the window's right edge, and writes the counts
into the DOM, which Chromium then dumps (--dump-dom)."""

import json
import os
import re
import shutil
import subprocess

import pytest
from gaitkit.sim.robot import default_robot

from tests.cli import ROOT, gaitkit
from tests.gaitkit.run_fixtures import write_experiment_dir

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser") or shutil.which("google-chrome")
# CI installs Chromium (.ci/run) and must run this; elsewhere it is skipped if there is no Chromium.
needs_chromium = pytest.mark.skipif(CHROMIUM is None and not os.environ.get("CI"),
                                    reason="chromium not installed (CI installs it)")

_CHECK = """<script>
window.addEventListener("load", () => {
  const images = [...document.images];
  const width = document.documentElement.clientWidth;
  const wide = [...document.body.querySelectorAll("*")].filter(e => e.getBoundingClientRect().right > width + 1);
  document.body.setAttribute("data-check", JSON.stringify({
    images: images.length, broken: images.filter(i => !i.complete || i.naturalWidth === 0).length,
    overflowing: wide.slice(0, 10).map(e => e.tagName), page_width: document.documentElement.scrollWidth, width}));
});
</script>"""


def _chromium(*args):
    return subprocess.run([CHROMIUM, "--headless=new", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
                           *args], capture_output=True, text=True, timeout=120)


@needs_chromium
def test_every_image_loads_nothing_overflows_and_a_screenshot_is_kept(tmp_path):
    write_experiment_dir(tmp_path / "experiment", default_robot(), physics=True)
    result = gaitkit("report", tmp_path / "experiment", "-o", tmp_path / "report")
    assert result.returncode == 0, result.stderr
    page = tmp_path / "report" / "report.html"
    checked = tmp_path / "report" / "check.html"
    checked.write_text(page.read_text().replace("</body>", _CHECK + "</body>"))
    dumped = _chromium("--window-size=1280,1000", "--virtual-time-budget=10000", "--dump-dom", checked.as_uri())
    found = re.search(r'data-check="([^"]*)"', dumped.stdout)
    assert found, dumped.stderr[-2000:]
    check = json.loads(found.group(1).replace("&quot;", '"'))
    assert check["images"] == 7 and check["broken"] == 0, check
    assert check["overflowing"] == [] and check["page_width"] <= check["width"], check
    keep = ROOT / "build" / "test-report"
    keep.mkdir(parents=True, exist_ok=True)
    shot = keep / "report.png"
    taken = _chromium("--window-size=1280,6000", f"--screenshot={shot}", page.as_uri())
    assert taken.returncode == 0 and shot.read_bytes().startswith(b"\x89PNG"), taken.stderr[-2000:]
