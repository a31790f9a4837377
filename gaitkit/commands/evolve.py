"""``gaitkit evolve``: evolve a gait for a robot with the Cyclic Genetic Algorithm."""

from contextlib import ExitStack, contextmanager
from pathlib import Path

import click

from gaitkit.cga.config import DEFAULT_SNAPSHOTS, Config, ConfigError, check_seed

from ..options import load_robot_option, model_option, restart_option, robot_option, straight_option

#: cga.anytime's defaults and bounds, restated for --help without importing numpy there (a test checks they
#: agree).
DEFAULT_EVERY, DEFAULT_TESTS = 100, 10
MAX_EVERY, MAX_TESTS = 10_000_000, 1000

__all__ = ["CONFIG_OPTIONS", "command", "config_from_options", "parse_snapshots", "robot_for_resume", "summary"]

CHECKPOINT_EVERY = 100


#: The Config fields the command line sets, by option: a ConfigError about a field is an error in its option.
CONFIG_OPTIONS = {"population": "--population", "generations": "--generations", "snapshots": "--snapshots",
                  "restart_after": "--restart-after", "seed": "--seed"}


def seed_option(seed):
    """``--seed`` checked by :func:`cga.config.check_seed`; its error names the option."""
    from gaitkit.sim.errors import InputError

    try:
        return check_seed(seed)
    except ConfigError as exc:
        raise InputError(None, CONFIG_OPTIONS[exc.field], exc.problem) from None


def parse_snapshots(text, option="--snapshots"):
    """Snapshot generations from ``"100,200,500"`` (None for None: Config's default)."""
    from gaitkit.sim.errors import InputError

    if text is None:
        return None
    try:
        return tuple(int(part) for part in text.split(",") if part.strip())
    except ValueError:
        raise InputError(None, option, f"expected comma-separated generation numbers, got {text!r}") from None


def config_from_options(population=None, generations=None, snapshots=None, restart_after=None, straight=False):
    """The CGA config for the command-line options (None: Config's default), checked by Config alone: its
    error becomes an :class:`InputError` naming the option (:data:`CONFIG_OPTIONS`)."""
    from gaitkit.sim.errors import InputError

    given = {"population": population, "generations": generations, "snapshots": parse_snapshots(snapshots),
             "restart_after": restart_after, "straight": straight or None}
    try:
        return Config(**{name: value for name, value in given.items() if value is not None})
    except ConfigError as exc:
        raise InputError(None, CONFIG_OPTIONS[exc.field], exc.problem) from None


def robot_for_resume(recorded, robot_path, source):
    """The robot of a resumed run: ``--robot`` or the recorded file, which must match the recorded digest."""
    from gaitkit.sim.errors import InputError
    from gaitkit.sim.robot import MODEL_PROFILES, default_robot, load_robot

    if robot_path is not None:
        robot = load_robot(robot_path)
    else:
        bundled = default_robot()
        robot = bundled if recorded["source"] == bundled.source else load_robot(recorded["source"])
    if robot.digest != recorded["sha256"]:
        raise InputError(source, "robot.sha256", f"the run was made on another robot file than {robot.source}")
    # The profile the run was made with (runs older than profiles knew only gaitkit's model).
    model = recorded.get("model", "gaitkit")
    if model not in MODEL_PROFILES:
        raise InputError(source, "robot.model", f"must be one of {', '.join(MODEL_PROFILES)}, got {model!r}")
    return robot.with_profile(model)


def _load_checkpoint(directory, robot_path, unsealed=False, anytime_robot=None):
    from gaitkit.cga import checkpoint
    from gaitkit.cga.results import CHECKPOINT
    from gaitkit.sim.errors import InputError

    path = Path(directory) / CHECKPOINT
    try:
        text = path.read_text(encoding="utf-8")
        # The digest first: a damaged file is said to be one, not blamed on the robot files it names.
        document = checkpoint.sealed_document(text, unsealed)
        recorded, anytime = document.get("robot"), document.get("anytime")
    except OSError as exc:
        raise InputError(path, None, f"cannot read checkpoint: {exc.strerror or exc}") from None
    except checkpoint.CheckpointError as exc:
        raise InputError(path, exc.field, f"{exc.problem}; refusing to resume") from None
    except ValueError as exc:
        raise InputError(path, None, f"not a gaitkit evolve checkpoint: {exc}") from None
    if not isinstance(recorded, dict) or not all(isinstance(recorded.get(k), str) for k in ("source", "sha256")):
        raise InputError(path, "robot", "must be an object with string fields source and sha256")
    robot = robot_for_resume(recorded, robot_path, path)
    walker = None
    if anytime is not None:
        from ..walkers import true_robot

        truth = anytime.get("truth") if isinstance(anytime, dict) else None
        if not isinstance(truth, dict):
            raise InputError(path, "anytime.truth", "must be an object naming the true robot")
        walker, _ = true_robot(anytime_robot, directory, truth)
    elif anytime_robot is not None:
        raise InputError(None, "--anytime-robot", "the run in the checkpoint does not learn from a true robot")
    try:
        run, _ = checkpoint.loads(text, robot, str(path), unsealed, walker)
    except checkpoint.CheckpointError as exc:
        raise InputError(path, exc.field, f"{exc.problem}; refusing to resume") from None
    except checkpoint.MALFORMED as exc:
        raise InputError(path, None, f"not a gaitkit evolve checkpoint: {type(exc).__name__}: {exc}") from None
    return run


def _round_line(done):
    error = done.error_cm()
    best = done.best_walk()
    click.echo(f"anytime: generation {done.generation}: {len(done.walks)} gaits walked on the true robot"
               + ("" if best is None else f", farthest {best.distance_cm:.1f} cm; the model's error on them "
                                          f"{error:.1f} cm before its refit"), err=True)


def summary(run):
    """The lines ``evolve`` prints about a one-population run's best individual, both tripod verdicts named."""
    from gaitkit.cga.expansion import expand
    from gaitkit.sim.analysis import analyse
    from gaitkit.sim.model import subunits_to_cm

    from ..render import verdicts

    best = run.best(0)
    sequence = expand(best.chromosome)
    analysis = analyse(run.robot, sequence)
    restarts = run.populations[0].stats[-1].restarts
    return [
        f"best in {best.generation} generations ({restarts} restart{'' if restarts == 1 else 's'}): "
        f"fitness {best.fitness} (100 activations), "
        f"distance {subunits_to_cm(best.distance):.2f} cm (300 activations)",
        verdicts.both(analysis.tripod_in_nature, analysis.classification),
        "expanded: [" + ", ".join(f"0x{a:03X}" if a >= 0 else str(a) for a in sequence.marked()) + "]",
    ]


@click.command("evolve")
@robot_option
@model_option
@click.option("--seed", type=int, default=None, show_default="0", help="Random seed.")
@click.option("--generations", type=int, default=None, show_default=str(Config.generations), help="Generations to run.")
@click.option("--population", type=int, default=None, show_default=str(Config.population),
              help="Individuals per population.")
@click.option("--snapshots", default=None,
              show_default=f"{','.join(map(str, DEFAULT_SNAPSHOTS))} within the run, and the last",
              help="Comma-separated generations whose best individual is kept.")
@restart_option
@straight_option
@click.option("--anytime-robot", "anytime_robot", default=None, metavar="TRUE.toml|ask",
              help="Anytime learning (ours; docs/calibration.md): every --every generations the --tests fittest "
                   "gaits walk on the true robot (the physics of TRUE.toml, or you: 'ask' prints each gait and "
                   "asks what it did), the model's rates are refitted to the walks, and evolution goes on on "
                   "the refitted model.")
@click.option("--every", type=click.IntRange(min=1, max=MAX_EVERY), default=None,
              show_default=str(DEFAULT_EVERY), help="With --anytime-robot: generations between true-robot tests.")
@click.option("--tests", type=click.IntRange(min=1, max=MAX_TESTS), default=None, show_default=str(DEFAULT_TESTS),
              help="With --anytime-robot: gaits walked on the true robot per test (the fittest distinct ones "
                   "not walked before).")
@click.option("--checkpoint-every", type=int, default=CHECKPOINT_EVERY, show_default=True,
              help="Write DIR/checkpoint.json every N generations (and on Ctrl-C).")
@click.option("-o", "--out", "out", type=click.Path(file_okay=False), default=None, help="Output directory DIR.")
@click.option("--resume", type=click.Path(file_okay=False), default=None,
              help="Continue the interrupted run in DIR from its checkpoint.")
@click.option("--overwrite", is_flag=True, help="Replace an earlier run in --out DIR.")
@click.option("--trust-unsealed", is_flag=True,
              help="With --resume: accept a checkpoint of an older gaitkit, which carries no digest (its settings "
                   "and statistics are then taken on trust; fitness is still re-evaluated).")
def command(robot_path, model, seed, generations, population, snapshots, restart_after, straight, anytime_robot,
            every, tests, checkpoint_every, out, resume, overwrite, trust_unsealed):
    """Evolve a gait with the Cyclic Genetic Algorithm and write DIR/best.json, DIR/snapshots/ and
    DIR/stats.csv. The same seed and options give byte-identical files."""
    from gaitkit.cga import checkpoint
    from gaitkit.cga.results import CHECKPOINT, claimed, holds_run, remove_run, remove_strays, write_population
    from gaitkit.cga.run import Run
    from gaitkit.sim.errors import InputError
    from gaitkit.sim.files import write_atomic

    from .. import __version__
    from ..progress import Progress, kernels_ready
    from ..walkers import AnswersEnded

    if checkpoint_every < 1:
        raise InputError(None, "--checkpoint-every", f"must be at least 1, got {checkpoint_every}")
    if seed is not None:
        seed_option(seed)
    if anytime_robot is None and resume is None:
        for name, value in (("--every", every), ("--tests", tests)):
            if value is not None:
                raise InputError(None, name, "is a setting of anytime learning: give --anytime-robot too")
    with ExitStack() as stack:
        if resume is not None:
            if out is not None and Path(out) != Path(resume):
                raise InputError(None, "--out", "give either --out DIR or --resume DIR")
            for name, value in (("--seed", seed), ("--generations", generations), ("--population", population),
                                ("--snapshots", snapshots), ("--restart-after", restart_after), ("--model", model),
                                ("--straight", straight or None), ("--every", every), ("--tests", tests)):
                if value is not None:
                    raise InputError(None, name, "cannot change on --resume (the checkpoint holds the run's settings)")
            directory = Path(resume)
            if directory.is_dir():
                stack.enter_context(claimed(directory, create=False))
            kernels_ready()
            run = _load_checkpoint(directory, robot_path, trust_unsealed, anytime_robot)
        else:
            if out is None:
                raise InputError(None, "--out", "missing: give --out DIR (or --resume DIR)")
            directory = Path(out)
            config = config_from_options(population, generations, snapshots, restart_after, straight)
            robot = load_robot_option(robot_path, model)
            walker = None
            if anytime_robot is not None:           # before DIR is touched: a bad true robot changes nothing
                from ..walkers import true_robot

                walker, truth = true_robot(anytime_robot, directory)
            # Held to the end: a second run on DIR is refused, and DIR is known writable before any computing.
            stack.enter_context(claimed(directory))
            if holds_run(directory):
                if not overwrite:
                    raise InputError(directory, None,
                                     "holds an earlier run: continue it with --resume, or --overwrite it")
                remove_run(directory)     # none of the earlier run's files may pass for this one's
            kernels_ready()
            run = Run.start(robot, config, [0 if seed is None else seed])
            if walker is not None:
                from gaitkit.cga.anytime import Learner

                run.learner = Learner(robot, walker, run.populations[0].seed,
                                      DEFAULT_EVERY if every is None else every,
                                      DEFAULT_TESTS if tests is None else tests, truth=truth)

        remove_strays(directory)
        extra = {"gaitkit_version": __version__}
        checkpoint_path = directory / CHECKPOINT
        kept = [run.generation if resume is not None else None]    # the generation of the checkpoint on disk

        @contextmanager
        def writing():
            # A full disk (or a directory made unwritable mid-run) is one line, exit 2, saying what is kept:
            # every file is written atomically, so the last checkpoint is intact.
            try:
                yield
            except OSError as exc:
                keeps = ("no checkpoint was written yet: run again with --overwrite" if kept[0] is None else
                         f"the checkpoint of generation {kept[0]} is kept: continue with "
                         f"gaitkit evolve --resume {directory}")
                raise InputError(directory, None, f"cannot write: {exc.strerror or exc}; {keeps}") from None

        def save(current):
            with writing():
                write_atomic(checkpoint_path, checkpoint.dumps(current, extra))
            kept[0] = current.generation

        if run.learner is not None:
            from ..walkers import AskWalker

            run.learner.on_round = _round_line
            if isinstance(run.learner.walker, AskWalker):
                run.learner.on_walk = lambda: save(run)     # a person's measurements are never asked twice
        progress = Progress("evolve", run.config.generations, start=run.generation)
        try:
            run.run(progress=lambda r: progress(r.generation, r.populations[0].stats[-1].best_fitness),
                    every=checkpoint_every, on_checkpoint=save)
        except KeyboardInterrupt:
            save(run)
            click.echo(f"gaitkit: checkpoint at generation {run.generation} written; continue with "
                       f"gaitkit evolve --resume {directory}", err=True)
            raise
        except AnswersEnded as exc:
            save(run)       # the walks answered so far are kept: resume with the rest of the answers
            raise InputError(exc.source, exc.field, f"{exc.problem}; continue with gaitkit evolve --resume "
                                                    f"{directory}") from None
        with writing():
            write_population(directory, run, __version__, checkpoint.dumps(run, extra))
        for line in summary(run):
            click.echo(line)
        if run.learner is not None:
            from gaitkit.cga.results import BEST_WALKED, FITTED_ROBOT, best_walked_document

            walks, rounds = len(run.learner.walks()), len(run.learner.rounds)
            walked = best_walked_document(run.learner, __version__)
            if walked is not None:
                click.echo(f"anytime: farthest on the true robot: {walked['label']}, "
                           f"{walked['measured']['distance_cm']:.1f} cm in {walked['activations']} activations: "
                           f"{directory / BEST_WALKED}")
            click.echo(f"anytime: {walks} walks on the true robot in {rounds} round{'s' * (rounds != 1)}; the refitted "
                       f"model changed {len(run.learner.fitted_changes())} of {len(run.learner.space.names)} rates: "
                       f"{directory / FITTED_ROBOT}")
        click.echo(f"wrote {directory / 'best.json'}, {directory / 'stats.csv'} and "
                   f"{len(run.populations[0].snapshots)} snapshots")
