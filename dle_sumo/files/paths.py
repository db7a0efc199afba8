"""Paths a region folder may name. A region folder is untrusted input (copying one is how
a region is added), so what it names must stay inside it once every symlink is followed
and after the expansion SUMO's tools apply to option values: ``${VAR}`` (an unset one
expands to nothing, so ``${UNSET}/etc`` is absolute) and a leading ``~`` (the home folder).
"""

from __future__ import annotations

import os
import unicodedata
from pathlib import Path

from dle_sumo.errors import DLEError

# what SUMO's tools expand in an option value (StringUtils::substituteEnvironment)
SUMO_EXPANDED = ("$", "~")


def sumo_expands(value: str) -> bool:
    """Whether SUMO would read ``value`` as something else (an environment variable, ~)."""
    return any(mark in value for mark in SUMO_EXPANDED)


def real(path: Path | str) -> Path:
    """The path with every symlink followed, a dangling one too (where a write would land)."""
    return Path(os.path.realpath(path))


def leaves(path: Path | str, folder: Path | str) -> bool:
    """Whether ``path``, its symlinks followed, lies outside ``folder``."""
    return not real(path).is_relative_to(real(folder))


def sealed(path: Path, folder: Path, what: str) -> Path:
    """``path`` if it stays inside ``folder`` with its symlinks followed, else a DLEError."""
    if leaves(path, folder):
        raise DLEError(
            f"{what} {path} leads to {real(path)}, outside the region folder {folder} (a "
            f"symlink or '..'): a region folder may read and write only its own files"
        )
    return path


def written_at(path: Path) -> Path:
    """Where an atomic write of ``path`` lands: its folder's real path, its own name (the
    rename replaces a symlink there rather than following it)."""
    return real(path.parent) / path.name


def has_control(text: str) -> bool:
    """Control or format characters (terminal escapes, bidi overrides, NUL): printed raw,
    they rewrite the terminal or hide what a message says."""
    return any(unicodedata.category(c)[0] == "C" for c in text)


def region_folder_of(path: Path | str, manifest: str = "region.toml") -> Path | None:
    """The region folder ``path`` lies in (itself or an ancestor holding ``manifest``,
    symlinks followed), else None."""
    for folder in (real(path), *real(path).parents):
        if (folder / manifest).is_file():
            return folder
    return None


def outside_regions(path: Path | str, what: str = "--out") -> Path:
    """``path`` unless it lies inside a region folder: a run or study written there would
    mix with the region's files (and travel with it when the region is copied)."""
    folder = region_folder_of(path)
    if folder is not None:
        raise DLEError(
            f"{what} {path}: lies inside the region folder {folder} (it holds region.toml); "
            f"write runs and studies outside region folders"
        )
    return Path(path)
