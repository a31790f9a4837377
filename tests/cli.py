"""The one way tests run the ``gaitkit`` command: in-process by default, a real subprocess where the process
itself is the point (signals, start-up imports, a changed environment)."""

import contextlib
import io
import subprocess
import sys
from pathlib import Path

__all__ = ["GAITS", "ROOT", "files", "gaitkit"]

ROOT = Path(__file__).resolve().parents[1]
GAITS = ROOT / "examples" / "gaits"


def gaitkit(*args, process=False, env=None, timeout=900):
    """Run ``gaitkit ARGS`` from the repository root and return a :class:`subprocess.CompletedProcess`
    (``returncode``, ``stdout``, ``stderr`` as text).

    In-process, :func:`gaitkit.cli.main` runs with stdout and stderr captured; it is the very code the
    console script runs, less about 0.4 s of interpreter and import start-up a call. An exception that
    ``main`` does not map to an exit code propagates and fails the test, where a subprocess would print a
    traceback and exit 1. ``process=True`` (implied by ``env``) runs ``python -m gaitkit`` instead."""
    argv = [str(a) for a in args]
    if process or env is not None:
        return subprocess.run([sys.executable, "-m", "gaitkit", *argv], capture_output=True, text=True, cwd=ROOT,
                              env=env, timeout=timeout)
    from gaitkit.cli import main

    # Byte streams under the text ones: a command may write bytes to stdout.
    out = io.TextIOWrapper(io.BytesIO(), encoding="utf-8", newline="")
    err = io.TextIOWrapper(io.BytesIO(), encoding="utf-8", newline="")
    code = 0
    with contextlib.chdir(ROOT), contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            main(argv)
        except SystemExit as exc:
            code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    out.flush()
    err.flush()
    return subprocess.CompletedProcess(argv, code, out.buffer.getvalue().decode(), err.buffer.getvalue().decode())


def files(directory):
    """Every file under ``directory``, by relative path, with its bytes: what "byte-identical" compares."""
    return {p.relative_to(directory).as_posix(): p.read_bytes() for p in sorted(Path(directory).rglob("*"))
            if p.is_file()}
