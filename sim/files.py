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
import tempfile
from pathlib import Path

from .errors import InputError

__all__ = ["content_digest", "read_json", "remove_stale_temporaries", "write_atomic"]

_TEMPORARY = re.compile(r"^\.(?P<target>.+)\.gaitkit-(?P<host>[A-Za-z0-9-]*)-(?P<pid>[0-9]+)-[A-Za-z0-9_]+\.tmp$")


def _host():
    """This machine's name as it appears in temporary names (no dots or separators of the pattern)."""
    return re.sub(r"[^A-Za-z0-9]", "", socket.gethostname())[:32]


def read_json(path):
    """Parse a JSON file; :class:`InputError` names the file on any failure."""
    path = Path(path)
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise InputError(path, None, f"cannot read: {exc.strerror or exc}") from None
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise InputError(path, None, f"not valid JSON: {exc}") from None


def content_digest(document):
    """``sha256:HEX`` of a JSON object without its ``digest`` key, as canonical JSON (sorted keys, no spaces,
    ASCII): what a file's ``digest`` field holds, so an edited or damaged file is told from a written one."""
    body = {key: value for key, value in document.items() if key != "digest"}
    text = json.dumps(body, sort_keys=True, separators=(",", ":"), ensure_ascii=True, allow_nan=False)
    return "sha256:" + hashlib.sha256(text.encode("ascii")).hexdigest()


def write_atomic(path, data):
    """Write ``data`` (str or bytes) to ``path`` through a temporary file in the same folder and a rename."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    payload = data.encode("utf-8") if isinstance(data, str) else data
    fd, temporary = tempfile.mkstemp(prefix=f".{path.name}.gaitkit-{_host()}-{os.getpid()}-", suffix=".tmp",
                                     dir=path.parent)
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
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise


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
