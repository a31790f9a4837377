"""gaitkit: evolve hexapod gaits with a Cyclic Genetic Algorithm and play them from an FPGA.

The one import package of the distribution. Its libraries are the subpackages ``gaitkit.sim``,
``gaitkit.cga``, ``gaitkit.gait_compiler`` and ``gaitkit.hdl`` (kept in the top-level folders ``sim/``, ``cga/``,
... of the source tree and mapped here by ``pyproject.toml``); the command line is ``gaitkit.cli`` and
``gaitkit.commands``, which the libraries never import. Nothing but the version is defined here, so importing a
library costs nothing of the CLI.
"""

__version__ = "0.1.0"
