"""A run's thread count follows the machine's load (cga.run.ThreadChoice) and never changes what it computes."""

import dataclasses

import numba
import numpy as np
from gaitkit.cga.config import Config
from gaitkit.cga.run import Run, ThreadChoice


class _Alternating(ThreadChoice):
    """Every chunk on another thread count: 2, 1, 2, 1, ..."""

    def pick(self):
        self.chunks += 1
        return 1 + self.chunks % 2


def _records(run):
    return [(p.stats, {g: dataclasses.astuple(s)[1:] for g, s in p.snapshots.items()}, p.rng_state)
            for p in run.populations], run.state.fitness.tolist()


def test_the_thread_count_changes_nothing_a_run_computes(default_robot):
    assert numba.get_num_threads() >= 2, "the comparison needs two threads"
    config = Config(population=24, generations=120, restart_after=20)
    fixed = Run.start(default_robot, config, [4, 9])
    fixed.threads = ThreadChoice(most=1)
    alternating = Run.start(default_robot, config, [4, 9])
    alternating.threads = _Alternating()
    fixed.run()
    alternating.run()
    assert alternating.threads.chunks >= 4
    assert _records(alternating) == _records(fixed)
    assert np.array_equal(alternating.state.champion_fitness, fixed.state.champion_fitness)


def test_the_choice_keeps_the_faster_count_and_tries_the_other_now_and_then():
    choice = ThreadChoice(most=2)
    picks = []
    for _ in range(30):
        threads = choice.pick()
        picks.append(threads)
        choice.record(threads, 1.0 if threads == 1 else 2.0, 25)     # one thread is twice as fast (a busy core)
    assert picks[:3] == [2, 1, 1]                   # the second chunk tries one thread, which wins
    assert picks.count(2) == 1 + 3                  # then two threads only on the probes (chunks 10, 20, 30)
    idle = ThreadChoice(most=2)
    for _ in range(30):
        threads = idle.pick()
        idle.record(threads, 2.0 if threads == 1 else 1.0, 25)
    assert idle.current == 2 and ThreadChoice(most=1).pick() == 1
