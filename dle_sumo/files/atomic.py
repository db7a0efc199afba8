"""Atomic files: written to a temporary file beside the target, then renamed.

``os.replace`` is atomic on POSIX, so a reader (or a resumed run) sees the old complete
file or the new complete file, never a torn one, even if the writer is killed mid-write.
A kill can leave the temporary behind: it is named ``.NAME.dle-<12 hex>.tmp``, a name
no person picks, and flocked while written (``files.lock``), so ``remove_stale_temps``
clears only what a killed dle-sumo left, never a user's file or a live writer's.
Checkpoints, run logs' configs, study results and local-data containers are all written
through ``write_atomic``.
"""

from __future__ import annotations

import contextlib
import os
import re
import shutil
import uuid
from collections.abc import Callable
from pathlib import Path
from typing import BinaryIO

from dle_sumo.files.lock import claim, in_use

_TEMP = re.compile(r"\.(?P<name>.+)\.dle-[0-9a-f]{12}\.(tmp|old)")  # see temp_path


def temp_path(path: Path, kind: str = "tmp") -> Path:
    """A fresh temporary name beside ``path``: ``.NAME.dle-<12 hex>.tmp`` (``kind``
    "old": a replaced folder on its way out)."""
    return path.parent / f".{path.name}.dle-{uuid.uuid4().hex[:12]}.{kind}"


def is_temp(name: str) -> bool:
    """Whether ``name`` is one of ``temp_path``'s (what a killed atomic write leaves)."""
    return _TEMP.fullmatch(name) is not None


def write_text_atomic(path: Path, text: str) -> None:
    """A text file (JSON, markdown), written atomically."""
    write_atomic(Path(path), lambda f: f.write(text.encode()))


def write_atomic(path: Path, write: Callable[[BinaryIO], object]) -> None:
    """``write(f)`` fills the file; the file appears at ``path`` complete or not at all."""
    tmp = temp_path(path)
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)  # mode: the umask's
    try:
        with os.fdopen(fd, "wb") as f:
            with contextlib.suppress(OSError):  # a file system without flock: unmarked
                claim(f.fileno())  # new, so free: marks it live for remove_stale_temps
            write(f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def remove_stale_temps(
    folder: Path, names: tuple[str, ...] = (), of: str | None = None
) -> list[Path]:
    """Deletes what atomic writes a kill cut short in ``folder``: the ``.NAME.dle-*.tmp``
    files and folders (``temp_path``) no live process holds, only those of ``of`` where
    given, and ``NAME.tmp`` for the ``names`` given (an older study's)."""
    folder = Path(folder)
    found = []
    for path in folder.glob(".*.dle-*"):
        match = _TEMP.fullmatch(path.name)
        if match and (of is None or match["name"] == of) and not in_use(path):
            found.append(path)
    found += [p for p in (folder / f"{name}.tmp" for name in names) if p.is_file()]
    for path in found:
        if path.is_dir() and not path.is_symlink():
            shutil.rmtree(path, ignore_errors=True)
        else:
            path.unlink(missing_ok=True)
    return found
