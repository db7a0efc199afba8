"""Atomic checkpoint files: written to a temporary file beside the target, then renamed.

``os.replace`` is atomic on POSIX, so a reader (or a resumed run) sees the old complete
file or the new complete file, never a torn one, even if the writer is killed mid-write.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import torch

from dle_sumo.errors import DLEError


def save_atomic(obj, path: Path) -> None:
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            torch.save(obj, f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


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
