"""``gaitkit sweep``: a grid of evolve runs (robots x profiles x CGA settings x seeds) on Dask."""

import sys
import time
from contextlib import ExitStack
from pathlib import Path

import click

__all__ = ["SweepProgress", "command", "connected", "experiment_populations", "scheduler_option"]


class SweepProgress:
    """Call with ``(done, total, skipped, failed)``: one line on stderr per run ended (redrawn on a terminal),
    with the time left estimated from the runs computed in this session (not those found finished)."""

    def __init__(self, label="sweep", stream=None):
        self.label = label
        self.stream = stream or sys.stderr
        self.tty = self.stream.isatty()
        self.started = time.monotonic()
        self.first = None

    def __call__(self, done, total, skipped=0, failed=0):
        elapsed = time.monotonic() - self.started
        if self.first is None:
            self.first = done       # ended before any task ran: failed grid points
        computed = done - self.first - skipped
        left = elapsed / computed * (total - done) if computed > 0 else None
        extra = ", ".join(part for part in (f"{skipped} finished earlier" if skipped else "",
                                            f"{failed} failed" if failed else "") if part)
        line = (f"{self.label}: {done}/{total} runs done" + (f" ({extra})" if extra else "")
                + f", {elapsed:.0f} s elapsed" + ("" if left is None else f", about {left:.0f} s left"))
        final = done >= total
        click.echo(f"\r{line}\033[K" if self.tty else line, file=self.stream, nl=not self.tty or final)


def connected(stack, scheduler, workers):
    """The Dask client for ``--scheduler``/``--workers``, entered on ``stack``; an unreachable scheduler is bad
    input naming the option."""
    from gaitkit.cga.sweep import connect
    from gaitkit.sim.errors import InputError

    if scheduler is not None and workers is not None:
        raise InputError(None, "--workers", "sizes the embedded cluster: with --scheduler, the cluster's own "
                                            "dask workers run the tasks")
    try:
        return stack.enter_context(connect(scheduler, workers))
    except (OSError, TimeoutError) as exc:
        raise InputError(None, "--scheduler", f"cannot reach the Dask scheduler at {scheduler}: "
                                              f"{' '.join(str(exc).split())}") from None


def experiment_populations(name, robot, config, seed, populations, directory, scheduler):
    """``gaitkit experiment NAME --scheduler ADDRESS``: the populations as tasks on that cluster
    (:func:`cga.sweep.experiment_on_dask`), with the sweep's progress line."""
    from gaitkit.cga.sweep import experiment_on_dask

    from .. import __version__

    with ExitStack() as stack:
        client = connected(stack, scheduler, None)
        progress = SweepProgress(f"experiment {name}")
        return experiment_on_dask(client, robot, config, seed, populations, directory, __version__,
                                  progress=lambda done, total: progress(done, total))


def scheduler_option(function):
    """``--scheduler ADDRESS``: a Dask scheduler to run the runs on."""
    return click.option("--scheduler", default=None, metavar="ADDRESS",
                        show_default="an embedded LocalCluster on this machine",
                        help="A Dask scheduler's address (tcp://host:8786) to run on its workers. See "
                             "docs/sweep.md.")(function)


@click.command("sweep")
@click.argument("spec", type=click.Path(dir_okay=False))
@click.option("-o", "--out", "out", type=click.Path(file_okay=False), required=True, help="Output directory DIR.")
@scheduler_option
@click.option("--workers", type=click.IntRange(min=1, max=1024), default=None, show_default="one per core",
              help="Worker processes of the embedded cluster.")
def command(spec, out, scheduler, workers):
    """Run the grid of evolve runs that SPEC (TOML, docs/sweep.md) names: each run in DIR/runs/NAME, written
    as `gaitkit evolve` writes it alone, and DIR/sweep.json and DIR/summary.csv over all of them. Run it
    again to continue: finished runs are skipped, interrupted ones resume from their checkpoints."""
    from gaitkit.cga.results import claimed, holds_run
    from gaitkit.cga.sweep import run_sweep
    from gaitkit.cga.sweep_spec import load_spec
    from gaitkit.sim.errors import InputError

    from .. import __version__

    parsed = load_spec(spec)
    directory = Path(out)
    with ExitStack() as stack:
        client = connected(stack, scheduler, workers)     # first: an unreachable scheduler leaves DIR untouched
        stack.enter_context(claimed(directory))
        # A sweep's directory is continued; any other gaitkit output there is not replaced.
        if not (directory / "sweep.json").is_file() and holds_run(directory):
            raise InputError(directory, None, "holds another gaitkit output (not a sweep): choose another --out")
        try:
            records = run_sweep(parsed, directory, client, __version__, SweepProgress(), scheduler)
        except KeyboardInterrupt:
            click.echo(f"gaitkit: the runs keep their checkpoints; continue with: gaitkit sweep {spec} "
                       f"--out {out}", err=True)
            raise
    _report(records, directory)


def _report(records, directory):
    from gaitkit.sim.errors import InputError

    settings = {}
    for record in records.values():
        settings.setdefault(record["setting"], []).append(record)
    for setting, group in settings.items():
        finished = [r for r in group if "distance_cm" in r]
        tripods = sum(r["tripod_in_nature"] for r in finished)
        mean = f"{sum(r['distance_cm'] for r in finished) / len(finished):.2f} cm" if finished else "-"
        click.echo(f"{setting}: {len(finished)}/{len(group)} runs, tripod in nature {tripods}/{len(finished)}, "
                   f"mean distance {mean}")
    click.echo(f"wrote {directory / 'sweep.json'} and {directory / 'summary.csv'}")
    failed = [r for r in records.values() if r["status"] == "failed"]
    for record in failed:
        click.echo(f"failed: {record['name']}: {record['error']}", err=True)
    if failed:
        raise InputError(directory / "summary.csv", None,
                         f"{len(failed)} of {len(records)} runs failed (each named above and in the summary)")
