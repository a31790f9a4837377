"""``python -m gaitkit`` and the ``gaitkit`` console script: :func:`run`.

A Ctrl-C may come at any moment, also while the command line's own modules are still being imported (click
alone takes tens of milliseconds), before :func:`gaitkit.cli.main` can catch anything: :func:`run` guards that
import too, so an interrupt always ends in the one line "gaitkit: interrupted" and exit status 130, never a
traceback. Only ``os``, ``signal`` and ``sys``, loaded with the interpreter, are imported before the guard.

CPython drops a KeyboardInterrupt raised where it cannot propagate (it prints "Exception ignored in ..."):
a Ctrl-C landing while an import lock is released, say, would let the command run on and exit 0. The
handler :func:`run` installs therefore also records that the signal came, and a command that ends with any
other status after it exits 130 all the same.
"""

import os
import signal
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


_seen = []


def _on_interrupt(number, frame):
    _seen.append(number)
    raise KeyboardInterrupt


def run(argv=None):
    """Run the ``gaitkit`` command (:func:`gaitkit.cli.main`, which exits with the command's status)."""
    if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
        signal.signal(signal.SIGINT, _on_interrupt)
    try:
        from .cli import main

        main(argv)
    except KeyboardInterrupt:
        _exit_interrupted(announce=True)
    except SystemExit as exc:
        if exc.code == _INTERRUPTED:
            _exit_interrupted(announce=False)
        if _seen:
            _exit_interrupted(announce=True)       # the interrupt was dropped on its way: see the docstring
        raise


if __name__ == "__main__":
    run()
