"""``python -m gaitkit`` and the ``gaitkit`` console script: :func:`run`.

A Ctrl-C may come at any moment, also while the command line's own modules are still being imported (click
alone takes tens of milliseconds), before :func:`gaitkit.cli.main` can catch anything: :func:`run` guards that
import too, so an interrupt always ends in the one line "gaitkit: interrupted" and exit status 130, never a
traceback. Only ``os`` and ``sys``, loaded with the interpreter, are imported before the guard.
"""

import os
import sys

__all__ = ["run"]

#: :data:`gaitkit.cli.EXIT_INTERRUPTED`, which cannot be imported before the guard.
_INTERRUPTED = 130


def _exit_interrupted(announce):
    """Exit 130 at once. Through ``os._exit``: an interrupt that surfaced inside an extension module's
    initialisation leaves CPython marked to end by SIGINT at exit (status -2, not 130) even though Python
    code caught it; what an interrupted command had to save it saved before it got here."""
    try:
        if announce:
            sys.stderr.write("gaitkit: interrupted\n")
        for stream in (sys.stdout, sys.stderr):
            stream.flush()
    except (KeyboardInterrupt, OSError, ValueError):
        pass
    os._exit(_INTERRUPTED)


def run(argv=None):
    """Run the ``gaitkit`` command (:func:`gaitkit.cli.main`, which exits with the command's status)."""
    try:
        from .cli import main

        main(argv)
    except KeyboardInterrupt:
        _exit_interrupted(announce=True)
    except SystemExit as exc:
        if exc.code != _INTERRUPTED:
            raise
        _exit_interrupted(announce=False)


if __name__ == "__main__":
    run()
