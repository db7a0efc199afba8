"""Checkpoints and saved policies: written atomically (``files.atomic``), loaded with
the keys a caller needs checked, so a foreign or damaged file is one line, not a
traceback.

A run folder may come from a stranger, and unpickling runs whatever the pickle names.
So files are read with ``torch.load(weights_only=True)``: tensors and plain data (dicts,
lists, tuples, str, int, float, bool, None) only, which is all dle-sumo writes (numpy
arrays go in as tensors, RNG states as dicts of ints). A file naming anything else is
refused before any of it is built; one holding numpy objects was written by an older
dle-sumo and is refused as such, never unpickled.
"""

from __future__ import annotations

import _compat_pickle
import pickle
import re
import warnings
import zipfile
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import torch

from dle_sumo.errors import DLEError
from dle_sumo.files.atomic import write_atomic

_GLOBAL = re.compile(r"GLOBAL ([\w.]+)")  # how torch's weights-only unpickler names it
_DETAIL = re.compile(r"WeightsUnpickler error:\s*([^\n]+)")  # its reason, after a paragraph


def save_atomic(obj, path: Path) -> None:
    """A torch checkpoint, written atomically."""
    write_atomic(Path(path), lambda f: torch.save(obj, f))


def load(path: Path, device="cpu", keys: tuple[str, ...] = ()):
    """A checkpoint's dict; a truncated, foreign or incomplete file, or one that would run
    code when unpickled, is a one-line DLEError."""
    try:
        with warnings.catch_warnings():  # torch warns about a plain pickle, then fails
            warnings.simplefilter("ignore")
            data = torch.load(path, map_location=device, weights_only=True)
    except FileNotFoundError:
        raise DLEError(f"{path}: not found") from None
    except pickle.UnpicklingError as exc:
        found = _GLOBAL.search(str(exc))  # else: not a pickle at all
        if found:
            raise DLEError(f"{path}: {_unsafe(found.group(1))}") from None
        raise DLEError(f"{path}: not a readable checkpoint ({_why(path, exc)})") from None
    except Exception as exc:  # torch raises RuntimeError, EOFError, OSError, ...
        raise DLEError(f"{path}: not a readable checkpoint ({_why(path, exc)})") from None
    missing = [k for k in keys if not isinstance(data, dict) or k not in data]
    if missing:
        raise DLEError(f"{path}: not a dle-sumo checkpoint (missing {', '.join(missing)})")
    return data


def _unsafe(global_name: str) -> str:
    """Why a file naming ``global_name`` is refused: a numpy object (an older dle-sumo's
    checkpoint) or anything else a pickle can name (a command, a class)."""
    name = _python3_name(global_name)
    if name.split(".")[0] == "numpy":
        return (
            "written by an older dle-sumo (it holds pickled numpy objects), which cannot be "
            "loaded safely; retrain the run with this version"
        )
    return (
        f"refused: it holds a pickled {name}, which loading would run as code "
        "(dle-sumo loads only tensors and plain data)"
    )


def _python3_name(name: str) -> str:
    """What unpickling would import for a global named ``name`` (protocol 2 writes some
    by their Python 2 names: ``subprocess.call`` as ``commands.call``)."""
    module, _, attr = name.rpartition(".")
    module = _compat_pickle.IMPORT_MAPPING.get(module, module)
    module, attr = _compat_pickle.NAME_MAPPING.get((module, attr), (module, attr))
    return f"{module}.{attr}"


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
    detail = _DETAIL.search(str(exc))
    if detail:
        return f"{type(exc).__name__}: {detail.group(1).strip()}"
    return f"{type(exc).__name__}: {first_line(exc)}"


def first_line(exc: BaseException) -> str:
    """An exception's message up to its first sentence or line (torch's run long)."""
    return str(exc).strip().split("\n")[0].split(". ")[0]


def _tensors(tree: Any, prefix: str = "") -> Iterator[tuple[str, torch.Tensor]]:
    """Every tensor of nested dicts and lists, with its dotted name."""
    if torch.is_tensor(tree):
        yield prefix, tree
    elif isinstance(tree, dict):
        for key, value in tree.items():
            yield from _tensors(value, f"{prefix}.{key}" if prefix else str(key))
    elif isinstance(tree, list | tuple):
        for i, value in enumerate(tree):
            yield from _tensors(value, f"{prefix}.{i}" if prefix else str(i))


def check_finite(tree: Any, path: Path, what: str) -> None:
    """Refuses NaN or inf in any floating tensor (a diverged run, a damaged or edited
    file): a NaN policy acts arbitrarily and would be tested as if it had learned."""
    for name, tensor in _tensors(tree):
        if tensor.is_floating_point() and not bool(torch.isfinite(tensor).all()):
            raise DLEError(
                f"{path}: {what} {name} holds non-finite values (NaN or inf): the run "
                "diverged or the file was damaged"
            )


def restore(path: Path, what: str, apply: Callable[[Any], None], state: Any) -> None:
    """``apply(state)`` (a ``load_state_dict``); state of another shape, size or agent is
    one line naming the file, not torch's paragraph."""
    try:
        apply(state)
    except DLEError as exc:
        raise DLEError(f"{path}: {what}: {exc}") from None
    except (KeyError, TypeError, ValueError, RuntimeError, IndexError, AttributeError) as exc:
        lines = [line.strip() for line in str(exc).splitlines() if line.strip()]
        why = f"missing {exc}" if isinstance(exc, KeyError) else " ".join(lines[:2])[:300]
        raise DLEError(f"{path}: {what} does not fit this agent ({why})") from None
