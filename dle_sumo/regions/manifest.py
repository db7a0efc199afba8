"""A driving region: one folder with a net, a route file and a manifest.

A region is found by name under ``networks/`` (or by its folder path). Nothing in the
code names a region: everything region-specific lives in the folder.
"""

from __future__ import annotations

import difflib
import hashlib
import re
import tomllib
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

from dle_sumo.errors import DLEError, number
from dle_sumo.files.paths import has_control, leaves, sealed, sumo_expands
from dle_sumo.regions.behaviours import BEHAVIOURS, Behaviour, parse_behaviours
from dle_sumo.regions.routes import CAR_FOLLOW_MODELS, check_route_file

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
    # the pair's regions differ in what the ego's observation does not show (only local
    # data or in-episode history tell them apart): the study brackets its context methods
    # with an oracle told the region and an LM with memory (issue 24)
    hidden_context: bool = False
    # driver behaviours SUMO's models lack, applied through TraCI ([[behaviour]] tables;
    # dle_sumo/regions/behaviours.py)
    behaviours: tuple[Behaviour, ...] = ()
    # the two scripted rules (by letter) its check compares and its D is read against
    rules: tuple[str, str] = ("A", "B")

    @property
    def local_data_file(self) -> Path:
        return self.folder / "local_data.npz"

    @property
    def latent(self) -> dict[str, float]:
        """Each behaviour kind (``BEHAVIOURS``, in order) -> the probability the region
        declares for it (the largest of its tables of that kind), 0 where it declares
        none: the region's true parameter, which an oracle is told (``info["latent"]``)."""
        return {
            kind: max((b.prob for b in self.behaviours if b.kind == kind), default=0.0)
            for kind in BEHAVIOURS
        }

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
    if isinstance(value, str):
        _printable(value, f"field '{key}'", path)
    return value


def _printable(text: str, what: str, path: Path) -> None:
    """Refuses control characters: a terminal escape in a name rewrites the screen it is
    printed on, a NUL or newline cuts the one-line messages that quote it."""
    if has_control(text):
        raise DLEError(f"{path}: {what} holds control characters, got {text!r}")


# The manifest's fields ([ego] their own table); any other key is a typo that would
# silently leave the default in place (warm_up for warmup).
FIELDS = (
    "id", "name", "pair", "global_position", "net", "routes", "speed_limit", "horizon",
    "decision_period", "step_length", "warmup", "netconvert", "sumo_options", "begin",
    "study", "hidden_context", "behaviour", "rules", "ego",
)  # fmt: skip
EGO_FIELDS = (
    "route", "origin", "destination", "depart_pos", "depart_lanes", "depart_speed", "vtype",
    "conflict_zone",
)  # fmt: skip


def _known_keys(data: dict, known: tuple[str, ...], path: Path, table: str = "") -> None:
    """Refuses keys the manifest does not have, each with its close match if there is one."""
    unknown = [key for key in data if key not in known]
    if not unknown:
        return
    named = []
    for key in unknown:
        close = difflib.get_close_matches(key, known, n=1)
        named.append(repr(table + key) + (f" (did you mean '{table}{close[0]}'?)" if close else ""))
    where = f"in [{table[:-1]}]" if table else "at the top"
    raise DLEError(
        f"{path}: unknown field{'s' if len(unknown) > 1 else ''} {', '.join(named)} {where} "
        f"(known: {', '.join(known)})"
    )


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
MAX_STEPS_PER_DECISION = 1_000  # decision_period / step_length (shipped: 10): one that finishes
MAX_WARMUP = 3600.0  # s simulated before each episode (1e9 hangs the first reset)
MAX_BEGIN = 7 * 86400.0  # s: a week of recorded demand
MAX_HORIZON = 100_000  # decisions per episode
DEPART_SPEED_FACTOR = 1.5  # the ego may enter at up to this times the speed limit
MAX_COORDINATE = 1e7  # |global_position| (a GM's routing key): beyond it no place on Earth
_PLAIN_NAME = re.compile(r"[A-Za-z0-9_.-]+")
MAX_NAME_LENGTH = 64  # id and pair name folders and files: a file name has 255 bytes at most


def _plain_name(data: dict, key: str, path: Path) -> str:
    """``id`` and ``pair`` name folders (warm states, study results): a plain name, so a
    copied region folder cannot make anything write outside them."""
    value = _get(data, key, str, path)
    plain = _PLAIN_NAME.fullmatch(value) and len(value) <= MAX_NAME_LENGTH
    if not plain or value in (".", "..") or value.startswith("-"):
        raise DLEError(
            f"{path}: field '{key}' must be a plain name (letters, digits, _ - ., at most "
            f"{MAX_NAME_LENGTH} characters, not '.' or '..', not starting with '-'), got "
            f"{value[:MAX_NAME_LENGTH]!r}{'...' if len(value) > MAX_NAME_LENGTH else ''}"
        )
    return value


def _inside(folder: Path, key: str, name: str, path: Path) -> Path:
    """A file the manifest names, which must lie in the region folder, symlinks followed.
    SUMO reads the name as a comma-separated list and expands ${VAR} and ~ in it: none
    of these may occur."""
    if Path(name).is_absolute() or leaves(folder / name, folder):
        raise DLEError(f"{path}: field '{key}' = {name!r} must name a file inside {folder}")
    if sumo_expands(name) or "," in name:
        raise DLEError(
            f"{path}: field '{key}' = {name!r} may not hold '$', '~' or ',' (SUMO expands "
            f"${{VAR}} and ~ and splits lists at commas, which could lead outside {folder})"
        )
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


# The SUMO options a region may set: behaviour settings that name no file, each with the
# values it takes. Everything else is refused, since SUMO has hundreds of options, aliases
# and short forms, and some read further options or files (-c, -a) or write files anywhere
# (--summary, --tripinfo, ...): a list of the allowed ones, not of the bad ones. A value
# rule is a (low, high) range of finite numbers, a set of words (_BOOL: the value may be
# left out), or _WordsOr: SUMO's documented words or a number in range (what `sumo --help`
# and SUMO's route schema give; SUMO reads other words as 0 or only warns).
_BOOL = frozenset({"true", "false"})
DAY = 86_400.0  # s
_WAIT = (-1.0, DAY)  # s a vehicle waits before SUMO acts; -1 turns the rule off


@dataclass(frozen=True)
class _WordsOr:
    """One of ``words``, else a number in [low, high] (``lo_open``: > low; ``integer``)."""

    words: frozenset[str]
    low: float = 0.0
    high: float = 0.0
    lo_open: bool = False
    integer: bool = False


MAX_LANE_INDEX = 15  # a depart lane SUMO can find on a road of at most 16 lanes
MAX_DECEL = 100.0  # m/s^2, about 10 g: an emergency braking no car exceeds
_CF_OPTION = _WordsOr(CAR_FOLLOW_MODELS - {"CC"})  # CC needs lanesCount, an option has none
_DEPART_SPEED = _WordsOr(
    frozenset({"random", "max", "desired", "speedLimit", "last", "avg"}), 0.0, MAX_SPEED_LIMIT
)
_DEPART_LANE = _WordsOr(
    frozenset({"random", "free", "allowed", "best", "best_prob", "first"}),
    0, MAX_LANE_INDEX, integer=True,
)  # fmt: skip
_EMERGENCY_DECEL = _WordsOr(frozenset({"decel", "default"}), 0.0, MAX_DECEL, lo_open=True)
ALLOWED_SUMO_OPTIONS: dict[str, tuple[float, float] | frozenset[str] | _WordsOr] = {
    "time-to-teleport": _WAIT, "time-to-teleport.highways": (0.0, DAY),
    "time-to-teleport.highways.min-speed": (0.0, MAX_SPEED_LIMIT),
    "time-to-teleport.disconnected": _WAIT, "time-to-teleport.remove": _BOOL,
    "time-to-teleport.remove-constraint": _BOOL, "time-to-teleport.ride": _WAIT,
    "time-to-teleport.bidi": _WAIT, "time-to-teleport.railsignal-deadlock": _WAIT,
    "time-to-impatience": _WAIT, "collision.action": frozenset({"warn", "teleport", "remove"}),
    "collision.stoptime": (0.0, DAY), "collision.check-junctions": _BOOL,
    "collision.check-junctions.mingap": (-10.0, 10.0), "collision.mingap-factor": (-1.0, 1.0),
    "lateral-resolution": (-1.0, 10.0),  # m; -1: no sublane model
    "lanechange.duration": (0.0, 60.0), "lanechange.overtake-right": _BOOL,
    "default.action-step-length": (MIN_STEP_LENGTH, MAX_DECISION_PERIOD),
    "default.speeddev": (-1.0, 1.0), "default.departspeed": _DEPART_SPEED,
    "default.departlane": _DEPART_LANE, "default.carfollowmodel": _CF_OPTION,
    "default.emergencydecel": _EMERGENCY_DECEL,
    "step-method.ballistic": _BOOL, "ignore-junction-blocker": _WAIT, "max-depart-delay": _WAIT,
    "eager-insert": _BOOL, "random-depart-offset": (0.0, DAY), "scale": (0.0, 100.0),
    "extrapolate-departpos": _BOOL, "ignore-route-errors": _BOOL,
}  # fmt: skip
_WHY_NOT = {("collision.action", "none"): "the env needs SUMO to report collisions"}
_NUMBER = re.compile(r"^-[\d.]")  # a negative number: a value, not an option


# the start time is the manifest's 'begin': given to SUMO here, warm-up would count from 0
_BEGIN_OPTION = re.compile(r"^--?(b|begin)$")


def _sumo_options(data: dict, path: Path) -> tuple[str, ...]:
    options = _get(data, "sumo_options", list, path, [])
    if not all(isinstance(o, str) for o in options):
        raise DLEError(f"{path}: field 'sumo_options' must be a list of strings, got {options!r}")
    for name, value in sumo_option_pairs(options, path):
        _check_sumo_option(name, value, path)
    return tuple(options)


def sumo_option_pairs(options: Sequence[str], path: Path) -> list[tuple[str, str | None]]:
    """(option, its value or None) for each option of a sumo_options list, as SUMO pairs
    them: ``--name=value`` or ``--name`` then the next item unless that is an option."""
    pairs: list[tuple[str, str | None]] = []
    for item in options:
        _printable(item, "field 'sumo_options'", path)
        if sumo_expands(item):
            raise DLEError(
                f"{path}: field 'sumo_options' item {item!r} may not hold '$' or '~' (SUMO "
                f"expands ${{VAR}} and ~ in option values)"
            )
        if item.startswith("-") and not _NUMBER.match(item):
            name, eq, value = item.partition("=")
            pairs.append((name, value if eq else None))
        elif pairs and pairs[-1][1] is None:
            pairs[-1] = (pairs[-1][0], item)
        else:
            raise DLEError(
                f"{path}: field 'sumo_options' item {item!r} follows no option that takes it "
                f"(a lone word is a configuration file to SUMO)"
            )
    return pairs


def _check_sumo_option(name: str, value: str | None, path: Path) -> None:
    """One option: allowed (ALLOWED_SUMO_OPTIONS), its value of the kind and range it takes."""
    if _BEGIN_OPTION.match(name):
        raise DLEError(
            f"{path}: field 'sumo_options' may not hold {name}: set the manifest's "
            f"'begin' field instead (the warm-up counts from it)"
        )
    option = name[2:] if name.startswith("--") else ""
    if option not in ALLOWED_SUMO_OPTIONS:
        close = difflib.get_close_matches(option, ALLOWED_SUMO_OPTIONS, n=1)
        raise DLEError(
            f"{path}: field 'sumo_options' may not hold {name}"
            + (f" (did you mean --{close[0]}?)" if close else "")
            + ": a region may set only SUMO behaviour options that name no file (--"
            + ", --".join(ALLOWED_SUMO_OPTIONS) + ")"
        )  # fmt: skip
    rule = ALLOWED_SUMO_OPTIONS[option]
    where = f"{path}: field 'sumo_options' {name}"
    if value is None and rule is not _BOOL:
        raise DLEError(f"{where} needs a value")
    if value is not None:
        _check_option_value(option, rule, value, where)


def _check_option_value(
    option: str, rule: tuple[float, float] | frozenset[str] | _WordsOr, value: str, where: str
) -> None:
    """The value against its rule: a word of the set, or a number in range."""
    word = value.lower() if rule is _BOOL else value
    if isinstance(rule, frozenset) and word not in rule:
        why = f" ({_WHY_NOT[option, word]})" if (option, word) in _WHY_NOT else ""
        raise DLEError(f"{where} must be one of {', '.join(sorted(rule))}{why}, got {value!r}")
    if isinstance(rule, _WordsOr) and value in rule.words:
        return
    if isinstance(rule, _WordsOr) and rule.low == rule.high:  # words only
        raise DLEError(f"{where} must be one of {', '.join(sorted(rule.words))}, got {value!r}")
    if isinstance(rule, tuple | _WordsOr):
        low, high, lo_open = (*rule, False) if isinstance(rule, tuple) else (
            rule.low, rule.high, rule.lo_open,
        )  # fmt: skip
        words = f"one of {', '.join(sorted(rule.words))} or " if isinstance(rule, _WordsOr) else ""
        integer = isinstance(rule, _WordsOr) and rule.integer
        try:
            given = int(value) if integer else float(value)
        except ValueError:
            kind = "a whole number" if integer else "a number"
            raise DLEError(f"{where} must be {words}{kind}, got {value!r}") from None
        number(where, given, low, high, lo_open)


def _sublane(options: tuple[str, ...], path: Path) -> bool:
    """Whether the options turn SUMO's sublane model on (--lateral-resolution > 0)."""
    return any(
        name == "--lateral-resolution" and float(value or -1) > 0
        for name, value in sumo_option_pairs(options, path)
    )


def _read_manifest(folder: Path) -> tuple[Path, dict]:
    """The manifest's path and its TOML, read only from inside the folder."""
    path = folder / MANIFEST
    try:
        data = tomllib.loads(sealed(path, folder, "manifest").read_text())
    except FileNotFoundError:
        raise DLEError(f"{path}: manifest not found") from None
    except tomllib.TOMLDecodeError as exc:
        raise DLEError(f"{path}: malformed manifest ({exc})") from None
    except RecursionError:  # tomllib parses nested arrays and tables recursively
        raise DLEError(f"{path}: malformed manifest (arrays or tables nested too deep)") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise DLEError(f"{path}: cannot read manifest ({exc})") from None
    _known_keys(data, FIELDS, path)
    return path, data


def load_region(name_or_path: str | Path) -> Region:
    """Reads and checks a region's manifest; the files it names must exist."""
    folder = resolve_folder(name_or_path)
    path, data = _read_manifest(folder)
    ego = _get(data, "ego", dict, path)
    _known_keys(ego, EGO_FIELDS, path, "ego.")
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
        hidden_context=_get(data, "hidden_context", bool, path, False),
        rules=_rules(data, path),
    )
    for kind, file in (("net", region.net_file), ("routes", region.route_file)):
        if not file.is_file():
            raise DLEError(f"{path}: {kind} file {file} does not exist")
    routes = check_route_file(
        region.route_file, path, region.ego.vtype, _sublane(region.sumo_options, path)
    )
    check_timing(region, path)
    if "behaviour" in data:
        behaviours = parse_behaviours(data["behaviour"], path, routes, region.ego.vtype)
        region = replace(region, behaviours=behaviours)
    return region


# the scripted rules a region may name (experiments/region_check.py's RULES, by letter)
RULE_LETTERS = ("A", "B", "C", "F", "H")


def _rules(data: dict, path: Path) -> tuple[str, str]:
    rules = _get(data, "rules", list, path, ["A", "B"])
    if len(rules) != 2 or len(set(rules)) != 2 or not set(rules) <= set(RULE_LETTERS):
        raise DLEError(
            f"{path}: field 'rules' must be two different letters of {list(RULE_LETTERS)}, "
            f"got {rules!r}"
        )
    return rules[0], rules[1]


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
            _printable(value, f"field 'ego.{key}'", path)
        return []
    if "route" not in ego:
        raise DLEError(f"{path}: missing field 'ego.route' (or 'ego.origin' and 'ego.destination')")
    route = _get(ego, "route", list, path)
    if not route or not all(isinstance(e, str) and e for e in route):
        raise DLEError(f"{path}: field 'ego.route' must be a non-empty list of edge ids")
    for edge in route:
        _printable(edge, "field 'ego.route'", path)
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
    """A pair of finite numbers (coordinates: any sign, up to MAX_COORDINATE)."""
    pair = _pair_of_floats(data, key, path, None)
    for value in pair:
        number(
            f"{path}: field '{key}' = {list(pair)}: each value", value,
            -MAX_COORDINATE, MAX_COORDINATE,
        )  # fmt: skip
    return pair


def _horizon(data: dict, path: Path) -> int:
    value = _get(data, "horizon", int, path)
    return int(number(f"{path}: field 'horizon'", value, 1, MAX_HORIZON))


def check_timing(region: Region, path: Path) -> None:
    """step_length and decision_period positive, finite, the period a whole number of steps,
    and at most MAX_STEPS_PER_DECISION of them (each field alone in range is not enough)."""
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
    if steps > MAX_STEPS_PER_DECISION:
        raise DLEError(
            f"{path}: field 'decision_period' / 'step_length' = {region.decision_period} / "
            f"{region.step_length} = {round(steps)} must be <= {MAX_STEPS_PER_DECISION} "
            f"(SUMO steps per decision)"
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
