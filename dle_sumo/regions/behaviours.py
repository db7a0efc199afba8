"""Driver behaviours a region's manifest declares where SUMO's models have none (issue 24).

SUMO's junction models let a side-road driver accept small gaps or ignore slow foes, but
always towards every vehicle alike, so the style shows in the queues the ego sees. A
``[[behaviour]]`` table names a behaviour, the drivers who have it (vType or
vTypeDistribution ids of the region's route file), the vehicles it is aimed at (the ego
always, and the listed vTypes) and its probability: data in the region folder, applied
through TraCI by one code path (``dle_sumo/sim/behaviours.py``) in the env and in
``dle-sumo collect`` alike, so the local data records it.

    [[behaviour]]
    kind = "pull_out"                 # of BEHAVIOURS
    drivers = ["tjunction_hidden_side"]
    targets = ["tjunction_hidden_av"] # besides the ego
    prob = 0.5                        # per driver and approaching target, in [0, 1]
    within = [25.0, 50.0]             # m: the target's distance to the junction
    wait_range = 15.0                 # m: a driver this close to its stop line waits

``cut_in`` reads ``within`` as the target's distance behind the driver, along the lane
beside the driver's. ``tailgate`` reads it as the target's distance to a junction with a
side road, as pull_out does, and ``behind`` (m, its own field) as the largest gap from
the driver to the target ahead of it; ``cut_behind`` reads both as tailgate does, the gap
along the lane beside the target's. ``wait_range`` is pull_out's only.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from dle_sumo.errors import DLEError, number
from dle_sumo.regions.routes import RouteFile

BEHAVIOURS = {
    "pull_out": "a driver waiting at a minor road's stop line enters the junction "
    "disregarding right of way when a target approaches on a major road",
    "cut_in": "a driver on a lane that ends (an on-ramp's acceleration lane) changes into "
    "the lane beside it ahead of a target there, disregarding the gap",
    "tailgate": "a driver close behind a target nearing a junction with a side road paces "
    "itself on the traffic ahead, disregarding the target, until the target has crossed",
    "cut_behind": "a driver on the lane beside a target nearing a junction with a side road, "
    "close behind it and faster, changes into its lane and paces itself as a tailgater does",
}
FIELDS = ("kind", "drivers", "targets", "prob", "within", "wait_range", "behind")
# the kinds whose driver follows its target (``behind`` m at most)
FOLLOWING = ("tailgate", "cut_behind")
# a field -> the kinds it is for
OWN_FIELDS = {"wait_range": ("pull_out",), "behind": FOLLOWING}
MAX_RANGE = 1_000.0  # m: within, wait_range and behind (a junction's approach, not the net)


@dataclass(frozen=True)
class Behaviour:
    kind: str
    drivers: frozenset[str]  # the vType ids that have it (distributions resolved)
    targets: frozenset[str]  # the vType ids it is aimed at, the ego's included
    prob: float  # per driver and approaching target
    # m: the target's distance to the junction (pull_out, tailgate), or behind the driver
    # (cut_in)
    within: tuple[float, float] = (25.0, 50.0)
    wait_range: float = 15.0  # m: a driver's distance to its stop line (pull_out)
    # m: a driver's largest gap to the target ahead of it (tailgate, cut_behind)
    behind: float = 40.0


def parse_behaviours(raw, path: Path, routes: RouteFile, ego_vtype: str) -> tuple[Behaviour, ...]:
    """The manifest's ``[[behaviour]]`` tables, each field checked, naming file and field."""
    if not isinstance(raw, list) or not all(isinstance(b, dict) for b in raw):
        raise DLEError(f"{path}: field 'behaviour' must be an array of tables ([[behaviour]])")
    return tuple(_one(b, f"behaviour[{i}]", path, routes, ego_vtype) for i, b in enumerate(raw))


def _one(data: dict, at: str, path: Path, routes: RouteFile, ego_vtype: str) -> Behaviour:
    unknown = sorted(set(data) - set(FIELDS))
    if unknown:
        raise DLEError(f"{path}: unknown field(s) {unknown} in {at} (known: {', '.join(FIELDS)})")
    kind = data.get("kind")
    if kind not in BEHAVIOURS:
        raise DLEError(
            f"{path}: field '{at}.kind' must be one of {sorted(BEHAVIOURS)}, got {kind!r}"
        )
    if "prob" not in data:
        raise DLEError(f"{path}: missing field '{at}.prob'")
    for key, owner in OWN_FIELDS.items():
        if key in data and kind not in owner:
            owners = " and ".join(owner)
            raise DLEError(f"{path}: field '{at}.{key}' is {owners}'s; a {kind} has none")
    found = Behaviour(
        kind=kind,
        drivers=_vtypes(data, "drivers", at, path, routes, required=True),
        targets=_vtypes(data, "targets", at, path, routes) | {ego_vtype},
        prob=_number(data, "prob", at, path, 0.0, 1.0, False, None),
        within=_range(data, "within", at, path, (25.0, 50.0)),
        wait_range=_number(data, "wait_range", at, path, 0.0, MAX_RANGE, True, 15.0),
        behind=_number(data, "behind", at, path, 0.0, MAX_RANGE, True, 40.0),
    )
    if kind in FOLLOWING and ego_vtype in found.drivers:
        # the ego is a follower like any other: the runner would take its speed from the env
        raise DLEError(f"{path}: field '{at}.drivers' names the ego's vType {ego_vtype!r}")
    return found


def _number(data, key, at, path, lo, hi, lo_open, default) -> float:
    value = data.get(key, default)
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise DLEError(f"{path}: field '{at}.{key}' must be a number, got {value!r}")
    return number(f"{path}: field '{at}.{key}'", float(value), lo, hi, lo_open)


def _range(data, key, at, path, default) -> tuple[float, float]:
    value = data.get(key, list(default))
    if not isinstance(value, list) or len(value) != 2:
        raise DLEError(f"{path}: field '{at}.{key}' must be [near, far] in m, got {value!r}")
    near, far = (_number({key: v}, key, at, path, 0.0, MAX_RANGE, False, None) for v in value)
    if not near < far:
        raise DLEError(f"{path}: field '{at}.{key}' must rise ([near, far]), got {value!r}")
    return near, far


def _vtypes(data, key, at, path, routes: RouteFile, required: bool = False) -> frozenset[str]:
    names = data.get(key, [])
    if not isinstance(names, list) or not all(isinstance(n, str) for n in names):
        raise DLEError(f"{path}: field '{at}.{key}' must be a list of vType ids, got {names!r}")
    if required and not names:
        raise DLEError(f"{path}: field '{at}.{key}' must name at least one vType")
    found: set[str] = set()
    for name in names:
        ids = routes.vtypes_of(name)
        if not ids:
            raise DLEError(
                f"{path}: field '{at}.{key}': {name!r} is no vType or vTypeDistribution of "
                f"{routes.path.name}"
            )
        found |= ids
    return frozenset(found)
