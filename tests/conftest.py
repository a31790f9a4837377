"""Shared test set-up. The command runner is :func:`tests.cli.gaitkit` (a module, so tests can import it);
robot and gait builders are in :mod:`tests.robots` and :mod:`tests.gait_compiler.sequences`."""

import importlib.abc
import os
import signal
import subprocess
import sys

import pytest

#: The source tree's folders, which are importable from the repository root but are not the installed
#: packages: a test importing one would test (or patch) a second copy of a module.
_FOLDERS = {"sim", "cga", "hdl", "gait_compiler", "robots"}


class _SourceFolderGuard(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if path is None and name in _FOLDERS:
            raise ImportError(f"import gaitkit.{name}, not the source folder {name!r}")
        return None


sys.meta_path.insert(0, _SourceFolderGuard())

# MuJoCo picks its rendering backend when first imported; a test may import it before gaitkit.sim.physics does.
from gaitkit.sim.physics.render import prefer_offscreen  # noqa: E402

prefer_offscreen()

# The Ctrl-C tests need SIGINT delivered, here and in the processes the tests start. A shell that runs the suite
# as a background job (no job control, as in some CI scripts) starts it with SIGINT ignored; Python then leaves
# it ignored, and so does every child. A handler of our own is reset to the default in a child at exec.
if signal.getsignal(signal.SIGINT) == signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)


@pytest.fixture(scope="session", autouse=True)
def _simulator_cache(tmp_path_factory):
    """Compiled CXXRTL simulators (gaitkit.hdl.simcache) cached for this run only, shared by its workers:
    the tests neither read nor fill the user's cache."""
    root = tmp_path_factory.getbasetemp()
    if os.environ.get("PYTEST_XDIST_WORKER"):
        root = root.parent          # the run's folder, above each worker's own
    os.environ.setdefault("GAITKIT_CACHE_DIR", str(root / "gaitkit-cache"))


@pytest.fixture(scope="session")
def default_robot():
    """The bundled nominal ServoBot (parsed once per session; a frozen value)."""
    from gaitkit.sim.robot import default_robot as bundled

    return bundled()


#: Tests of whole systems outside Python: the toolchains (Yosys, nextpnr, g++ for CXXRTL, Verilator), a pip
#: install, and real processes killed mid-run. ``make test`` runs them all; ``make test-fast`` leaves them out
#: for a quick loop while editing.
SYSTEM = (
    "tests/test_install.py",
    "tests/gaitkit/test_build_cli.py",
    "tests/gaitkit/test_verify_cli.py",
    "tests/hdl/test_cxxrtl.py",
    "tests/hdl/test_fullrate.py",
    "tests/hdl/test_simboard.py",
    "tests/gaitkit/test_report_browser.py",
    "tests/hdl/test_verilog.py",
    "tests/gaitkit/test_evolve.py::test_resume_after_sigkill_and_ctrl_c_matches_an_uninterrupted_run",
    "tests/gaitkit/test_evolve.py::test_kills_inside_checkpoint_writes_leave_nothing_behind",
    "tests/gaitkit/test_sweep.py::test_a_killed_worker_loses_nothing_and_changes_nothing",
    "tests/gaitkit/test_sweep.py::test_a_killed_sweep_run_again_skips_its_finished_runs",
)


#: What the first use of each toolchain compiles on a fresh machine (numba's kernels, about 70 s on one core;
#: the WebAssembly Yosys, about 60 s on both; Amaranth's own Yosys and nextpnr, a few s), as commands.
_WARM_UPS = (
    [sys.executable, "-c", "from gaitkit.cga.run import warm_up; warm_up()"],
    [sys.executable, "-c", "from gaitkit.hdl.toolchain import find_tool; import subprocess; "
                           "subprocess.run([find_tool('yosys'), '-V'], capture_output=True)"],
    [sys.executable, "-c", "from gaitkit.hdl.toolchain import find_tool; import subprocess; "
                           "subprocess.run([find_tool('nextpnr-ice40'), '--version'], capture_output=True)"],
    [sys.executable, "-c", "from amaranth.back import verilog; from amaranth.hdl import Module; "
                           "verilog.convert(Module(), ports=[])"],
)


def _warm_up_toolchains():
    """Compile (or, warm, load from their caches: about 2 s) every toolchain once, all at once, before the
    workers start. Left to the tests, each worker compiles each toolchain on its first use, both at the same
    time: on a fresh 2-core machine that cost about 90 s of the suite's 5 minutes. A warm-up that fails is
    ignored: the tests that need the tool report the failure themselves."""
    warm_ups = [subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
                for command in _WARM_UPS]
    for process in warm_ups:
        process.wait()


def pytest_configure(config):
    config.addinivalue_line("markers", "system: a test of toolchains, installs or killed processes (see conftest)")
    if not hasattr(config, "workerinput") and not config.option.collectonly:
        _warm_up_toolchains()


#: The slowest files, slowest first (CPU seconds measured on a fresh run, 2026-12-21), which the two workers start
#: with; the many quick files come after them and fill in, so that both workers finish at about the same time.
#: (xdist's own order, most tests first, left these few-test files to the end, one worker idle meanwhile.)
SLOW = (
    "tests/hdl/test_controller.py",         # 65: Amaranth's simulator
    "tests/gaitkit/test_verify_cli.py",     # 53: the tripod's and the wave's CXXRTL builds, which others reuse
    "tests/gaitkit/test_build_cli.py",      # 36: two bitstreams
    "tests/gaitkit/test_report.py",         # 45: physics walks of the best gaits, one verify of the tripod
    "tests/sim/test_calibration.py",        # 30: a 900-evaluation fit
    "tests/cga/test_fitness.py",            # 35
    "tests/hdl/test_cxxrtl.py",             # 30
    "tests/hdl/test_fullrate.py",           # 27
    "tests/hdl/test_simboard.py",           # 27
    "tests/gaitkit/test_evolve_anytime.py",  # 25: physics walks, refits, subprocess kills
    "tests/gaitkit/test_sweep.py",          # 20
    "tests/gaitkit/test_evolve.py",         # 18
    "tests/cga/test_experiment.py",         # 17
    "tests/hdl/test_simcache.py",           # 15
    "tests/gaitkit/test_report_browser.py",  # 17: headless Chromium
    "tests/gaitkit/test_calibrate.py",      # 15
    "tests/gaitkit/test_api.py",            # 12: the notebook's whole pipeline
)


def pytest_collection_modifyitems(config, items):
    for item in items:
        if item.nodeid.startswith(SYSTEM):
            item.add_marker(pytest.mark.system)
    # Stable: each file's tests keep their order, and the other files theirs (pyproject.toml's addopts keep xdist
    # from reordering the files again).
    rank = {path: n for n, path in enumerate(SLOW)}
    items.sort(key=lambda item: rank.get(item.nodeid.split("::")[0], len(SLOW)))
