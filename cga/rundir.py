"""One evolve run into its output directory, started or resumed from its checkpoint: the files
``gaitkit evolve --out DIR`` writes, byte for byte, wherever it runs.

The sweep's workers call :func:`evolve_into` for each grid point. It does what the ``evolve`` command does for
one run (a checkpoint every ``checkpoint_every`` generations, written atomically; the output files at the end,
the checkpoint last), and on top of that it finds its own state on disk: a directory with a finished run is
left untouched, one with a checkpoint resumes from it, an empty one starts. So a run whose worker died is
retried anywhere and ends as if never interrupted, and a sweep run again skips what it finished.
"""

import json
import time
from contextlib import ExitStack
from dataclasses import dataclass
from pathlib import Path

from gaitkit.sim.errors import InputError, shown
from gaitkit.sim.files import write_atomic

from . import checkpoint
from .results import CHECKPOINT, claimed, holds_run, remove_strays, write_population
from .run import Run

__all__ = ["LOCK_WAIT_S", "Outcome", "evolve_into"]

#: How long a run waits for its directory's lock. A sweep killed and run again at once may find the first
#: attempt's task still running on a live worker (a scheduler cannot stop a task mid-run); it ends within the
#: run's own time, then this attempt finds the run finished.
LOCK_WAIT_S = 3600.0


@dataclass(frozen=True)
class Outcome:
    """What :func:`evolve_into` did, and the finished run."""

    run: Run
    status: str             #: "ran" (from generation 0), "resumed" (from a checkpoint) or "finished earlier"
    resumed_from: int       #: the checkpoint's generation it continued from (0 when it started afresh)


def _claim(directory, wait_s):
    """The lock on ``directory`` (:func:`cga.results.claimed`), waiting while another process holds it."""
    deadline = time.monotonic() + wait_s
    while True:
        stack = ExitStack()
        try:
            stack.enter_context(claimed(directory))
            return stack
        except InputError as exc:
            if "another gaitkit run" not in exc.problem or time.monotonic() >= deadline:
                raise
        time.sleep(0.2)


def _recorded_checkpoint(path, robot, config, seed):
    """(text, generation) of the checkpoint at ``path``, refused unless it is this grid point's run."""
    text = path.read_text(encoding="utf-8")
    try:
        document = json.loads(text)
        generation = document["generation"]
        recorded = (document["config"], document["robot"]["sha256"], document["robot"].get("model", "gaitkit"),
                    document["populations"][0]["seed"])
    except (ValueError, KeyError, TypeError, IndexError, AttributeError) as exc:
        raise InputError(path, None, f"not a gaitkit evolve checkpoint: {type(exc).__name__}: {exc}") from None
    expected = (config.to_json(), robot.digest, robot.profile, seed)
    fields = ("config", "robot.sha256", "robot.model", "populations[0].seed")
    for field, got, want in zip(fields, recorded, expected, strict=True):
        if got != want:
            raise InputError(path, field, f"the run there was made with {shown(got)}, this grid point has "
                                          f"{shown(want)}: move it away or choose another --out")
    return text, generation


def evolve_into(directory, robot, config, seed, version, checkpoint_every=100, lock=True,
                lock_wait_s=LOCK_WAIT_S):
    """Evolve one population of ``config`` from ``seed`` on ``robot`` into ``directory`` (see the module) and
    return an :class:`Outcome`. ``version`` is what the files record as ``gaitkit_version``; ``lock=False``
    when the caller already holds the directory's lock (``experiment``). A checkpoint there that belongs to
    another run, or that fails its checks, is an :class:`InputError` naming it."""
    directory = Path(directory)
    extra = {"gaitkit_version": version}
    path = directory / CHECKPOINT
    with _claim(directory, lock_wait_s) if lock else ExitStack():
        remove_strays(directory)
        if path.is_file():
            text, generation = _recorded_checkpoint(path, robot, config, seed)
            try:
                run, _ = checkpoint.loads(text, robot, str(path))
            except checkpoint.CheckpointError as exc:
                raise InputError(path, exc.field, f"{exc.problem}; refusing to resume") from None
            except checkpoint.MALFORMED as exc:
                raise InputError(path, None, f"not a gaitkit evolve checkpoint: {type(exc).__name__}: {exc}") from None
            # The checkpoint is written last, so a final one beside best.json is a finished run: leave it be.
            if run.done and (directory / "best.json").is_file():
                return Outcome(run, "finished earlier", generation)
            status, resumed_from = "resumed", generation
        elif holds_run(directory):
            raise InputError(directory, None, "holds output files but no checkpoint.json: not a run this sweep "
                                              "can continue; move it away or choose another --out")
        else:
            run, status, resumed_from = Run.start(robot, config, [seed]), "ran", 0

        def save(current):
            write_atomic(path, checkpoint.dumps(current, extra))

        run.run(every=checkpoint_every, on_checkpoint=save)
        write_population(directory, run, version, checkpoint.dumps(run, extra))
        return Outcome(run, status, resumed_from)
