"""gaitkit: evolve hexapod gaits with a Cyclic Genetic Algorithm and play them from an FPGA.

This package is the command-line application; the libraries are ``sim``, ``cga``, ``gait_compiler``
and ``hdl``, which never import it.
"""

__version__ = "0.1.0"
