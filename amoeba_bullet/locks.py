"""One writer per output folder: an advisory lock file inside the folder.

A batch folder or a run folder is written by one process at a time. The first process to
take a folder writes its record (pid, host, start time, command) into
``FOLDER/.amoeba-bullet.lock`` and holds an exclusive ``fcntl.flock`` on that file; a second
process finds the lock taken and is refused with one line naming the holder. The kernel
drops a ``flock`` when its process ends, however it ends, so a folder whose holder was
killed is free again; the record the killed process left behind is then taken over with a
one-line note on stderr. A record written on another host (a shared file system, where
``flock`` may not reach across machines) cannot be checked from here and is refused,
naming the lock file to delete when that process is known to be gone.

A process may take the same folder again (the lock counts its takers); the file is removed
when the last one releases it, and at the latest when the interpreter exits.
"""

from __future__ import annotations

import atexit
import datetime as _dt
import errno
import fcntl
import json
import os
import socket
import sys
import time
from pathlib import Path

from amoeba_bullet.errors import UserInputError

#: Name of the lock file inside a locked folder.
LOCK_NAME = ".amoeba-bullet.lock"

#: How long a refused process waits for the holder's record to appear (s): the holder
#: writes it right after taking the lock, so an empty record is seen only in that instant.
RECORD_WAIT_S = 1.0


class FolderBusyError(UserInputError):
    """The folder is being written by another process."""


def _host() -> str:
    return socket.gethostname()


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # exists, owned by another user
        return True
    return True


def _read_record(fd: int) -> dict | None:
    os.lseek(fd, 0, os.SEEK_SET)
    data = b""
    while chunk := os.read(fd, 4096):
        data += chunk
    try:
        record = json.loads(data.decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError):
        return None
    return record if isinstance(record, dict) else None


def describe(record: dict | None) -> str:
    """A lock record as words: ``pid 123 on host h since 2026-12-17T01:40:00Z (cmd)``."""
    if not record:
        return "another process (no record)"
    text = f"pid {record.get('pid')} on host {record.get('host')!s}"
    if record.get("started"):
        text += f" since {record['started']}"
    if record.get("command"):
        text += f" ({record['command']})"
    return text


class FolderLock:
    """The lock of one folder (``label`` names it in messages, e.g. ``--out``)."""

    def __init__(self, folder: str | os.PathLike, label: str = "--out") -> None:
        self.folder = Path(folder)
        self.label = label
        self.path = self.folder / LOCK_NAME
        self._fd: int | None = None
        self._owner = 0  # the pid that took the lock (a forked child must not release it)

    @property
    def held(self) -> bool:
        return self._fd is not None

    def acquire(self) -> FolderLock:
        """Take the folder or raise :class:`FolderBusyError`; a stale record is taken over
        with a note on stderr."""
        while True:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError as exc:
                if exc.errno not in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                    os.close(fd)
                    raise
                record = self._wait_record(fd)
                os.close(fd)
                raise FolderBusyError(
                    f"{self.label} {str(self.folder)!r} is in use by {describe(record)}; "
                    "wait for it to end or choose another folder") from None
            # The file may have been removed by its last holder between open and flock:
            # then this lock is on a deleted file and the path must be opened again.
            try:
                same = os.fstat(fd).st_ino == os.stat(self.path).st_ino
            except FileNotFoundError:
                same = False
            if same:
                break
            os.close(fd)
        old = _read_record(fd)
        if old and old.get("host") != _host():
            fcntl.flock(fd, fcntl.LOCK_UN)
            os.close(fd)
            raise FolderBusyError(
                f"{self.label} {str(self.folder)!r} is locked by {describe(old)}, another "
                f"host; delete {str(self.path)!r} if that process is gone")
        if old and old.get("pid") != os.getpid():
            state = "running, not holding it" if _pid_alive(int(old.get("pid") or 0)) \
                else "gone"
            print(f"amoeba-bullet: note: {self.label} {str(self.folder)!r}: took over the "
                  f"stale lock of {describe(old)} (that process is {state})", file=sys.stderr)
        record = {"pid": os.getpid(), "host": _host(),
                  "started": _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
                  "command": " ".join([Path(sys.argv[0]).name, *sys.argv[1:2]])}
        os.ftruncate(fd, 0)
        os.pwrite(fd, json.dumps(record).encode(), 0)
        os.fsync(fd)
        self._fd, self._owner = fd, os.getpid()
        return self

    def _wait_record(self, fd: int) -> dict | None:
        """The holder's record; it is written just after the lock is taken, so an empty
        file is read again for up to :data:`RECORD_WAIT_S`."""
        deadline = time.monotonic() + RECORD_WAIT_S
        record = _read_record(fd)
        while record is None and time.monotonic() < deadline:
            time.sleep(0.02)
            record = _read_record(fd)
        return record

    def release(self) -> None:
        """Remove the lock file and drop the lock (removed first, while still held, so a
        process waiting on the old file sees it is gone and opens the path again)."""
        if self._fd is None:
            return
        if self._owner != os.getpid():  # a forked child: the lock is its parent's
            os.close(self._fd)
            self._fd = None
            return
        try:
            self.path.unlink(missing_ok=True)
        except OSError:
            pass  # the folder was removed or made read-only: the lock goes with the fd
        fcntl.flock(self._fd, fcntl.LOCK_UN)
        os.close(self._fd)
        self._fd = None

    def __enter__(self) -> FolderLock:
        return self.acquire()

    def __exit__(self, *exc) -> None:
        self.release()


# -- per-process registry: a folder taken twice by one process is one lock ------------------
_HELD: dict[Path, list] = {}  # resolved folder -> [FolderLock, count]


def _key(folder: str | os.PathLike) -> Path:
    return Path(folder).resolve()


def take(folder: str | os.PathLike, label: str = "--out") -> FolderLock:
    """Take ``folder`` for this process (again: a count, no new lock); returns its lock.
    Raises :class:`FolderBusyError` when another process holds it."""
    key = _key(folder)
    entry = _HELD.get(key)
    if entry is None:
        entry = _HELD[key] = [FolderLock(folder, label).acquire(), 0]
    entry[1] += 1
    return entry[0]


def give_back(folder: str | os.PathLike) -> None:
    """Undo one :func:`take`; the last one releases the folder."""
    key = _key(folder)
    entry = _HELD.get(key)
    if entry is None:
        return
    entry[1] -= 1
    if entry[1] <= 0:
        del _HELD[key]
        entry[0].release()


def is_taken(folder: str | os.PathLike) -> bool:
    """Whether this process holds ``folder``."""
    return _key(folder) in _HELD


def release_all() -> None:
    """Release every folder this process holds (at exit, and after a command returns)."""
    while _HELD:
        _, (lock, _) = _HELD.popitem()
        lock.release()


atexit.register(release_all)


class held:
    """``with held(folder):`` takes the folder for the block (nested takes are counted)."""

    def __init__(self, folder: str | os.PathLike, label: str = "--out") -> None:
        self.folder, self.label = folder, label

    def __enter__(self) -> FolderLock:
        return take(self.folder, self.label)

    def __exit__(self, *exc) -> None:
        give_back(self.folder)
