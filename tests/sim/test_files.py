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


# Issue 16: unwritable outputs and unreadable inputs are one-line InputErrors, and leave nothing behind.
def test_write_under_a_regular_file_names_it(tmp_path):
    from gaitkit.sim.errors import InputError

    (tmp_path / "plain").write_text("x")
    with pytest.raises(InputError, match=r"cannot write: not a directory: .*plain$"):
        write_atomic(tmp_path / "plain" / "sub" / "out.hex", "data")
    with pytest.raises(InputError, match="cannot write: No such file or directory"):
        write_atomic("/proc/nonexistent-gaitkit/out.hex", "data")


def test_full_disk_is_one_line_and_leaves_no_temporary(tmp_path, monkeypatch):
    import errno

    from gaitkit.sim.errors import InputError

    def full(fd):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(os, "fsync", full)
    with pytest.raises(InputError) as info:
        write_atomic(tmp_path / "out.hex", "data")
    assert info.value.line() == f"{tmp_path / 'out.hex'}: cannot write: No space left on device"
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(("text", "problem"), [
    ("[" * 200_000, "nested too deeply"),
    ('{"a": ' * 100_000, "nested too deeply"),
    ("1" * 5000, "4300"),
    ("\xff", "not valid JSON"),
], ids=["nested arrays", "nested objects", "5000 digits", "not utf-8"])
def test_unparseable_json_is_one_line(tmp_path, text, problem):
    from gaitkit.sim.errors import InputError
    from gaitkit.sim.files import read_json

    path = tmp_path / "gait.json"
    path.write_bytes(text.encode("latin-1"))
    with pytest.raises(InputError, match=problem) as info:
        read_json(path)
    assert "\n" not in info.value.line() and info.value.source == str(path)


def test_non_regular_inputs_are_refused_before_opening(tmp_path):
    from gaitkit.sim.errors import InputError
    from gaitkit.sim.files import read_bytes

    os.mkfifo(tmp_path / "fifo")
    with pytest.raises(InputError, match="not a regular file, got mode p"):
        read_bytes(tmp_path / "fifo")
    with pytest.raises(InputError, match="a directory"):
        read_bytes(tmp_path)
    with pytest.raises(InputError, match="not a regular file"):
        read_bytes("/dev/zero")


def test_outputs_go_through_links_and_never_over_devices_or_fifos(tmp_path):
    from gaitkit.sim.errors import InputError

    (tmp_path / "real.txt").write_text("old")
    (tmp_path / "link.txt").symlink_to("real.txt")
    write_atomic(tmp_path / "link.txt", "new")
    assert (tmp_path / "link.txt").is_symlink() and (tmp_path / "real.txt").read_text() == "new"
    os.mkfifo(tmp_path / "fifo")
    for target in (tmp_path / "fifo", Path("/dev/null")):
        with pytest.raises(InputError, match=r"cannot write: not a regular file, got mode [pc]"):
            write_atomic(target, "x")
    assert stat.S_ISFIFO(os.stat(tmp_path / "fifo").st_mode) and stat.S_ISCHR(os.stat("/dev/null").st_mode)


def test_a_line_break_in_a_name_stays_one_line():
    from gaitkit.sim.errors import InputError

    assert InputError("a\nb.json", "x\ry", "bad").line() == "a\\nb.json: x\\ry: bad"
