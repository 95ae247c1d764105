"""The one-writer lock of an output folder, with real concurrent processes."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from housewire_data.format.errors import LockError
from housewire_data.format.lock import LOCK_NAME, output_lock, read_holder

ROOT = Path(__file__).resolve().parents[3]

HOLDER = textwrap.dedent("""
    import os, sys, time
    from housewire_data.format.lock import output_lock
    with output_lock(sys.argv[1], command="holder " + sys.argv[1]):
        child = os.fork() if sys.argv[2] == "fork" else 0  # a worker that shares the lock
        if child == 0 and sys.argv[2] == "fork":
            sys.stdin.close()
            time.sleep(60)
            os._exit(0)
        print("locked", child, flush=True)
        sys.stdin.readline()  # hold until told (or killed)
""")


def hold(folder: Path, fork: bool = False) -> tuple[subprocess.Popen, int]:
    """A separate process holding ``folder``'s lock until its stdin gets a line (and the pid of
    the child it forked inside the lock, or 0)."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    p = subprocess.Popen([sys.executable, "-c", HOLDER, str(folder), "fork" if fork else "-"], stdin=subprocess.PIPE,
                         stdout=subprocess.PIPE, text=True, env=env)
    word, child = p.stdout.readline().split()
    assert word == "locked"
    return p, int(child)


def release(p: subprocess.Popen) -> None:
    p.stdin.write("\n")
    p.stdin.flush()
    assert p.wait(timeout=30) == 0


def test_lock_records_the_holder_and_is_removed_after(tmp_path):
    out = tmp_path / "new" / "out"
    with output_lock(out, command="hwire test") as stale:
        assert stale is None
        h = read_holder(out)
        assert h["pid"] == os.getpid() and h["command"] == "hwire test" and h["started"].endswith("Z")
    assert not out.exists() and out.parent.is_dir()  # nothing written: the folder it made goes too
    out.mkdir()
    with output_lock(out):  # a folder that was there stays, without the lock file
        (out / "kept").write_text("x")
    assert [p.name for p in out.iterdir()] == ["kept"]


def test_a_live_lock_in_another_process_refuses_at_once_naming_folder_and_process(tmp_path):
    p, _ = hold(tmp_path)
    try:
        with pytest.raises(LockError) as e, output_lock(tmp_path):
            raise AssertionError("must not get the lock")  # pragma: no cover
        msg = str(e.value)
        assert "\n" not in msg and msg.startswith(f"{tmp_path}: another hwire run is writing this folder")
        assert f"pid {p.pid}" in msg and f"'holder {tmp_path}'" in msg
        assert read_holder(tmp_path)["pid"] == p.pid  # the refused run left the holder's record alone
    finally:
        release(p)
    assert not (tmp_path / LOCK_NAME).exists()
    with output_lock(tmp_path) as stale:
        assert stale is None


def test_a_stale_lock_of_a_killed_process_is_taken_over(tmp_path):
    p, _ = hold(tmp_path)
    p.send_signal(signal.SIGKILL)
    p.wait(timeout=30)
    assert read_holder(tmp_path)["pid"] == p.pid  # the file outlives its process
    with output_lock(tmp_path) as stale:
        assert stale["pid"] == p.pid and stale["command"] == f"holder {tmp_path}"
        assert read_holder(tmp_path)["pid"] == os.getpid()
    assert not (tmp_path / LOCK_NAME).exists()


def test_a_file_where_the_folder_should_be(tmp_path):
    from housewire_data.format.errors import UsageError

    (tmp_path / "f").write_text("x")
    with pytest.raises(UsageError, match="exists and is not a folder"), output_lock(tmp_path / "f"):
        pass  # pragma: no cover


def test_a_lock_kept_by_the_children_of_a_killed_run_is_not_stale(tmp_path):
    p, child = hold(tmp_path, fork=True)
    p.send_signal(signal.SIGKILL)
    p.wait(timeout=30)
    try:
        with pytest.raises(LockError, match=rf"\(pid {p.pid} \(gone; a process it started still holds the lock\), "), \
                output_lock(tmp_path):
            raise AssertionError("must not get the lock")  # pragma: no cover
    finally:
        os.kill(child, signal.SIGKILL)
    deadline = time.time() + 30
    while time.time() < deadline:  # the child is not ours to wait for: poll until the kernel drops its lock
        try:
            with output_lock(tmp_path) as stale:
                assert stale["pid"] == p.pid
            break
        except LockError:
            time.sleep(0.05)
    else:
        raise AssertionError("the lock outlived every process that held it")
