"""SUMO's command-line tools as shipped in the eclipse-sumo wheel."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

from dle_sumo.errors import DLEError


def sumo_home() -> Path:
    try:
        import sumo

        return Path(sumo.SUMO_HOME)
    except ImportError:
        home = os.environ.get("SUMO_HOME")
        if home:
            return Path(home)
    raise DLEError("SUMO not found: install eclipse-sumo (pip) or set SUMO_HOME")


def sumo_binary(name: str) -> str:
    """Full path of a SUMO tool (netconvert, sumo) from the wheel, else from PATH."""
    candidate = sumo_home() / "bin" / name
    if candidate.is_file():
        return str(candidate)
    found = shutil.which(name)
    if found:
        return found
    raise DLEError(f"SUMO tool '{name}' not found under {sumo_home() / 'bin'} or on PATH")


def sumo_error(text: str) -> str:
    """The first error a SUMO tool wrote, on one line: its "Error: ..." line and the
    indented lines continuing it (the "Quitting (on error)." after it says nothing)."""
    lines = text.splitlines()
    start = next((i for i, line in enumerate(lines) if line.startswith("Error:")), None)
    if start is None:
        return ""
    rest = [line for line in lines[start + 1 :] if line.strip()]
    more = next((i for i, line in enumerate(rest) if not line[0].isspace()), len(rest))
    return " ".join(line.strip() for line in [lines[start], *rest[:more]])
