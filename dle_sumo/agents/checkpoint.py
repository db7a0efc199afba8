"""Atomic files: written to a temporary file beside the target, then renamed.

``os.replace`` is atomic on POSIX, so a reader (or a resumed run) sees the old complete
file or the new complete file, never a torn one, even if the writer is killed mid-write.
A kill can leave the temporary (``.NAME.<random>.tmp``) behind: ``remove_stale_temps``
clears them when a run or study resumes.
"""

from __future__ import annotations

import os
import uuid
from collections.abc import Callable
from pathlib import Path
from typing import BinaryIO

import torch

from dle_sumo.errors import DLEError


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


def remove_stale_temps(folder: Path, recursive: bool = False) -> list[Path]:
    """Deletes the ``*.tmp`` files of atomic writes killed before their rename (and the
    ``NAME.tmp`` ones of older versions). Only for folders this package writes alone:
    a run directory or a study folder while no other process works in it."""
    found = Path(folder).rglob("*.tmp") if recursive else Path(folder).glob("*.tmp")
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
