"""Atomic files: written to a temporary file beside the target, then renamed.

``os.replace`` is atomic on POSIX, so a reader (or a resumed run) sees the old complete
file or the new complete file, never a torn one, even if the writer is killed mid-write.
A kill can leave the temporary (``.NAME.<random>.tmp``) behind: ``remove_stale_temps``
clears them when a run or study resumes. Checkpoints, run logs' configs, study results
and local-data containers are all written through ``write_atomic``.
"""

from __future__ import annotations

import os
import re
import uuid
from collections.abc import Callable
from pathlib import Path
from typing import BinaryIO

_TEMP = re.compile(r"\..+\.[a-z0-9_]{8}\.tmp")  # .NAME.<random>.tmp


def write_text_atomic(path: Path, text: str) -> None:
    """A text file (JSON, markdown), written atomically."""
    write_atomic(Path(path), lambda f: f.write(text.encode()))


def write_atomic(path: Path, write: Callable[[BinaryIO], object]) -> None:
    """``write(f)`` fills the file; the file appears at ``path`` complete or not at all."""
    tmp = path.parent / f".{path.name}.{uuid.uuid4().hex[:8]}.tmp"
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)  # mode: the umask's
    try:
        with os.fdopen(fd, "wb") as f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def remove_stale_temps(folder: Path, names: tuple[str, ...] = ()) -> list[Path]:
    """Deletes the temporaries of atomic writes a kill cut short in ``folder``: the
    ``.NAME.<8 chars>.tmp`` of this module (and of ``tempfile.mkstemp``, as older versions
    wrote them), and ``NAME.tmp`` for the ``names`` given (an older study's). Only for a
    folder this package writes alone, with no other process working in it."""
    folder = Path(folder)
    found = [p for p in folder.glob(".*.tmp") if _TEMP.fullmatch(p.name)]
    found += [folder / f"{name}.tmp" for name in names]
    removed = [p for p in found if p.is_file()]
    for path in removed:
        path.unlink(missing_ok=True)
    return removed
