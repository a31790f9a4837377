"""``gaitkit experiment paper``: the paper's five-population experiment on the model."""

from contextlib import ExitStack, contextmanager
from pathlib import Path

import click

from gaitkit.cga.config import DEFAULT_SNAPSHOTS, Config

from ..options import load_robot_option, model_option, restart_option, robot_option, straight_option
from .sweep import scheduler_option

__all__ = ["MAX_POPULATIONS", "command"]

#: Populations of one experiment at most (the paper's 5; a sweep of more belongs in several experiments).
MAX_POPULATIONS = 1000


@click.command("experiment")
@click.argument("name", type=click.Choice(["paper"]))
@robot_option
@model_option
@click.option("--seed", type=int, default=0, show_default=True, help="Population k uses seed SEED + k.")
@click.option("--populations", type=int, default=5, show_default=True, help="Independent populations.")
@click.option("--population", type=int, default=Config.population, show_default=True,
              help="Individuals per population.")
@click.option("--generations", type=int, default=Config.generations, show_default=True, help="Generations to run.")
@click.option("--snapshots", default=None,
              show_default=f"{','.join(map(str, DEFAULT_SNAPSHOTS))} within the run, and the last",
              help="Comma-separated snapshot generations.")
@restart_option
@straight_option
@click.option("-o", "--out", "out", type=click.Path(file_okay=False), required=True, help="Output directory DIR.")
@click.option("--physics", is_flag=True,
              help="Also run every snapshot gait in physics (MuJoCo): Figures 4 and 5, Pearson r in experiment.json.")
@click.option("--exact", is_flag=True,
              help="The paper's algorithm and model as written: the paper model profile, and every addition of "
                   "ours off (no restarts, no elite, no sigma scaling, no guard on Gene-by-Gene Evaluation; "
                   "docs/cga.md lists each with its switch).")
@click.option("--overwrite", is_flag=True, help="Replace an earlier experiment or evolve run in --out DIR.")
@scheduler_option
def command(name, robot_path, model, seed, populations, population, generations, snapshots, restart_after, straight,
            out, physics, exact, overwrite, scheduler):
    """Run the paper's experiment (5 populations x 64 individuals x 2000 generations; the CGA with our
    additions, or with --exact the paper's algorithm and model as written) and print, per snapshot
    generation, the best gaits' mean distance in 300 activations (Figure 4, model side), and both tripod
    verdicts of each final gait (tripod in nature, gait class). Writes DIR/population-1 ... (each like an
    evolve DIR) and DIR/experiment.json."""
    from gaitkit.cga.config import MAX_SEED
    from gaitkit.cga.results import claimed, holds_run, remove_run
    from gaitkit.sim.errors import InputError

    from .evolve import config_from_options, seed_option

    if not 1 <= populations <= MAX_POPULATIONS:
        raise InputError(None, "--populations", f"must lie in 1..{MAX_POPULATIONS}, got {populations}")
    seed_option(seed)
    if seed + populations - 1 > MAX_SEED:    # population k's seed is SEED + k
        raise InputError(None, "--seed", f"must leave SEED + {populations - 1} within 0..{MAX_SEED}, got {seed}")
    config = config_from_options(population, generations, snapshots, restart_after, straight)
    if exact:
        from gaitkit.cga.config import paper_exact

        for option, value in (("--restart-after", restart_after), ("--model", model), ("--straight", straight or None)):
            if value is not None:
                raise InputError(None, option, "cannot be combined with --exact (it sets the paper's)")
        config, model = paper_exact(config), "paper"
    robot = load_robot_option(robot_path, model)
    directory = Path(out)
    with ExitStack() as stack:
        # Held to the end: a second run on DIR (or on one of its populations) is refused, and every folder is
        # known writable before any computing.
        stack.enter_context(claimed(directory))
        folders = [directory / f"population-{k + 1}" for k in range(populations)]
        earlier = sorted({*folders, *(p for p in directory.glob("population-*") if p.is_dir())})
        held = [p.name for p in earlier if holds_run(p)]
        replacing = holds_run(directory)
        if replacing and not overwrite:
            what = ("an earlier experiment" if (directory / "experiment.json").exists() else
                    f"a run in {held[0]}" if held else "an earlier gaitkit output")
            raise InputError(directory, None, f"holds {what}: choose another --out, or --overwrite it")
        for folder in folders:
            stack.enter_context(claimed(folder))
        if replacing:
            remove_run(directory, keep=folders)
        _experiment(name, robot, config, seed, populations, directory, physics, exact, scheduler)


@contextmanager
def _writing(directory):
    """A full disk while writing the results: one line, exit 2 (every file is written atomically, so none is
    half-written; the experiment keeps no checkpoint)."""
    from gaitkit.sim.errors import InputError

    try:
        yield
    except OSError as exc:
        raise InputError(directory, None, f"cannot write: {exc.strerror or exc}; the experiment is incomplete: "
                                          "run it again with --overwrite") from None


def _experiment(name, robot, config, seed, populations, directory, physics, exact=False, scheduler=None):
    from gaitkit.cga import checkpoint
    from gaitkit.cga.chromosome import dumps_json
    from gaitkit.cga.experiment import experiment_document, run_paper_experiment
    from gaitkit.cga.results import remove_strays, sealed, write_population
    from gaitkit.sim.files import remove_stale_temporaries, write_atomic
    from gaitkit.sim.model import subunits_to_cm

    from .. import __version__
    from ..progress import Progress, kernels_ready
    from ..render import verdicts

    # A killed earlier attempt may have left temporaries in the folders this one rewrites.
    remove_stale_temporaries(directory)
    for k in range(populations):
        remove_strays(directory / f"population-{k + 1}")
    kernels_ready()
    if scheduler is not None:       # each population a Dask task, as gaitkit sweep runs them
        from .sweep import experiment_populations

        result = experiment_populations(name, robot, config, seed, populations, directory, scheduler)
    else:
        progress = Progress(f"experiment {name}", config.generations)
        result = run_paper_experiment(robot, config, seed, populations,
                                      progress=lambda r: progress(r.generation, max(p.stats[-1].best_fitness
                                                                                    for p in r.populations)))
    extra = {"gaitkit_version": __version__}
    document = experiment_document(result, __version__)
    document["exact"] = exact
    with _writing(directory):
        for k in range(populations):
            single = result.run.population_run(k)
            write_population(directory / f"population-{k + 1}", single, __version__,
                             checkpoint.dumps(single, extra))
    if physics:
        from .physics_compare import echo_report, physics_side

        document["physics"], figures = physics_side(robot, directory)
    with _writing(directory):
        write_atomic(directory / "experiment.json", dumps_json(sealed(document)))

    click.echo(f"robot: {robot.name} ({robot.source}), {robot.profile} model; {populations} populations x "
               f"{config.population} x {config.generations} generations, seeds {seed}..{seed + populations - 1}"
               + ("; the paper's algorithm as written (--exact)" if exact else ""))
    click.echo("Figure 4 (model): best gait's distance in 300 activations, mean over the populations")
    click.echo(f"{'generation':>10}  {'mean cm':>8}  " + "  ".join(f"{'pop ' + str(k):>7}"
                                                           for k in range(1, populations + 1)))
    for generation, mean in result.mean_distance_cm().items():
        cells = "  ".join(f"{subunits_to_cm(p.snapshots[generation].distance):7.2f}" for p in result.populations)
        click.echo(f"{generation:>10}  {mean:8.2f}  {cells}")
    for k, (population, entry) in enumerate(zip(result.populations, document["populations"], strict=True), 1):
        restarts = f"{entry['restarts']} restart{'' if entry['restarts'] == 1 else 's'}"
        click.echo(f"population {k} (seed {population.seed}): {entry['final_distance_cm']:.2f} cm, "
                   f"{verdicts.both(entry['tripod'], entry['class'], explained=False)}; {restarts}")
    tripods = sum(bool(entry["tripod"]) for entry in document["populations"])
    click.echo(f"tripods in nature: {tripods} of {populations} (the paper: 5 of 5)")
    click.echo(verdicts.LEGEND)
    if physics:
        click.echo("Figures 4 and 5 (physics): " + ", ".join(str(p) for p in figures))
        echo_report(document["physics"])
    click.echo(f"wrote {directory / 'experiment.json'}")
