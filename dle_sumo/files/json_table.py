"""Reading a JSON file this package wrote that must hold one table (a JSON object)."""

from __future__ import annotations

import json
from pathlib import Path

from dle_sumo.errors import DLEError


def read_table(path: Path, what: str) -> dict:
    """The file's table; a file that cannot be read, is no JSON or holds no table is
    refused in one line naming the file and ``what`` it should have held."""
    try:
        data = json.loads(Path(path).read_text())
    except (OSError, ValueError) as exc:
        raise DLEError(f"{path}: cannot read {what} ({exc})") from None
    if not isinstance(data, dict):
        raise DLEError(f"{path}: expected {what} as a table, got a {type(data).__name__}")
    return data
