"""A driving region: one folder with a net, a route file and a manifest.

A region is found by name under ``networks/`` (or by its folder path). Nothing in the
code names a region: everything region-specific lives in the folder.
"""

from __future__ import annotations

import hashlib
import re
import tomllib
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

from dle_sumo.errors import DLEError, number

MANIFEST = "region.toml"
_XML_COMMENT = re.compile(rb"<!--.*?-->", re.DOTALL)
NETWORKS_DIR = Path(__file__).resolve().parents[2] / "networks"


@dataclass(frozen=True)
class EgoSpec:
    """Where and how the ego enters: sampled uniformly from these windows at each reset.

    ``route`` is either given edge by edge or empty, with ``origin`` and ``destination``
    edges the env routes between (shortest by length, sumolib) when it loads the net."""

    route: tuple[str, ...]
    depart_pos: tuple[float, float] = (10.0, 60.0)
    depart_lanes: tuple[int, ...] = (0, 1)
    depart_speed: tuple[float, float] = (10.0, 14.0)
    vtype: str = "ego"
    conflict_zone: tuple[float, float] = (0.0, 0.0)
    origin: str = ""
    destination: str = ""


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
    begin: float = 0.0  # s: SUMO's start time; warm-up counts from it
    study: bool = True  # one of the paper study's pairs (shipped_pairs)

    @property
    def local_data_file(self) -> Path:
        return self.folder / "local_data.npz"

    @property
    def cli_name(self) -> str:
        """How a command names this region: its id if it is shipped, else its folder."""
        return self.id if self.folder == NETWORKS_DIR / self.id else str(self.folder)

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


# What the simulation can mean: beyond these a run is NaN, divides by zero or hangs.
MAX_SPEED_LIMIT = 100.0  # m/s (360 km/h)
MIN_STEP_LENGTH, MAX_STEP_LENGTH = 0.001, 10.0  # s per SUMO step (SUMO's resolution is 1 ms)
MAX_DECISION_PERIOD = 60.0  # s per decision
MAX_WARMUP = 3600.0  # s simulated before each episode (1e9 hangs the first reset)
MAX_BEGIN = 7 * 86400.0  # s: a week of recorded demand
MAX_HORIZON = 100_000  # decisions per episode
DEPART_SPEED_FACTOR = 1.5  # the ego may enter at up to this times the speed limit
_PLAIN_NAME = re.compile(r"[A-Za-z0-9_.-]+")


def _plain_name(data: dict, key: str, path: Path) -> str:
    """``id`` and ``pair`` name folders (warm states, study results): a plain name, so a
    copied region folder cannot make anything write outside them."""
    value = _get(data, key, str, path)
    if not _PLAIN_NAME.fullmatch(value) or value in (".", "..") or value.startswith("-"):
        raise DLEError(
            f"{path}: field '{key}' must be a plain name (letters, digits, _ - ., not '.' or "
            f"'..', not starting with '-'), got {value!r}"
        )
    return value


def _inside(folder: Path, key: str, name: str, path: Path) -> Path:
    """A file the manifest names, which must lie in the region folder."""
    file = (folder / name).resolve()
    if Path(name).is_absolute() or not file.is_relative_to(folder.resolve()):
        raise DLEError(f"{path}: field '{key}' = {name!r} must name a file inside {folder}")
    return folder / name


def _window(path: Path, key: str, pair: tuple[float, float], lo=None, hi=None):
    """A [low, high] window of finite numbers within [lo, hi], low <= high."""
    for value in pair:
        number(f"{path}: field '{key}' = {list(pair)}: each value", value, lo, hi)
    if pair[0] > pair[1]:
        raise DLEError(f"{path}: field '{key}' = {list(pair)} must be ordered low <= high")
    return pair


def _lanes(ego: dict, path: Path) -> tuple[int, ...]:
    lanes = ego.get("depart_lanes", [0, 1])
    ok = isinstance(lanes, list) and bool(lanes)
    ok = ok and all(isinstance(i, int) and not isinstance(i, bool) and i >= 0 for i in lanes)
    if not ok or len(set(lanes)) != len(lanes):
        raise DLEError(
            f"{path}: field 'ego.depart_lanes' must be a non-empty list of distinct lane "
            f"indices >= 0, got {lanes!r}"
        )
    return tuple(lanes)


# The SUMO options a region may set: behaviour settings that name no file. Everything else
# is refused, since SUMO has hundreds of options, aliases and short forms, and some read
# further options or files (-c, -a) or write files anywhere (--summary, --tripinfo, ...):
# a list of the allowed ones, not of the bad ones.
ALLOWED_SUMO_OPTIONS = (
    "time-to-teleport", "time-to-teleport.*", "time-to-impatience", "collision.*",
    "lateral-resolution", "lanechange.*", "default.*", "step-method.ballistic",
    "ignore-junction-blocker", "max-depart-delay", "eager-insert", "random-depart-offset",
    "scale", "extrapolate-departpos", "ignore-route-errors",
)  # fmt: skip
# an entry "name.*" allows every sub-option "name.x"; any other entry, that option alone
_ALLOWED_OPTION = re.compile(
    "^--("
    + "|".join(
        re.escape(o[:-2]) + r"\.[\w.-]+" if o.endswith(".*") else re.escape(o)
        for o in ALLOWED_SUMO_OPTIONS
    )
    + ")$"
)
_NUMBER = re.compile(r"^-[\d.]")  # a negative number: a value, not an option


# the start time is the manifest's 'begin': given to SUMO here, warm-up would count from 0
_BEGIN_OPTION = re.compile(r"^--?(b|begin)$")


def _sumo_options(data: dict, path: Path) -> tuple[str, ...]:
    options = _get(data, "sumo_options", list, path, [])
    if not all(isinstance(o, str) for o in options):
        raise DLEError(f"{path}: field 'sumo_options' must be a list of strings, got {options!r}")
    for option in options:
        name = option.split("=", 1)[0]
        if not name.startswith("-") or _NUMBER.match(name):
            continue  # the value of the option before it
        if _BEGIN_OPTION.match(name):
            raise DLEError(
                f"{path}: field 'sumo_options' may not hold {name}: set the manifest's "
                f"'begin' field instead (the warm-up counts from it)"
            )
        if not _ALLOWED_OPTION.match(name):
            raise DLEError(
                f"{path}: field 'sumo_options' may not hold {name}: a region may set only "
                f"SUMO behaviour options that name no file (--{', --'.join(ALLOWED_SUMO_OPTIONS)})"
            )
    return tuple(options)


# Route-file content that would make SUMO write files (a device's output, e.g. the ssm
# device's device.ssm.file, or its default file in the working folder) or read another
# file: refused, as options that do so are.
_DEVICE_KEY = ("device.", "has.")


def _check_route_file(route_file: Path, path: Path) -> None:
    try:
        for _event, elem in ET.iterparse(route_file, events=("start",)):
            key = elem.get("key", "") if elem.tag == "param" else ""
            if elem.tag == "include" or key.startswith(_DEVICE_KEY):
                what = f"<param key='{key}'>" if key else f"<{elem.tag}>"
                raise DLEError(
                    f"{route_file}: {what} is not allowed in a region's route file (SUMO "
                    f"devices write files, includes read other files); referenced by {path}"
                )
    except ET.ParseError as exc:
        raise DLEError(f"{route_file}: malformed route file ({exc})") from None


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
    except (OSError, UnicodeDecodeError) as exc:
        raise DLEError(f"{path}: cannot read manifest ({exc})") from None
    ego = _get(data, "ego", dict, path)
    route = _route(ego, path)
    speed_limit = number(
        f"{path}: field 'speed_limit'", _get(data, "speed_limit", float, path),
        0.0, MAX_SPEED_LIMIT, lo_open=True,
    )  # fmt: skip
    region = Region(
        id=_plain_name(data, "id", path),
        name=_get(data, "name", str, path),
        folder=folder,
        pair=_plain_name(data, "pair", path),
        global_position=_window_free(path, "global_position", data),
        net_file=_inside(folder, "net", _get(data, "net", str, path, "net.net.xml"), path),
        route_file=_inside(
            folder, "routes", _get(data, "routes", str, path, "routes.rou.xml"), path
        ),
        speed_limit=speed_limit,
        horizon=_horizon(data, path),
        decision_period=_get(data, "decision_period", float, path, 1.0),
        step_length=_get(data, "step_length", float, path, 0.1),
        warmup=number(
            f"{path}: field 'warmup'", _get(data, "warmup", float, path, 60.0), 0.0, MAX_WARMUP
        ),
        ego=_ego(ego, route, speed_limit, path),
        netconvert=_get(data, "netconvert", str, path, ""),
        sumo_options=_sumo_options(data, path),
        begin=number(
            f"{path}: field 'begin'", _get(data, "begin", float, path, 0.0), 0.0, MAX_BEGIN
        ),
        study=_get(data, "study", bool, path, True),
    )
    for kind, file in (("net", region.net_file), ("routes", region.route_file)):
        if not file.is_file():
            raise DLEError(f"{path}: {kind} file {file} does not exist")
    _check_route_file(region.route_file, path)
    _check_timing(region, path)
    return region


def _route(ego: dict, path: Path) -> list[str]:
    """The ego's edges, or [] when it is to be routed from ego.origin to ego.destination."""
    ends = [k for k in ("origin", "destination") if k in ego]
    if "route" in ego and ends:
        raise DLEError(
            f"{path}: give either 'ego.route' or 'ego.origin' and 'ego.destination', not both"
        )
    if ends:
        if len(ends) == 1:
            other = "destination" if ends[0] == "origin" else "origin"
            raise DLEError(f"{path}: field 'ego.{ends[0]}' needs 'ego.{other}' too")
        for key in ends:
            value = ego[key]
            if not isinstance(value, str) or not value or value.startswith(":"):
                raise DLEError(
                    f"{path}: field 'ego.{key}' must be the id of a (non-internal) edge, "
                    f"got {value!r}"
                )
        return []
    if "route" not in ego:
        raise DLEError(f"{path}: missing field 'ego.route' (or 'ego.origin' and 'ego.destination')")
    route = _get(ego, "route", list, path)
    if not route or not all(isinstance(e, str) and e for e in route):
        raise DLEError(f"{path}: field 'ego.route' must be a non-empty list of edge ids")
    return route


def _ego(ego: dict, route: list[str], speed_limit: float, path: Path) -> EgoSpec:
    """The ego's windows: positions >= 0 (their ends checked against the net by the env),
    speeds up to DEPART_SPEED_FACTOR times the limit."""
    pos = _pair_of_floats(ego, "depart_pos", path, [10.0, 60.0])
    speed = _pair_of_floats(ego, "depart_speed", path, [10.0, 14.0])
    zone = _pair_of_floats(ego, "conflict_zone", path, [0.0, 0.0])
    return EgoSpec(
        route=tuple(route),
        depart_pos=_window(path, "ego.depart_pos", pos, 0.0),
        depart_lanes=_lanes(ego, path),
        depart_speed=_window(
            path, "ego.depart_speed", speed, 0.0, DEPART_SPEED_FACTOR * speed_limit
        ),
        vtype=_get(ego, "vtype", str, path, "ego"),
        conflict_zone=_window(path, "ego.conflict_zone", zone, 0.0),
        origin=ego.get("origin", ""),
        destination=ego.get("destination", ""),
    )


def _window_free(path: Path, key: str, data: dict) -> tuple[float, float]:
    """A pair of finite numbers (coordinates: any sign)."""
    pair = _pair_of_floats(data, key, path, None)
    for value in pair:
        number(f"{path}: field '{key}' = {list(pair)}: each value", value)
    return pair


def _horizon(data: dict, path: Path) -> int:
    value = _get(data, "horizon", int, path)
    return int(number(f"{path}: field 'horizon'", value, 1, MAX_HORIZON))


def _check_timing(region: Region, path: Path) -> None:
    """step_length and decision_period positive, finite, the period a whole number of steps."""
    number(f"{path}: field 'step_length'", region.step_length, MIN_STEP_LENGTH, MAX_STEP_LENGTH)
    number(
        f"{path}: field 'decision_period'", region.decision_period,
        0.0, MAX_DECISION_PERIOD, True,
    )  # fmt: skip
    steps = region.decision_period / region.step_length
    if round(steps) < 1 or abs(steps - round(steps)) > 1e-6:
        raise DLEError(
            f"{path}: field 'decision_period' = {region.decision_period} must be a whole "
            f"multiple (>= 1) of step_length = {region.step_length}"
        )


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
    check_unique_ids(regions)
    return regions


def check_unique_ids(regions: list[Region]) -> None:
    """Refuses two folders with one id: the later would silently shadow the earlier (the
    env keys regions, warm states and containers by id)."""
    seen: dict[str, Path] = {}
    for r in regions:
        if r.id in seen and seen[r.id] != r.folder:
            raise DLEError(f"region id '{r.id}' is used by both {seen[r.id]} and {r.folder}")
        seen.setdefault(r.id, r.folder)


def distinct_regions(names: list[str], what: str = "--regions") -> list[Region]:
    """Loads named regions, refusing one folder named twice (as 'merge_1' and its path) or
    two folders sharing an id: a GM would count one task twice, the env keep one of them."""
    regions = [load_region(name) for name in names]
    seen: dict[Path, str] = {}
    for name, r in zip(names, regions, strict=True):
        if r.folder in seen:
            raise DLEError(
                f"{what}: '{seen[r.folder]}' and '{name}' are the same region {r.folder}"
            )
        seen[r.folder] = name
    check_unique_ids(regions)
    return regions


def shipped_pairs() -> list[str]:
    """The pairs (``pair`` field) of the shipped regions in the study, sorted: an example
    region (``study = false``) is left out of ``reproduce`` and ``check-regions --pair all``."""
    return sorted({r.pair for r in shipped_regions() if r.study})


def regions_of_pair(pair: str) -> list[Region]:
    """The shipped regions of one pair (merge, tjunction), ordered by id."""
    shipped = shipped_regions()
    found = [r for r in shipped if r.pair == pair]
    if not found:
        known = ", ".join(sorted({r.pair for r in shipped}))
        raise DLEError(f"unknown pair '{pair}' (known: {known})")
    return sorted(found, key=lambda r: r.id)
