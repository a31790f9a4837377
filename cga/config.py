"""What determines a CGA run besides the robot and the seed: :class:`Config`, checked eagerly.

This module imports neither numba nor numpy, so the command line takes its defaults and its checks from here
without paying for the compiled code's import: a rule is stated once, and the CLI only names the option
(:class:`ConfigError` carries the field it is about).
"""

from dataclasses import asdict, dataclass, fields, replace

from .chromosome import Layout

__all__ = [
    "ADDITIONS", "DEFAULT_SNAPSHOTS", "MAX_GENERATIONS", "MAX_POPULATION", "MAX_SEED", "SCALINGS", "SELECTIONS",
    "Config", "ConfigError", "check_seed", "default_snapshots", "paper_exact",
]

#: The paper's intermediate populations, and the final one.
DEFAULT_SNAPSHOTS = (100, 200, 500, 1000, 2000)
#: Selection methods and proportional scalings; :func:`cga.selection.select` knows a method by its place here.
SELECTIONS = ("proportional", "universal", "tournament")
SCALINGS = ("sigma", "window")
#: Upper bounds that keep a run's arrays and counters far inside memory and int64: a population of 100,000
#: individuals is 1,500 times the paper's, 10 million generations 5,000 times its run.
MAX_POPULATION = 100_000
MAX_GENERATIONS = 10_000_000


class ConfigError(ValueError):
    """A :class:`Config` field's value outside its range: ``field`` names the field, ``problem`` says what is
    wrong, ending with the offending value (``str`` of the error: the field and the problem, as a sentence)."""

    def __init__(self, field, problem, message=None):
        super().__init__(f"{field} {problem}" if message is None else message)
        self.field = field
        self.problem = problem


#: Seeds are non-negative (numpy's SeedSequence refuses others) and fit in int64, as checkpoints record them.
MAX_SEED = 2**63 - 1


def check_seed(seed):
    """``seed`` if it is a run's seed (an integer in 0..MAX_SEED), else :class:`ConfigError` about ``seed``."""
    if isinstance(seed, bool) or not isinstance(seed, int):
        raise TypeError(f"seed must be an integer, got {seed!r}")
    if not 0 <= seed <= MAX_SEED:
        raise ConfigError("seed", f"must lie in 0..{MAX_SEED}, got {seed}")
    return seed


def default_snapshots(generations):
    """The paper's snapshot generations that fall within a run of ``generations``, and its last one."""
    return tuple(sorted({g for g in DEFAULT_SNAPSHOTS if g <= generations} | {generations}))


@dataclass(frozen=True)
class Config:
    """Everything that determines a run besides the robot and the seed (the paper's values by default).

    Every field is checked on construction: a TypeError for a value of the wrong kind, a :class:`ConfigError`
    (a ValueError) for one out of range.
    """

    population: int = 64
    generations: int = 2000
    #: Generations whose champion is kept. None (the default): :func:`default_snapshots` of ``generations``.
    snapshots: tuple | None = None
    tail_length: int = 1
    cycle_length: int = 12
    max_repetitions: int = 7
    selection: str = "proportional"      #: roulette wheel, or "universal" (stochastic universal sampling), "tournament"
    scaling: str = "sigma"               #: fitness scaling of proportional selection, or "window"
    sigma_factor: float = 1.0            #: sigma scaling's weight is 1 + (f - mean) / (sigma_factor * sigma)
    tournament_size: int = 2
    crossover_rate: float = 1.0          #: share of parent pairs recombined (the others are copied)
    gene_crossover: float = 0.25         #: share of recombinations that are gene-by-gene, not circular
    mutation_rate: float = 0.05          #: per gene (replacement) or per gene part (bit flip)
    affecter_rate: float = 0.05          #: per part of the coordinators and inhibitors (bit flip)
    elite: int = 1                       #: best individuals copied unchanged into the next generation
    gene_evaluation: bool = True         #: Gene-by-Gene Evaluation of one or two individuals per generation
    #: Not in the paper: a refined individual replaces the original only if it is not less fit (the paper's
    #: Gene-by-Gene Evaluation "cleans up" the chromosome, whatever the result; False is that).
    gene_evaluation_guard: bool = True
    #: Not in the paper: the fitness penalises drift and turning (sim.rules.straight_fitness), for a user who
    #: wants the robot to walk straight; the distances reported stay the distance along the initial heading.
    straight: bool = False
    #: Not in the paper: a population whose champion has not improved for this many generations starts again
    #: from random individuals, keeping its champion (0: never). docs/cga.md gives the measurements behind it.
    restart_after: int = 150

    def __post_init__(self):
        for name in ("population", "generations", "tail_length", "cycle_length", "max_repetitions",
                     "tournament_size", "elite", "restart_after"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int):
                raise TypeError(f"{name} must be an integer, got {value!r}")
        if self.population < 2:
            raise ConfigError("population", f"must be at least 2, got {self.population}")
        if self.population > MAX_POPULATION:
            raise ConfigError("population", f"must be at most {MAX_POPULATION}, got {self.population}")
        if self.generations < 1:
            raise ConfigError("generations", f"must be at least 1, got {self.generations}")
        if self.generations > MAX_GENERATIONS:
            raise ConfigError("generations", f"must be at most {MAX_GENERATIONS}, got {self.generations}")
        if not 0 <= self.elite < self.population:
            raise ConfigError("elite", f"must lie in 0..population-1, got {self.elite}")
        if self.selection not in SELECTIONS:
            raise ConfigError("selection", f"must be one of {', '.join(SELECTIONS)}, got {self.selection!r}")
        if self.scaling not in SCALINGS:
            raise ConfigError("scaling", f"must be one of {', '.join(SCALINGS)}, got {self.scaling!r}")
        if not self.sigma_factor > 0:
            raise ConfigError("sigma_factor", f"must be > 0, got {self.sigma_factor!r}")
        if not 0 <= self.restart_after <= MAX_GENERATIONS:
            raise ConfigError("restart_after", f"must be 0 (never) or a generation count, got {self.restart_after}")
        if self.tournament_size < 1:
            raise ConfigError("tournament_size", f"must be at least 1, got {self.tournament_size}")
        for name in ("crossover_rate", "gene_crossover", "mutation_rate", "affecter_rate"):
            if not 0 <= getattr(self, name) <= 1:
                raise ConfigError(name, f"must lie in [0, 1], got {getattr(self, name)!r}")
        snapshots = default_snapshots(self.generations) if self.snapshots is None else tuple(self.snapshots)
        object.__setattr__(self, "snapshots", snapshots)
        for generation in snapshots:
            if isinstance(generation, bool) or not isinstance(generation, int):
                raise TypeError(f"snapshot generations must be integers, got {generation!r}")
            if not 1 <= generation <= self.generations:
                problem = f"snapshot generation outside the run's 1..{self.generations}, got {generation}"
                raise ConfigError("snapshots", problem, problem)
        if list(snapshots) != sorted(set(snapshots)):
            problem = f"snapshot generations must increase, got {list(snapshots)}"
            raise ConfigError("snapshots", problem, problem)
        self.layout  # noqa: B018 -- checks the layout fields eagerly

    @property
    def layout(self):
        """The chromosome :class:`~cga.chromosome.Layout`."""
        return Layout(self.tail_length, self.cycle_length, self.max_repetitions)

    def to_json(self):
        """A JSON-ready dict of every field."""
        data = asdict(self)
        data["snapshots"] = list(self.snapshots)
        return data

    @classmethod
    def from_json(cls, data):
        """The inverse of :meth:`to_json` (unknown keys are an error)."""
        names = {f.name for f in fields(cls)}
        unknown = sorted(set(data) - names)
        if unknown:
            raise ValueError(f"unknown configuration key, got {unknown[0]!r}")
        return cls(**data)


#: Our additions to the paper's CGA, each with the :class:`Config` value that switches it off (docs/cga.md,
#: "The paper's algorithm, exactly"): restarts; elitism (the paper names none); sigma scaling (the paper says
#: only that parents are chosen stochastically by fitness: ``window`` is plain fitness-proportional selection,
#: shifted so that the least fit has weight 1, which negative fitness needs); the guard on Gene-by-Gene
#: Evaluation (the paper's operator cleans up unconditionally).
ADDITIONS = {"restart_after": 0, "elite": 0, "scaling": "window", "gene_evaluation_guard": False}


def paper_exact(config):
    """``config`` with every addition of ours (:data:`ADDITIONS`) switched off."""
    return replace(config, **ADDITIONS)
