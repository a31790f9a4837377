"""gaitkit: evolve hexapod gaits with a Cyclic Genetic Algorithm and play them from an FPGA.

The one import package of the distribution. Its libraries are the subpackages ``gaitkit.sim``,
``gaitkit.cga``, ``gaitkit.gait_compiler`` and ``gaitkit.hdl`` (kept in the top-level folders ``sim/``, ``cga/``,
... of the source tree and mapped here by ``pyproject.toml``); the command line is ``gaitkit.cli`` and
``gaitkit.commands``, which the libraries never import.

The notebook API (:mod:`gaitkit.api`, docs/api.md) is reachable from here, ``gaitkit.evolve(...)`` and so on,
but loaded only on first use: importing ``gaitkit`` (as the command line and every library do) defines nothing
but the version and costs nothing.
"""

__version__ = "0.1.0"

#: The notebook API's names, loaded from gaitkit.api on first use.
_API = ("Evolution", "Gait", "compile_image", "default_robot", "evolve", "hdl_check", "load_gait", "load_robot",
        "physics", "show", "simulate", "track", "verify")

__all__ = ["__version__", *_API]


def __getattr__(name):
    if name in _API:
        from . import api

        return getattr(api, name)
    raise AttributeError(f"module 'gaitkit' has no attribute {name!r}")


def __dir__():
    return sorted([*globals(), *_API])
