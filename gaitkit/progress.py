"""A one-line progress report on stderr: generation, best fitness, rate and time left."""

import sys
import time

import click

__all__ = ["Progress"]


class Progress:
    """Call with ``(generation, best_fitness)``; redraws in place on a terminal, else prints every 10 %."""

    def __init__(self, label, total, start=0, stream=None):
        self.label = label
        self.total = total
        self.start_generation = start
        self.stream = stream or sys.stderr
        self.tty = self.stream.isatty()
        self.started = time.monotonic()
        self.shown = 0.0
        self.next_tenth = start + max(1, total // 10)

    def __call__(self, generation, best_fitness):
        now = time.monotonic()
        final = generation >= self.total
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
        line = (f"{self.label}: generation {generation}/{self.total}  best fitness {best_fitness}  "
                f"{rate:.0f} gen/s  {left:.0f} s left")
        click.echo(f"\r{line}\033[K" if self.tty else line, file=self.stream, nl=not self.tty or final)
