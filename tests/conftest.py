"""Shared test set-up. The command runner is :func:`tests.cli.gaitkit` (a module, so tests can import it);
robot and gait builders are in :mod:`tests.robots` and :mod:`tests.gait_compiler.sequences`."""

import importlib.abc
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


@pytest.fixture(scope="session")
def default_robot():
    """The bundled nominal ServoBot (parsed once per session; a frozen value)."""
    from gaitkit.sim.robot import default_robot as bundled

    return bundled()
