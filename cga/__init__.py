"""The Cyclic Genetic Algorithm: chromosomes, operators and evolution (built on ``gaitkit.sim``)."""
