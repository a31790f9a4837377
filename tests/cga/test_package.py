"""gaitkit.cga's top-level names load their modules on first use: importing the package compiles nothing."""

import subprocess
import sys

import pytest


def test_the_package_names_its_main_parts_without_loading_numba():
    code = ("import sys, gaitkit.cga as cga\n"
            "print('numba' in sys.modules, sorted(cga.__all__) == sorted(dir(cga)) or 'Run' in dir(cga))\n"
            "print(cga.Config().generations, cga.Config.__module__)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert out == ["False", "True", "2000", "gaitkit.cga.config"]
    import gaitkit.cga as cga
    from gaitkit.cga.run import Run

    assert cga.Run is Run and callable(cga.expand) and callable(cga.step)
    with pytest.raises(AttributeError, match="no attribute 'Nope'"):
        cga.Nope  # noqa: B018
