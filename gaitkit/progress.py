"""A one-line progress report on stderr: generation, best fitness, rate and time left; and the notice that the
CGA's kernels are being compiled."""

import sys
import threading
import time

import click

__all__ = ["Progress", "kernels_ready"]

#: A warm-up slower than this is numba compiling, not loading from its cache (0.3 s here).
COMPILING_AFTER = 1.0


class Progress:
    """Call with ``(generation, best_fitness)``; redraws in place on a terminal, else prints every 10 %.

    ``unit`` and ``score`` name the steps and the figure shown (a calibration counts evaluations of a loss; None:
    no figure). ``after``: nothing is shown before this many seconds, so a job that ends sooner prints nothing."""

    def __init__(self, label, total, start=0, stream=None, unit="generation", score="best fitness", after=0.0):
        self.label = label
        self.unit, self.score = unit, score
        self.after, self.printed = after, False
        self.total = total
        self.start_generation = start
        self.stream = stream or sys.stderr
        self.tty = self.stream.isatty()
        self.started = time.monotonic()
        self.shown = 0.0
        self.next_tenth = start + max(1, total // 10)

    def __call__(self, generation, best_fitness=None):
        now = time.monotonic()
        final = generation >= self.total
        if now - self.started < self.after and not (final and self.printed):
            return
        if self.tty:
            if now - self.shown < 0.1 and not final:
                return
        elif generation < self.next_tenth and not final:
            return
        self.next_tenth = generation + max(1, self.total // 10)
        self.shown = now
        elapsed = now - self.started
        done = generation - self.start_generation
        rate = done / elapsed if elapsed > 0 else 0.0
        left = (self.total - generation) / rate if rate > 0 else 0.0
        per_second = "gen/s" if self.unit == "generation" else f"{self.unit}s/s"
        score = "" if self.score is None else f"{self.score} {best_fitness}  "
        shown_rate = f"{rate:.2g}" if rate < 1 else f"{rate:.0f}"      # a slow simulation's 0.39, not 0
        line = (f"{self.label}: {self.unit} {generation}/{self.total}  {score}{shown_rate} {per_second}  "
                f"{left:.0f} s left")
        click.echo(f"\r{line}\033[K" if self.tty else line, file=self.stream, nl=not self.tty or final)
        self.printed = True


def kernels_ready(stream=None, after=COMPILING_AFTER):
    """Make sure the CGA's compiled kernels are loaded before a run is timed (:func:`cga.run.warm_up`). The
    first run after an install compiles them, about 70 s on a 2-core machine, with nothing else to show:
    if the warm-up is still going after ``after`` seconds, say once what is happening, and when it ends."""
    stream = stream or sys.stderr
    started = time.monotonic()
    shown = []

    def notice():
        shown.append(True)
        click.echo("gaitkit: compiling the CGA kernels, once per install (about 70 s on 2 cores) ...", file=stream)

    timer = threading.Timer(after, notice)
    timer.start()
    try:
        # Imported here, under the timer: the kernels' entry points compile (or load) as their modules load.
        from gaitkit.cga.run import warm_up

        warm_up()
    finally:
        timer.cancel()
        timer.join()
    if shown:
        click.echo(f"gaitkit: compiled in {time.monotonic() - started:.0f} s; numba's cache keeps them", file=stream)
