# amaranth: UnusedElaboratable=no
"""Verilog output: converts for the bundled and random robots and passes Verilator's lint."""

import os
import shutil
import subprocess

import numpy as np
import pytest
from gaitkit.gait_compiler import compile_sequence
from gaitkit.hdl import GaitController
from gaitkit.hdl.verilog import TOP_NAME, VERILATOR_LINT_FLAGS, to_verilog
from gaitkit.sim.robot import default_robot
from gaitkit.sim.sequence import ActivationSequence

from tests.robots import random_robot

# CI installs Verilator (.ci/run) and must run this; elsewhere it is skipped if Verilator is missing.
needs_verilator = pytest.mark.skipif(shutil.which("verilator") is None and not os.environ.get("CI"),
                                     reason="verilator not installed (CI installs it)")


@needs_verilator
@pytest.mark.parametrize("seed", range(3))
def test_verilator_lint(tmp_path, seed):
    rng = np.random.default_rng(seed)
    robot = default_robot() if seed == 0 else random_robot(rng)
    sequence = ActivationSequence((0x123,), tuple(int(a) for a in rng.integers(0, 4096, size=5)))
    image = compile_sequence(sequence, rle=bool(seed % 2), depth=int(rng.choice([64, 256])))
    controller = GaitController(robot, image, [12e6, 48e6, 120e3][seed], debug=seed != 2)
    path = tmp_path / "gait_top.v"
    path.write_text(to_verilog(controller, {"seed": seed}))
    result = subprocess.run(["verilator", *VERILATOR_LINT_FLAGS, "--top-module", TOP_NAME, str(path)],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
