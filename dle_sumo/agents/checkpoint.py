"""Checkpoints and saved policies: written atomically (``files.atomic``), loaded with
the keys a caller needs checked, so a foreign or damaged file is one line, not a
traceback."""

from __future__ import annotations

import zipfile
from pathlib import Path

import torch

from dle_sumo.errors import DLEError
from dle_sumo.files.atomic import write_atomic


def save_atomic(obj, path: Path) -> None:
    """A torch checkpoint, written atomically."""
    write_atomic(Path(path), lambda f: torch.save(obj, f))


def load(path: Path, device="cpu", keys: tuple[str, ...] = ()):
    """A checkpoint's dict; a truncated, foreign or incomplete file is a one-line DLEError."""
    try:
        data = torch.load(path, map_location=device, weights_only=False)
    except FileNotFoundError:
        raise DLEError(f"{path}: not found") from None
    except Exception as exc:  # torch raises RuntimeError, UnpicklingError, EOFError, ...
        raise DLEError(f"{path}: not a readable checkpoint ({_why(path, exc)})") from None
    missing = [k for k in keys if not isinstance(data, dict) or k not in data]
    if missing:
        raise DLEError(f"{path}: not a dle-sumo checkpoint (missing {', '.join(missing)})")
    return data


def _why(path: Path, exc: Exception) -> str:
    """Why torch could not read ``path``: a torch archive cut short (a copy or a disk that
    filled up) makes torch say ``OSError: [Errno 22]`` or a miniz paragraph, neither of
    which names the cause."""
    try:
        with open(path, "rb") as f:
            torch_archive = f.read(4) == b"PK\x03\x04"  # torch.save writes a zip archive
    except OSError:
        torch_archive = False
    if torch_archive and not zipfile.is_zipfile(path):
        return "a torch archive cut short or damaged: its zip index is missing"
    return f"{type(exc).__name__}: {str(exc).split('. ')[0]}"
