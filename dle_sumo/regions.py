"""A driving region: one folder with a net, a route file and a manifest.

A region is found by name under ``networks/`` (or by its folder path). Nothing in the
code names a region: everything region-specific lives in the folder.
"""

from __future__ import annotations

import hashlib
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from dle_sumo.errors import DLEError

MANIFEST = "region.toml"
_XML_COMMENT = re.compile(rb"<!--.*?-->", re.DOTALL)
NETWORKS_DIR = Path(__file__).resolve().parent.parent / "networks"


@dataclass(frozen=True)
class EgoSpec:
    """Where and how the ego enters: sampled uniformly from these windows at each reset."""

    route: tuple[str, ...]
    depart_pos: tuple[float, float] = (10.0, 60.0)
    depart_lanes: tuple[int, ...] = (0, 1)
    depart_speed: tuple[float, float] = (10.0, 14.0)
    vtype: str = "ego"
    conflict_zone: tuple[float, float] = (0.0, 0.0)


@dataclass(frozen=True)
class Region:
    id: str
    name: str
    folder: Path
    pair: str
    global_position: tuple[float, float]
    net_file: Path
    route_file: Path
    speed_limit: float
    horizon: int
    decision_period: float
    step_length: float
    warmup: float
    ego: EgoSpec
    netconvert: str = ""
    sumo_options: tuple[str, ...] = field(default_factory=tuple)

    @property
    def local_data_file(self) -> Path:
        return self.folder / "local_data.npz"

    def net_checksum(self) -> str:
        """sha256 of the net without its XML comments: netconvert stamps the build time into
        a comment, and a rebuild that changes nothing else must not make data stale."""
        return hashlib.sha256(_XML_COMMENT.sub(b"", self.net_file.read_bytes())).hexdigest()

    def route_checksum(self) -> str:
        return hashlib.sha256(self.route_file.read_bytes()).hexdigest()


def _get(data: dict, key: str, kind, path: Path, default=None):
    """One manifest field, checked for type, with a message naming file and field."""
    if key not in data:
        if default is not None:
            return default
        raise DLEError(f"{path}: missing field '{key}'")
    value = data[key]
    kinds = kind if isinstance(kind, tuple) else (kind,)
    if float in kinds and isinstance(value, int) and not isinstance(value, bool):
        value = float(value)
    if not isinstance(value, kinds) or isinstance(value, bool) and bool not in kinds:
        names = "/".join(k.__name__ for k in kinds)
        raise DLEError(f"{path}: field '{key}' must be {names}, got {value!r}")
    return value


def _pair_of_floats(data: dict, key: str, path: Path, default) -> tuple[float, float]:
    if key not in data and default is None:
        raise DLEError(f"{path}: missing field '{key}'")
    value = data.get(key, default)
    ok = isinstance(value, list | tuple) and len(value) == 2
    ok = ok and all(isinstance(v, int | float) and not isinstance(v, bool) for v in value)
    if not ok:
        raise DLEError(f"{path}: field '{key}' must be a list of two numbers, got {value!r}")
    return float(value[0]), float(value[1])


def load_region(name_or_path: str | Path) -> Region:
    """Reads and checks a region's manifest; the files it names must exist."""
    folder = resolve_folder(name_or_path)
    path = folder / MANIFEST
    try:
        data = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise DLEError(f"{path}: manifest not found") from None
    except tomllib.TOMLDecodeError as exc:
        raise DLEError(f"{path}: malformed manifest ({exc})") from None
    ego = _get(data, "ego", dict, path)
    route = _get(ego, "route", list, path)
    if not route or not all(isinstance(e, str) for e in route):
        raise DLEError(f"{path}: field 'ego.route' must be a non-empty list of edge ids")
    lanes = ego.get("depart_lanes", [0, 1])
    if not isinstance(lanes, list) or not all(isinstance(i, int) for i in lanes) or not lanes:
        raise DLEError(f"{path}: field 'ego.depart_lanes' must be a list of lane indices")
    region = Region(
        id=_get(data, "id", str, path),
        name=_get(data, "name", str, path),
        folder=folder,
        pair=_get(data, "pair", str, path),
        global_position=_pair_of_floats(data, "global_position", path, None),
        net_file=folder / _get(data, "net", str, path, "net.net.xml"),
        route_file=folder / _get(data, "routes", str, path, "routes.rou.xml"),
        speed_limit=_get(data, "speed_limit", float, path),
        horizon=_get(data, "horizon", int, path),
        decision_period=_get(data, "decision_period", float, path, 1.0),
        step_length=_get(data, "step_length", float, path, 0.1),
        warmup=_get(data, "warmup", float, path, 60.0),
        ego=EgoSpec(
            route=tuple(route),
            depart_pos=_pair_of_floats(ego, "depart_pos", path, [10.0, 60.0]),
            depart_lanes=tuple(lanes),
            depart_speed=_pair_of_floats(ego, "depart_speed", path, [10.0, 14.0]),
            vtype=_get(ego, "vtype", str, path, "ego"),
            conflict_zone=_pair_of_floats(ego, "conflict_zone", path, [0.0, 0.0]),
        ),
        netconvert=_get(data, "netconvert", str, path, ""),
        sumo_options=tuple(_get(data, "sumo_options", list, path, [])),
    )
    for kind, file in (("net", region.net_file), ("routes", region.route_file)):
        if not file.is_file():
            raise DLEError(f"{path}: {kind} file {file} does not exist")
    if region.horizon <= 0 or region.decision_period <= 0 or region.step_length <= 0:
        raise DLEError(f"{path}: horizon, decision_period and step_length must be positive")
    steps = region.decision_period / region.step_length
    if abs(steps - round(steps)) > 1e-6:
        raise DLEError(f"{path}: decision_period must be a multiple of step_length")
    return region


def resolve_folder(name_or_path: str | Path) -> Path:
    """A shipped region's name, or any folder holding a region manifest."""
    candidate = Path(name_or_path)
    shipped = NETWORKS_DIR / str(name_or_path)
    if (candidate / MANIFEST).is_file():
        return candidate.resolve()
    if shipped.is_dir():  # a shipped name wins over a stray folder of that name
        return shipped
    if candidate.is_dir():
        return candidate.resolve()
    known = ", ".join(r.name for r in shipped_region_folders()) or "none"
    raise DLEError(f"unknown region '{name_or_path}' (shipped regions: {known})")


def shipped_region_folders() -> list[Path]:
    if not NETWORKS_DIR.is_dir():
        return []
    return sorted(p.parent for p in NETWORKS_DIR.glob(f"*/{MANIFEST}"))


def shipped_regions() -> list[Region]:
    regions = [load_region(folder) for folder in shipped_region_folders()]
    seen: dict[str, Path] = {}
    for r in regions:
        if r.id in seen:
            raise DLEError(f"region id '{r.id}' is used by both {seen[r.id]} and {r.folder}")
        seen[r.id] = r.folder
    return regions


def shipped_pairs() -> list[str]:
    """The pairs (``pair`` field) of the shipped regions, sorted."""
    return sorted({r.pair for r in shipped_regions()})


def regions_of_pair(pair: str) -> list[Region]:
    """The shipped regions of one pair (merge, tjunction), ordered by id."""
    found = [r for r in shipped_regions() if r.pair == pair]
    if not found:
        raise DLEError(f"unknown pair '{pair}' (known: {', '.join(shipped_pairs())})")
    return sorted(found, key=lambda r: r.id)
