"""SUMO FCD files (``sumo --fcd-output``) as a source for the regional data container.

Trajectories logged anywhere (another tool, a real fleet mapped onto the net) fill the
container through the same aggregator as this tool's own runs: each ``<timestep>`` becomes
one snapshot, standing for the time until the next one.
"""

from __future__ import annotations

import gzip
import hashlib
import math
import xml.etree.ElementTree as ET
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from dle_sumo.errors import DLEError
from dle_sumo.local.aggregate import Aggregator, Snapshot, first_bad_value

FIELDS = ("id", "lane", "pos", "speed", "angle")


def sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def _open(path: Path):
    return gzip.open(path, "rb") if path.suffix == ".gz" else open(path, "rb")


def _timesteps(path: Path) -> Iterator[tuple[float, list[tuple]]]:
    """(time, [(id, lane, pos, speed, angle), ...]) per timestep, streaming."""
    try:
        with _open(path) as fh:
            for _event, elem in ET.iterparse(fh, events=("end",)):
                if elem.tag != "timestep":
                    continue
                rows: list[tuple] = []
                for v in elem.iter("vehicle"):
                    values = [v.get(name) for name in FIELDS]
                    if None in values:
                        missing = FIELDS[values.index(None)]
                        raise DLEError(
                            f"{path}: vehicle '{values[0]}' at time {elem.get('time')} lacks "
                            f"attribute '{missing}' (write FCD with lane, pos, speed, angle)"
                        )
                    rows.append(tuple(values))
                yield _time(elem, path), rows
                elem.clear()
    except ET.ParseError as exc:
        raise DLEError(f"{path}: malformed FCD XML ({exc})") from None
    except (OSError, EOFError) as exc:
        raise DLEError(f"{path}: cannot read FCD file ({exc})") from None


def _snapshot(dt: float, rows: list[tuple], path: Path, time: float) -> Snapshot:
    try:
        pos = np.array([float(r[2]) for r in rows])
        speed = np.array([float(r[3]) for r in rows])
        angle = np.array([float(r[4]) for r in rows])
    except ValueError as exc:
        raise DLEError(f"{path}: non-numeric vehicle attribute at time {time} ({exc})") from None
    bad = first_bad_value(pos, speed, angle)
    if bad:
        name, i, rule = bad
        raise DLEError(
            f"{path}: vehicle '{rows[i][0]}' at time {time}: attribute '{name}' must be "
            f"{rule}, got {rows[i][FIELDS.index(name)]!r}"
        )
    return Snapshot(
        dt=dt, ids=[r[0] for r in rows], lanes=[r[1] for r in rows], pos=pos, speed=speed,
        angle=angle,
    )  # fmt: skip


def _time(elem, path: Path) -> float:
    """A <timestep>'s time: present and finite (NaN would pass every ordering check)."""
    text = elem.get("time")
    if text is None:
        raise DLEError(f"{path}: a <timestep> lacks its 'time'")
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not math.isfinite(value):
        raise DLEError(f"{path}: <timestep time={text!r}>: 'time' must be a finite number")
    return value


def check_fcd_files(paths: list[Path]) -> list[Path]:
    """The FCD files, each an existing file, none given twice (under any name: a symlink
    or a hard link to it, so compared by device and inode), since a file given twice
    would count each of its vehicles twice."""
    seen: dict[tuple[int, int], Path] = {}
    for path in map(Path, paths):
        if path.is_dir():
            raise DLEError(f"{path}: is a directory, not an FCD file")
        if not path.is_file():
            raise DLEError(f"{path}: FCD file does not exist")
        st = path.stat()  # follows symlinks: the file itself
        key = (st.st_dev, st.st_ino)
        if key in seen:
            raise DLEError(
                f"{path}: the same FCD file as {seen[key]} (given twice, its vehicles "
                f"would count twice)"
            )
        seen[key] = path
    return list(seen.values())


def aggregate_fcd(aggregator: Aggregator, paths: list[Path], begin: float = 0.0) -> dict:
    """Feeds FCD files (each one run) into the aggregator; returns what goes into meta."""
    if not math.isfinite(begin) or begin < 0:
        raise DLEError(f"--begin must be finite and >= 0, got {begin!r}")
    files = []
    for path in check_fcd_files(paths):
        aggregator.new_run()
        previous: tuple[float, list] | None = None
        dt = None
        steps = 0
        for time, rows in _timesteps(path):
            if previous is not None:
                dt = time - previous[0]
                if dt <= 0:
                    raise DLEError(f"{path}: timestep {time} does not follow {previous[0]}")
                if previous[0] >= begin:
                    aggregator.add(_snapshot(dt, previous[1], path, previous[0]))
            previous = (time, rows)
            steps += 1
        if previous is None:
            raise DLEError(f"{path}: no <timestep> elements: not an FCD file")
        if previous[0] >= begin:
            aggregator.add(_snapshot(dt or 1.0, previous[1], path, previous[0]))
        files.append({"file": path.name, "sha256": sha256(path), "timesteps": steps})
    return {"fcd_files": files, "begin": begin}
