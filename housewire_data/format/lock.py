"""One writer per output folder: an advisory lock file, ``OUT/.hwire.lock``.

Two runs writing one folder at once (two ``hwire build-dataset -o OUT``) race
on its temporary files and one of them dies half-way. :func:`output_lock`
makes the second run stop at once instead, with one line that names the folder
and the process holding it.

The lock is the kernel's ``flock`` on the file, not the file's existence: the
kernel releases it when its process ends, however it ends, so a lock left by a
killed run (its process gone) is simply taken over by the next run. The file
holds the holder's pid, host, start time and command line, for the message;
it is removed when the run ends. POSIX only (``fcntl``; where it is missing,
no lock is taken); on a network file system the lock is as good as that
system's ``flock``.
"""

from __future__ import annotations

import contextlib
import json
import os
import socket
import sys
import time
from collections.abc import Iterator
from pathlib import Path

from .errors import LockError, UsageError

__all__ = ["LOCK_NAME", "LockHolder", "output_lock", "read_holder"]

LOCK_NAME = ".hwire.lock"

try:
    import fcntl  # noqa: F401  (POSIX)

    _HAVE_FLOCK = True
except ImportError:  # pragma: no cover
    _HAVE_FLOCK = False


class LockHolder(dict):
    """What a lock file says about its run: ``pid``, ``host``, ``started`` (UTC, ISO 8601), ``command``."""

    def describe(self) -> str:
        pid = self.get("pid", "?")
        host = self.get("host")
        here = not host or host == socket.gethostname()
        where = f"pid {pid}" + ("" if here else f" on {host}")
        if here and isinstance(pid, int) and not _alive(pid):
            where += " (gone; a process it started still holds the lock)"
        parts = [where]
        if self.get("started"):
            parts.append(f"started {self['started']}")
        if self.get("command"):
            parts.append(repr(self["command"]))
        return ", ".join(parts)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process
        return True
    return True


def read_holder(folder: str | os.PathLike) -> LockHolder | None:
    """The run recorded in ``folder``'s lock file, or None if there is none or it is unreadable.

    A live lock's file can be read while its holder is still writing it: then
    the record is empty (``LockHolder()``).
    """
    path = Path(folder) / LOCK_NAME
    try:
        text = path.read_text()
    except (FileNotFoundError, NotADirectoryError):
        return None
    except OSError:
        return LockHolder()
    try:
        data = json.loads(text)
    except ValueError:
        return LockHolder()
    return LockHolder(data) if isinstance(data, dict) else LockHolder()


def _record(command: str | None) -> bytes:
    return json.dumps({
        "pid": os.getpid(),
        "host": socket.gethostname(),
        "started": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        "command": command if command is not None else " ".join([Path(sys.argv[0]).name, *sys.argv[1:]]),
    }).encode()


def _acquire(folder: Path, command: str | None) -> tuple[int, LockHolder | None]:
    """Lock ``folder``; returns the locked file descriptor and the stale holder taken over (or None)."""
    import fcntl

    path = folder / LOCK_NAME
    for _ in range(100):
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            holder = read_holder(folder) or LockHolder()
            for _ in range(20):  # the holder may be between its flock and its write
                if holder.get("pid") is not None:
                    break
                time.sleep(0.01)
                holder = read_holder(folder) or LockHolder()
            raise LockError(f"{folder}: another hwire run is writing this folder ({holder.describe()}); "
                            "wait for it to finish or choose another -o") from None
        except BaseException:
            os.close(fd)
            raise
        # the previous holder removes the file as it releases it: if the name is now
        # another file (or none), our lock is on a dead inode; start again
        try:
            same = os.stat(path).st_ino == os.fstat(fd).st_ino
        except FileNotFoundError:
            same = False
        if not same:
            os.close(fd)
            continue
        stale = None
        old = os.pread(fd, 1 << 16, 0)
        if old:  # the record of a run that was killed
            try:
                data = json.loads(old)
            except ValueError:
                data = None
            stale = LockHolder(data) if isinstance(data, dict) else LockHolder()
        record = _record(command)
        os.ftruncate(fd, 0)
        os.pwrite(fd, record, 0)
        os.fsync(fd)
        return fd, stale
    raise LockError(f"{folder}: could not lock {path} (it keeps being replaced)")  # pragma: no cover


@contextlib.contextmanager
def output_lock(folder: str | os.PathLike, command: str | None = None) -> Iterator[LockHolder | None]:
    """Hold ``folder``'s one-writer lock for the ``with`` block.

    Creates ``folder`` (and its parents) if needed, and removes it again if
    the block wrote nothing into it (a run refused for its options). Child
    processes forked inside the block (a build's worker pool) share the lock.

    Parameters
    ----------
    folder : path
        The output folder.
    command : str, optional
        What to record as the holder's command line (default: ``sys.argv``).

    Yields
    ------
    LockHolder or None
        The record of a stale lock taken over (its process gone), or None.

    Raises
    ------
    LockError
        Another live process holds the lock: the message names the folder and
        that process (pid, start time, command line).
    UsageError
        ``folder`` exists and is not a folder.
    """
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise UsageError(f"{folder}: exists and is not a folder")
    created = not folder.exists()
    folder.mkdir(parents=True, exist_ok=True)
    if not _HAVE_FLOCK:  # pragma: no cover  (Windows: no flock, no lock)
        yield None
        return
    try:
        fd, stale = _acquire(folder, command)
    except BaseException:
        _remove_if_empty(folder, created)
        raise
    try:
        yield stale
    finally:
        # unlink before unlocking: a run that opened the old file finds it gone and retries
        with contextlib.suppress(FileNotFoundError):
            os.unlink(folder / LOCK_NAME)
        os.close(fd)
        _remove_if_empty(folder, created)


def _remove_if_empty(folder: Path, created: bool) -> None:
    """A run that stops before writing anything (a refused option) leaves no folder it created."""
    if created:
        with contextlib.suppress(OSError):  # not empty, or gone: leave it
            folder.rmdir()
