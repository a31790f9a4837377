"""The Cyclic Genetic Algorithm: chromosomes, their expansion, the generation's operators and whole runs.

The names below load from their modules on first use (PEP 562), so ``import gaitkit.cga.config`` (which the
command line's ``--help`` does) does not compile the numba kernels the operators need.

* :class:`Config` (``cga.config``): everything but the robot and the seed that determines a run;
* :func:`init`, :func:`ask`, :func:`tell`, :func:`step` (``cga.evolution``): one generation, readable;
* :class:`Run` (``cga.run``): populations evolving, compiled, with statistics and snapshots;
* :class:`Chromosome`, :func:`parse_chromosome` (``cga.chromosome``) and :func:`expand` (``cga.expansion``);
* :func:`run_paper_experiment` (``cga.experiment``): the paper's five populations.
"""

_NAMES = {
    "Config": "config", "ConfigError": "config",
    "init": "evolution", "ask": "evolution", "tell": "evolution", "step": "evolution", "restart": "evolution",
    "Run": "run", "warm_up": "run",
    "Chromosome": "chromosome", "parse_chromosome": "chromosome",
    "expand": "expansion",
    "run_paper_experiment": "experiment",
}

__all__ = sorted(_NAMES)


def __getattr__(name):
    if name in _NAMES:
        import importlib

        return getattr(importlib.import_module(f".{_NAMES[name]}", __name__), name)
    raise AttributeError(f"module 'gaitkit.cga' has no attribute {name!r}")


def __dir__():
    return sorted([*globals(), *_NAMES])
