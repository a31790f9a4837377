import os
import stat
import subprocess
import sys
import time
from pathlib import Path

import pytest
from gaitkit.sim.files import remove_stale_temporaries, write_atomic


def test_write_atomic_writes_and_replaces(tmp_path):
    path = tmp_path / "sub" / "out.txt"
    write_atomic(path, "one")
    write_atomic(path, b"two")
    assert path.read_bytes() == b"two"
    assert [p.name for p in path.parent.iterdir()] == ["out.txt"]


def test_write_atomic_uses_umask_permissions(tmp_path):
    old = os.umask(0o022)
    try:
        write_atomic(tmp_path / "out.txt", "x")
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "out.txt").stat().st_mode) == 0o644


def test_write_atomic_leaves_old_file_on_failure(tmp_path):
    path = tmp_path / "out.txt"
    write_atomic(path, "old")
    with pytest.raises(TypeError):
        write_atomic(path, 42)
    assert path.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["out.txt"]


def _temporary_of(tmp_path, pid, host=None):
    """A file named as write_atomic names its temporaries, as process ``pid`` would have left it."""
    from gaitkit.sim import files

    name = f".out.txt.gaitkit-{files._host() if host is None else host}-{pid}-abc_1234.tmp"
    (tmp_path / name).write_bytes(b"half")
    return name


def test_temporaries_are_named_for_their_writer(tmp_path, monkeypatch):
    from gaitkit.sim import files

    seen = []
    real = files.os.replace
    monkeypatch.setattr(files.os, "replace", lambda a, b: (seen.append(Path(a).name), real(a, b)))
    write_atomic(tmp_path / "out.txt", "x")
    assert len(seen) == 1 and files._TEMPORARY.match(seen[0])["pid"] == str(os.getpid())


def test_stale_temporaries_are_removed_and_nothing_else(tmp_path):
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()                                  # reaped: its PID names no process now
    alive = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    zombie = subprocess.Popen([sys.executable, "-c", "pass"])
    try:
        # Exited but not reaped (no poll or wait until the end): a killed writer as far as files go.
        while Path(f"/proc/{zombie.pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z":
            time.sleep(0.01)
        stale = {_temporary_of(tmp_path, dead.pid), _temporary_of(tmp_path, zombie.pid),
                 _temporary_of(tmp_path, os.getpid()), _temporary_of(tmp_path, alive.pid, host="elsewhere")}
        kept = {_temporary_of(tmp_path, alive.pid), ".out.txt.tmp", ".out.txt.abcd1234.tmp", "out.txt",
                ".x.gaitkit-h-12-ab.tmp.bak"}
        for name in kept - {_temporary_of(tmp_path, alive.pid)}:
            (tmp_path / name).write_text("theirs")
        (tmp_path / "sub").mkdir()
        deeper = _temporary_of(tmp_path / "sub", dead.pid)
        removed = remove_stale_temporaries(tmp_path, tmp_path / "missing")
        assert sorted(p.name for p in removed) == sorted(stale)
        assert {p.name for p in tmp_path.iterdir()} == kept | {"sub"}
        assert [p.name for p in (tmp_path / "sub").iterdir()] == [deeper]     # subfolders only when named
    finally:
        alive.kill()
        alive.wait()
        zombie.wait()
