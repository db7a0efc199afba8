"""One writer per folder: an ``flock`` on a lock file inside it.

Two ``train`` in one run folder, or two ``reproduce`` on one ``--out``, would interleave
their logs and record lengths that match neither. ``FolderLock`` holds ``fcntl.flock``
on ``FOLDER/.dle-sumo.lock`` while a command writes there; the kernel drops the lock
when its process ends, killed or not, so a stale lock never blocks a rerun (the file,
holding the last holder's pid, stays). The temporaries of atomic writes are flocked by
their writer too, so a cleaner can tell a live one (``in_use``) from what a kill left.
Where ``fcntl`` is missing (not POSIX) nothing is locked.
"""

from __future__ import annotations

import errno
import os
from pathlib import Path

from dle_sumo.errors import DLEError

try:
    import fcntl
except ImportError:  # pragma: no cover - Windows
    fcntl = None  # type: ignore[assignment]

LOCK_FILE = ".dle-sumo.lock"


def claim(fd: int) -> bool:
    """Takes the exclusive flock on ``fd`` without waiting; False where another holds it."""
    if fcntl is None:
        return True
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError as exc:
        if exc.errno in (errno.EAGAIN, errno.EWOULDBLOCK, errno.EACCES):
            return False
        raise
    return True


def in_use(path: Path) -> bool:
    """Whether a live process holds ``path``'s flock (a file or a folder)."""
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:  # gone, or not ours to open
        return False
    try:
        return not claim(fd)
    except OSError:
        return False
    finally:
        os.close(fd)


class FolderLock:
    """``with FolderLock(folder, "run folder"):`` the only dle-sumo writing ``folder``;
    a second is refused in one line naming the folder (and the holder's pid)."""

    def __init__(self, folder: Path, what: str):
        self.folder, self.what = Path(folder), what
        self.fd: int | None = None

    def acquire(self) -> None:
        if self.fd is not None:
            return
        path = self.folder / LOCK_FILE
        try:
            fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
        except OSError as exc:
            raise DLEError(f"{path}: cannot open the lock file ({exc.strerror})") from None
        try:
            free = claim(fd)
        except OSError as exc:
            os.close(fd)
            raise DLEError(f"{path}: cannot lock it ({exc.strerror})") from None
        if not free:
            holder = os.pread(fd, 32, 0).decode(errors="replace").strip()
            os.close(fd)
            pid = f" (pid {holder})" if holder.isdigit() else ""
            raise DLEError(
                f"{self.folder}: another dle-sumo{pid} holds this {self.what} and is "
                f"writing to it; wait for it to end (or stop it) and run again"
            )
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        self.fd = fd

    def release(self) -> None:
        if self.fd is not None:
            os.close(self.fd)  # closing the descriptor drops the flock
            self.fd = None

    def __enter__(self) -> FolderLock:
        self.acquire()
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()
