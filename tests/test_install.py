"""The distribution as a user installs it: one top-level import package, ``gaitkit``, with its libraries and the
bundled robots beneath it."""

import json
import subprocess
import sys
import venv
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

_LIST = """
import json, sys, sysconfig
from pathlib import Path
print(json.dumps(sorted(p.name for p in Path(sysconfig.get_paths()["purelib"]).iterdir())))
"""

# The libraries import numpy and more, which this install leaves out: look for their modules, import only
# what needs nothing (the package itself and the robots' package data).
_USE = """
import importlib.resources, json
root = importlib.resources.files("gaitkit")
names = ["sim", "sim/physics", "cga", "gait_compiler", "hdl", "commands", "render"]
found = {n: root.joinpath(n, "__init__.py").is_file() for n in names}
robot = importlib.resources.files("gaitkit.robots").joinpath("servobot.toml").read_text()
print(json.dumps({"found": found, "robot": "[[legs]]" in robot, "at": str(root)}))
"""


def _run(python, code):
    # Isolated (-I): neither the working directory nor PYTHONPATH may supply a gaitkit of the source tree.
    result = subprocess.run([str(python), "-I", "-c", code], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout)


def test_a_fresh_install_adds_only_gaitkit(tmp_path):
    # A copy of the tracked files: the build must not leave build/ or egg-info in the working tree.
    source = tmp_path / "source"
    tracked = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True).stdout
    for name in filter(None, tracked.decode().split("\0")):
        if (ROOT / name).is_file():
            (source / name).parent.mkdir(parents=True, exist_ok=True)
            (source / name).write_bytes((ROOT / name).read_bytes())
    # A venv without pip of its own (ensurepip costs about 8 CPU-s): the suite's pip installs into it (--python),
    # the same install into the same site-packages.
    venv.create(tmp_path / "venv", with_pip=False)
    python = tmp_path / "venv" / "bin" / "python"
    before = set(_run(python, _LIST))
    # Non-editable, and without the dependencies: only what this distribution itself puts in site-packages.
    install = subprocess.run([sys.executable, "-m", "pip", "--python", str(python), "install", "--quiet",
                              "--disable-pip-version-check", "--no-deps", str(source)], capture_output=True, text=True,
                             timeout=600)
    assert install.returncode == 0, install.stderr
    added = set(_run(python, _LIST)) - before
    assert {name for name in added if not name.endswith(".dist-info")} == {"gaitkit"}
    assert [name for name in added if name.endswith(".dist-info")] == ["gaitkit-0.1.0.dist-info"]
    used = _run(python, _USE)
    assert used["found"] == dict.fromkeys(used["found"], True) and used["robot"]
    assert Path(used["at"]).is_relative_to(tmp_path / "venv")
