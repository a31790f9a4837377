"""Reading JSON input files with one-line errors, and writing output files atomically (a reader never sees a
half-written file).

Every output goes through a temporary file beside its target, renamed over it when complete. A process killed
mid-write leaves that temporary behind; its name says whose it is (``.best.json.gaitkit-HOST-PID-XXXXXXXX.tmp``),
so a later run can tell its own strays from a live writer's and from everybody else's files
(:func:`remove_stale_temporaries`).
"""

import hashlib
import json
import os
import re
import socket
import stat
import tempfile
from pathlib import Path

from .errors import InputError

__all__ = ["MAX_INPUT_BYTES", "check_writable", "content_digest", "output_path", "parse_json", "read_bytes",
           "read_json", "remove_stale_temporaries", "write_atomic", "write_error"]

#: The largest input file read (64 MiB): every gaitkit input is far smaller, and a larger one is refused
#: before it is read rather than exhausting memory.
MAX_INPUT_BYTES = 64 << 20

_TEMPORARY = re.compile(r"^\.(?P<target>.+)\.gaitkit-(?P<host>[A-Za-z0-9-]*)-(?P<pid>[0-9]+)-[A-Za-z0-9_]+\.tmp$")


def _host():
    """This machine's name as it appears in temporary names (no dots or separators of the pattern)."""
    return re.sub(r"[^A-Za-z0-9]", "", socket.gethostname())[:32]


def read_bytes(path, what="file"):
    """The bytes of the regular file ``path``; :class:`InputError` for anything else. A FIFO, device or
    directory is refused before it is opened (reading a FIFO would block until a writer comes), and so is
    a file larger than :data:`MAX_INPUT_BYTES`."""
    path = Path(path)
    try:
        info = os.stat(path)
        if not stat.S_ISREG(info.st_mode):
            kind = "a directory" if stat.S_ISDIR(info.st_mode) else "not a regular file"
            raise InputError(path, None, f"cannot read {what}: {kind}, got mode {stat.filemode(info.st_mode)}")
        if info.st_size > MAX_INPUT_BYTES:
            raise InputError(path, None, f"cannot read {what}: larger than {MAX_INPUT_BYTES} bytes, "
                                         f"got {info.st_size}")
        # O_NONBLOCK: should the path have become a FIFO since the stat, opening it does not wait for a writer.
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
        with os.fdopen(fd, "rb") as handle:
            if not stat.S_ISREG(os.fstat(handle.fileno()).st_mode):
                raise InputError(path, None, f"cannot read {what}: not a regular file")
            return handle.read(MAX_INPUT_BYTES + 1)
    except OSError as exc:
        raise InputError(path, None, f"cannot read {what}: {exc.strerror or exc}") from None


def parse_json(data, source):
    """Parse JSON ``data`` (bytes or str) read from ``source``; :class:`InputError` names it on any failure,
    including nesting too deep for the parser and integers of more digits than Python converts (4300)."""
    try:
        text = data.decode("utf-8") if isinstance(data, bytes) else data
        return json.loads(text)
    except UnicodeDecodeError:
        raise InputError(source, None, "not valid JSON: not UTF-8 text") from None
    except json.JSONDecodeError as exc:
        raise InputError(source, None, f"not valid JSON: {exc}") from None
    except RecursionError:
        raise InputError(source, None, "not valid JSON: nested too deeply") from None
    except ValueError as exc:   # an integer of more than sys.get_int_max_str_digits() digits
        raise InputError(source, None, f"not valid JSON: {str(exc).split(';')[0]}") from None


def read_json(path):
    """Parse a JSON file; :class:`InputError` names the file on any failure."""
    return parse_json(read_bytes(path), str(Path(path)))


def write_error(path, exc):
    """The one-line :class:`InputError` for a failed write: the user named an output path that cannot be
    written (no such folder, a regular file as folder, no permission, a full disk). Exit code 2."""
    if isinstance(exc, FileExistsError | NotADirectoryError):
        # mkdir's "File exists" for a folder that is a regular file says too little: name that file.
        blocking = next((p for p in reversed(path.parents) if p.exists() and not p.is_dir()), None)
        if blocking is not None:
            return InputError(path, None, f"cannot write: not a directory: {blocking}")
    return InputError(path, None, f"cannot write: {exc.strerror or exc}")


def content_digest(document):
    """``sha256:HEX`` of a JSON object without its ``digest`` key, as canonical JSON (sorted keys, no spaces,
    ASCII): what a file's ``digest`` field holds, so an edited or damaged file is told from a written one."""
    body = {key: value for key, value in document.items() if key != "digest"}
    text = json.dumps(body, sort_keys=True, separators=(",", ":"), ensure_ascii=True, allow_nan=False)
    return "sha256:" + hashlib.sha256(text.encode("ascii")).hexdigest()


def _temporary_beside(path):
    """Make ``path``'s folder and a new empty temporary file beside ``path``, named for this process as
    :func:`remove_stale_temporaries` expects; ``(fd, name)``. OSError if that cannot be done."""
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.is_dir():
        raise IsADirectoryError(21, "Is a directory")
    return tempfile.mkstemp(prefix=f".{path.name}.gaitkit-{_host()}-{os.getpid()}-", suffix=".tmp", dir=path.parent)


def output_path(path):
    """The file an output to ``path`` replaces: a symbolic link's target (the link itself stays a link), the
    path itself otherwise. :class:`InputError` if that is something other than a regular file: renaming a
    finished file over a FIFO or a device (``/dev/null``, even) would replace it, not write to it."""
    path = Path(path)
    resolved = Path(os.path.realpath(path)) if path.is_symlink() else path
    try:
        mode = os.stat(resolved).st_mode
    except OSError:
        return resolved         # nothing there yet (or unreachable: the write says why)
    if not (stat.S_ISREG(mode) or stat.S_ISDIR(mode)):
        raise InputError(path, None, f"cannot write: not a regular file, got mode {stat.filemode(mode)}")
    return resolved


def write_atomic(path, data):
    """Write ``data`` (str or bytes) to ``path`` through a temporary file in the same folder and a rename
    (through a symbolic link to the file it names; see :func:`output_path`).

    Any OSError (the folder cannot be made or written, the disk is full) is an :class:`InputError` naming
    ``path`` and the reason: one line and exit code 2 from the CLI; nothing is left behind."""
    path = output_path(path)
    payload = data.encode("utf-8") if isinstance(data, str) else data
    if not isinstance(payload, bytes | bytearray | memoryview):
        raise TypeError(f"data must be str or bytes, got {type(data).__name__}")
    try:
        fd, temporary = _temporary_beside(path)
    except OSError as exc:
        raise write_error(path, exc) from None
    try:
        # mkstemp creates the file 0600; an output file gets the usual permissions under the umask.
        umask = os.umask(0)
        os.umask(umask)
        os.fchmod(fd, 0o666 & ~umask)
        with os.fdopen(fd, "wb") as handle:
            handle.write(payload)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(temporary, path)
    except BaseException as exc:
        Path(temporary).unlink(missing_ok=True)
        if isinstance(exc, OSError):
            raise write_error(path, exc) from None
        raise


def check_writable(path):
    """Make ``path``'s folder and check that a file can be created in it, for an output written only after a
    long computation (or by a library that does not use :func:`write_atomic`); :func:`write_error` if not."""
    path = output_path(path)
    try:
        fd, temporary = _temporary_beside(path)
        os.close(fd)
        os.unlink(temporary)
    except OSError as exc:
        raise write_error(path, exc) from None


def _alive(pid):
    """Whether process ``pid`` of this machine still runs (a killed child not yet reaped does not)."""
    if pid == os.getpid():
        return False        # the caller cleans up before it writes: none of its own files is in flight
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True         # somebody else's process
    try:
        with open(f"/proc/{pid}/stat", encoding="ascii") as handle:
            return handle.read().rsplit(")", 1)[1].split()[0] != "Z"
    except (OSError, IndexError):
        return True


def remove_stale_temporaries(*directories):
    """Remove the temporaries that :func:`write_atomic` left in ``directories`` (not their subfolders) when
    its process was killed mid-write, and return their paths. Only names of write_atomic's pattern are
    touched, and of those not a live process's of this machine: another gaitkit may be writing there.
    Missing directories are skipped."""
    removed = []
    here = _host()
    for directory in directories:
        try:
            entries = sorted(os.scandir(directory), key=lambda e: e.name)
        except (FileNotFoundError, NotADirectoryError):
            continue
        for entry in entries:
            match = _TEMPORARY.match(entry.name)
            if match is None or not entry.is_file(follow_symlinks=False):
                continue
            if match["host"] == here and _alive(int(match["pid"])):
                continue
            Path(entry.path).unlink(missing_ok=True)
            removed.append(Path(entry.path))
    return removed
