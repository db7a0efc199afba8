"""Atomic files: written to a temporary file beside the target, then renamed.

``os.replace`` is atomic on POSIX, so a reader (or a resumed run) sees the old complete
file or the new complete file, never a torn one, even if the writer is killed mid-write.
A kill can leave the temporary (``.NAME.<random>.tmp``) behind: ``remove_stale_temps``
clears them when a run or study resumes.
"""

from __future__ import annotations

import os
import re
import uuid
from collections.abc import Callable
from pathlib import Path
from typing import BinaryIO

import torch

from dle_sumo.errors import DLEError

_TEMP = re.compile(r"\..+\.[a-z0-9_]{8}\.tmp")  # .NAME.<random>.tmp


def save_atomic(obj, path: Path) -> None:
    """A torch checkpoint, written atomically."""
    _write_atomic(Path(path), lambda f: torch.save(obj, f))


def write_text_atomic(path: Path, text: str) -> None:
    """A text file (JSON, markdown), written atomically."""
    _write_atomic(Path(path), lambda f: f.write(text.encode()))


def _write_atomic(path: Path, write: Callable[[BinaryIO], object]) -> None:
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


def load(path: Path, device="cpu", keys: tuple[str, ...] = ()):
    """A checkpoint's dict; a truncated, foreign or incomplete file is a one-line DLEError."""
    try:
        data = torch.load(path, map_location=device, weights_only=False)
    except FileNotFoundError:
        raise DLEError(f"{path}: not found") from None
    except Exception as exc:  # torch raises RuntimeError, UnpicklingError, EOFError, ...
        raise DLEError(f"{path}: not a readable checkpoint ({type(exc).__name__}: {exc})") from None
    missing = [k for k in keys if not isinstance(data, dict) or k not in data]
    if missing:
        raise DLEError(f"{path}: not a dle-sumo checkpoint (missing {', '.join(missing)})")
    return data
