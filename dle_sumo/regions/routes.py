"""Route files: the conventions they are written with, and the checks they are read with.

Written: the Table I background vTypes, the ego's vType, the two families' routes, flow
lines. ``networks/generate_routes.py`` (the shipped regions' style tables) and the region
generator both write through these, so a generated region's traffic is built exactly as
the shipped ones are (the shipped route files stay byte-identical).

Read: ``check_route_file`` (by ``load_region``, so every command) and
``check_routes_on_net`` (by ``dle-sumo regions`` and the env, against the net) refuse
what SUMO would refuse only mid-run or at the ego's insertion, naming file and line.
"""

from __future__ import annotations

import difflib
import itertools
import re
import xml.parsers.expat
from dataclasses import dataclass, field
from pathlib import Path

from dle_sumo.errors import DLEError, number

# Paper Table I through SUMO: IDM, accel 3, decel 5, tau 1.5, minGap 5, delta 3.4-4.5,
# desired speed about 50 km/h (speedFactor around 13.9 / 16.67 = 0.834 of the limit).
DELTAS = (3.4, 3.6, 3.8, 4.0, 4.2, 4.5)
TAU = 1.5
SPEED_MEAN = 0.834


def base(tau: float = TAU, speed_mean: float = SPEED_MEAN) -> str:
    """The background vType's attributes; a generated region may shift the time gap and
    the desired speed (its car-following style), the shipped ones use Table I's."""
    return (
        'vClass="passenger" carFollowModel="IDM" accel="3" decel="5" emergencyDecel="9" '
        f'tau="{tau}" minGap="5" length="5" maxSpeed="20" '
        f'speedFactor="normc({speed_mean},0.08,0.6,1.1)" laneChangeModel="LC2013"'
    )


BASE = base()
EGO = (
    '<vType id="ego" vClass="passenger" carFollowModel="IDM" accel="3" decel="5" '
    'emergencyDecel="9" tau="1.0" minGap="2.5" length="5" maxSpeed="20" speedFactor="1" '
    'speedDev="0" laneChangeModel="LC2013" color="1,0,0"/>'
)
MAX_SPEED = 20.0  # m/s: every vType's maxSpeed, so no region's limit may exceed it

MERGE_ROUTES = """
    <route id="r_main" edges="main_in main_merge main_out"/>
    <route id="r_ramp" edges="ramp main_merge main_out"/>
"""
TJ_ROUTES = """
    <route id="r_main" edges="main_w main_m main_e"/>
    <route id="r_opp" edges="opp_in opp_m opp_out"/>
    <route id="r_side1_left" edges="side1_in opp_out"/>
    <route id="r_side1_right" edges="side1_in main_m main_e"/>
    <route id="r_side2_left" edges="side2_in opp_m opp_out"/>
    <route id="r_side2_right" edges="side2_in main_e"/>
"""
MAIN_COLOR, MERGING_COLOR = "0.6,0.6,0.9", "0.9,0.7,0.2"


def fmt(params: dict) -> str:
    return " ".join(f'{k}="{v}"' for k, v in params.items())


def distribution(dist_id: str, params: dict, color: str, attrs: str = BASE) -> str:
    """One driver group: six IDM vTypes (Table I's deltas) of equal probability."""
    p = 1.0 / len(DELTAS)
    lines = [f'    <vTypeDistribution id="{dist_id}">']
    for delta in DELTAS:
        vid = f"{dist_id}_d{int(round(delta * 10))}"
        lines.append(
            f'        <vType id="{vid}" {attrs} delta="{delta}" {fmt(params)} '
            f'color="{color}" probability="{p:.6f}"/>'
        )
    lines.append("    </vTypeDistribution>")
    return "\n".join(lines)


def flow(fid: str, vtype: str, route: str, vph: float, lane: str, extra: str = "") -> str:
    """A seeded Bernoulli flow (``probability`` per second) of ``vph`` vehicles per hour."""
    return (
        f'    <flow id="{fid}" type="{vtype}" route="{route}" begin="0" end="100000" '
        f'probability="{vph / 3600:.4f}" departLane="{lane}" departSpeed="desired"{extra}/>\n'
    )


def routes_xml(comment: str, dists: list[str], body: str) -> str:
    """A route file: the ego's vType, the driver groups, then routes and flows."""
    text = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f"<!-- {comment} -->",
        "<routes>",
        f"    {EGO}",
        *dists,
        body.rstrip(),
        "</routes>",
    ]
    return "\n".join(text) + "\n"


# -- reading and checking a route file -------------------------------------------------------
# vTypes SUMO defines itself (a vehicle without a type attribute is a DEFAULT_VEHTYPE)
BUILTIN_VTYPES = frozenset(
    f"DEFAULT_{kind}TYPE" for kind in ("VEH", "PED", "BIKE", "CONTAINER", "TAXI", "RAIL")
)
DEMAND_TAGS = ("vehicle", "flow", "trip")
SUBLANE_MODEL = "SL2015"  # the one lane-change model SUMO runs with --lateral-resolution
# Route-file content that would make SUMO write files (a device's output, e.g. the ssm
# device's device.ssm.file, or its default file in the working folder) or read another
# file: refused, as options that do so are.
_DEVICE_KEY = ("device.", "has.")
# a vType pasted inside a comment: SUMO ignores it, so it is named in the error
_COMMENTED_VTYPE = re.compile(r"<vType(?:Distribution)?\b[^>]*?\bid\s*=\s*[\"']([^\"']*)[\"']")
# SUMO 1.28's car-following models (it refuses any other name, and CC without lanesCount)
CAR_FOLLOW_MODELS = frozenset(
    "IDM IDMM EIDM Krauss KraussOrig1 KraussPS KraussX SmartSK Daniel1 PWagner2009 BKerner "
    "Wiedemann W99 Rail ACC CACC CC".split()
)
# the numbers SUMO refuses at its start outside these ranges ((lo, hi, lo_open); NaN and
# inf are refused too), per element: a vType's, a flow's
_POSITIVE = (0.0, None, True)
VALUE_RULES: dict[str, dict[str, tuple[float, float | None, bool]]] = {
    "vType": {
        **dict.fromkeys(
            ("accel", "decel", "emergencyDecel", "apparentDecel", "length", "maxSpeed", "tau"),
            _POSITIVE,
        ),
        "minGap": (0.0, None, False), "sigma": (0.0, 1.0, False),
    },
    "flow": {"probability": (0.0, 1.0, True), "vehsPerHour": _POSITIVE, "period": _POSITIVE},
}  # fmt: skip
# the id spaces SUMO refuses a second definition in ("Another flow with the id ... exists")
_ID_SPACE = {
    "vType": "vType", "vTypeDistribution": "vType", "route": "route",
    "routeDistribution": "route", "flow": "flow", "vehicle": "vehicle", "trip": "vehicle",
}  # fmt: skip
_EXP_PERIOD = re.compile(r"^exp\((.*)\)$")  # period="exp(rate)": random gaps of that rate


@dataclass
class Demand:
    """A vehicle, flow or trip: the vType and route it names, where it enters."""

    tag: str
    id: str
    line: int
    vtype: str
    route: str  # the id of a route or routeDistribution; "" with an inline route or from/to
    edges: tuple[str, ...]  # its inline route's edges, or from, via..., to
    depart_lane: str
    by_ends: bool = True  # edges are from, via..., to (SUMO routes between them)


@dataclass
class RouteFile:
    """What a route file defines and names, each with its line (expat's, 1-based)."""

    path: Path
    vtypes: dict[str, int] = field(default_factory=dict)  # vType, vTypeDistribution ids
    routes: dict[str, tuple[tuple[str, ...], int]] = field(default_factory=dict)  # a
    # routeDistribution is an id with no edges
    demands: list[Demand] = field(default_factory=list)
    refs: list[tuple[str, str, int, str]] = field(default_factory=list)  # (kind, id, line,
    # who): a distribution's vTypes/routes, a route's refId
    forbidden: list[tuple[str, int]] = field(default_factory=list)  # devices, includes
    lane_changes: list[tuple[str, str, int]] = field(default_factory=list)  # vType, model
    commented: dict[str, int] = field(default_factory=dict)  # vType ids in comments
    members: dict[str, list[str]] = field(default_factory=dict)  # routeDistribution: routes
    ids: dict[tuple[str, str], int] = field(default_factory=dict)  # (id space, id): line
    type_members: dict[str, list[str]] = field(default_factory=dict)  # vTypeDistribution:
    # its vTypes, nested or named by its vTypes attribute

    def vtypes_of(self, name: str) -> set[str]:
        """The vType ids a vType or vTypeDistribution id stands for (what SUMO reports as
        a vehicle's type); empty for an id the file does not define."""
        if name not in self.vtypes:
            return set()
        return set(self.type_members.get(name, [name]))

    def at(self, line: int) -> str:
        return f"{self.path}:{line}"


class _Reader:
    """expat handlers filling a RouteFile: expat, unlike ElementTree, tells the line."""

    def __init__(self, path: Path):
        self.file = RouteFile(path)
        self.stack: list[str] = []
        self.parser = xml.parsers.expat.ParserCreate()
        self.parser.StartElementHandler = self.start
        self.parser.EndElementHandler = lambda _name: self.stack.pop()
        self.parser.CommentHandler = self.comment
        self.parser.StartDoctypeDeclHandler = lambda *_args: self.entities()
        self.parser.EntityDeclHandler = lambda *_args: self.entities()
        self.distribution = ""  # the routeDistribution being read
        self.type_distribution = ""  # the vTypeDistribution being read

    def entities(self) -> None:
        raise DLEError(
            f"{self.file.at(self.parser.CurrentLineNumber)}: a region's route file may not "
            f"declare entities (<!DOCTYPE>, <!ENTITY>): they can read files outside the folder"
        )

    def comment(self, text: str) -> None:
        for match in _COMMENTED_VTYPE.finditer(text):
            line = self.parser.CurrentLineNumber + text.count("\n", 0, match.start())
            self.file.commented.setdefault(match.group(1), line)

    def start(self, name: str, attrs: dict[str, str]) -> None:
        f, line = self.file, self.parser.CurrentLineNumber
        parent = self.stack[-1] if self.stack else ""
        self.stack.append(name)
        key, own = attrs.get("key", ""), attrs.get("id", "")
        self.check_values(name, own, attrs, line, parent)
        if name == "include" or name == "param" and key.startswith(_DEVICE_KEY):
            f.forbidden.append((f"<param key='{key}'>" if key else f"<{name}>", line))
        elif name in ("vType", "vTypeDistribution"):
            f.vtypes.setdefault(own, line)
            if name == "vTypeDistribution":
                self.type_distribution = own
                f.type_members[own] = attrs.get("vTypes", "").split()
            elif parent == "vTypeDistribution":
                f.type_members[self.type_distribution].append(own)
            if "laneChangeModel" in attrs:
                f.lane_changes.append((own, attrs["laneChangeModel"], line))
            who = f"vTypeDistribution '{own}'"
            f.refs += [("vType", v, line, who) for v in attrs.get("vTypes", "").split()]
        elif name == "routeDistribution":
            f.routes.setdefault(own, ((), line))
            self.distribution, f.members[own] = own, attrs.get("routes", "").split()
            who = f"routeDistribution '{own}'"
            f.refs += [("route", r, line, who) for r in f.members[own]]
        elif name == "route":
            self.route(attrs, line, parent)
        elif name in DEMAND_TAGS:
            ends = (attrs.get("from", ""), *attrs.get("via", "").split(), attrs.get("to", ""))
            f.demands.append(
                Demand(
                    name, own, line, attrs.get("type", "DEFAULT_VEHTYPE"),
                    attrs.get("route", ""), tuple(e for e in ends if e),
                    attrs.get("departLane", ""),
                )
            )  # fmt: skip

    def route(self, attrs: dict[str, str], line: int, parent: str) -> None:
        edges = tuple(attrs.get("edges", "").split())
        if parent in DEMAND_TAGS and self.file.demands:  # the vehicle's own route
            self.file.demands[-1].edges, self.file.demands[-1].by_ends = edges, False
        elif "refId" in attrs:
            self.file.refs.append(("route", attrs["refId"], line, "a route's refId"))
        else:
            self.file.routes.setdefault(attrs.get("id", ""), (edges, line))
            if parent == "routeDistribution":
                self.file.members[self.distribution].append(attrs.get("id", ""))

    def check_values(
        self, tag: str, own: str, attrs: dict[str, str], line: int, parent: str
    ) -> None:
        """What SUMO refuses at its start: a second definition of an id, an unknown
        car-following model, a vType's or flow's number out of SUMO's range."""
        who = f"{self.file.at(line)}: {tag} '{own}'"
        space = _ID_SPACE.get(tag) if own and parent not in DEMAND_TAGS else None
        if space and (space, own) in self.file.ids:
            raise DLEError(
                f"{who} is defined twice (first at line {self.file.ids[space, own]}); SUMO "
                f"refuses a second {space} with one id"
            )
        if space:
            self.file.ids[space, own] = line
        model = attrs.get("carFollowModel", "")
        if model and model not in CAR_FOLLOW_MODELS or model == "CC" and "lanesCount" not in attrs:
            why = "needs lanesCount" if model == "CC" else "is not one of SUMO's: "
            raise DLEError(
                f"{who} has carFollowModel {model!r}, which SUMO refuses: it "
                + (why if model == "CC" else why + ", ".join(sorted(CAR_FOLLOW_MODELS)))
            )
        for key, (lo, hi, lo_open) in VALUE_RULES.get(tag, {}).items():
            if key in attrs:
                _number_attr(f"{who} attribute {key}", attrs[key], lo, hi, lo_open)
        if tag == "flow" and "number" in attrs and not re.fullmatch(r"\d+", attrs["number"]):
            raise DLEError(
                f"{who} attribute number must be a whole number >= 0, got {attrs['number']!r}"
            )


def _number_attr(where: str, text: str, lo: float, hi: float | None, lo_open: bool) -> None:
    """A route-file number (a period may be exp(rate)) finite and in SUMO's range."""
    match = _EXP_PERIOD.match(text) if where.endswith("period") else None
    try:
        value = float(match.group(1) if match else text)
    except ValueError:
        raise DLEError(f"{where} must be a number, got {text!r}") from None
    number(where, value, lo, hi, lo_open)


def read_route_file(path: Path) -> RouteFile:
    """The route file's definitions and references; malformed XML is one line with its
    file and line."""
    reader = _Reader(path)
    try:
        with path.open("rb") as handle:
            reader.parser.ParseFile(handle)
    except xml.parsers.expat.ExpatError as exc:
        why = xml.parsers.expat.ErrorString(exc.code)
        raise DLEError(
            f"{path}:{exc.lineno}: malformed route file ({why} at column {exc.offset + 1})"
        ) from None
    except OSError as exc:
        raise DLEError(f"{path}: cannot read route file ({exc})") from None
    return reader.file


def check_route_file(
    path: Path, manifest: Path, ego_vtype: str, sublane: bool = False
) -> RouteFile:
    """Refuses, by file and line, what SUMO would take badly: devices and includes, a vType
    of another lane-change model than SL2015 with the sublane model on (``sublane``: SUMO
    fails at the vehicle's insertion, after which libsumo is unusable), no ego vType (the
    env fails at reset), and vType or route ids that resolve to nothing; reading it has
    refused entity declarations, ids defined twice, unknown car-following models and
    vType or flow numbers out of SUMO's range (``_Reader.check_values``)."""
    routes = read_route_file(path)
    for what, line in routes.forbidden:
        raise DLEError(
            f"{routes.at(line)}: {what} is not allowed in a region's route file (SUMO "
            f"devices write files, includes read other files); referenced by {manifest}"
        )
    for vtype, model, line in routes.lane_changes if sublane else ():
        if model != SUBLANE_MODEL:
            raise DLEError(
                f"{routes.at(line)}: vType '{vtype}' has laneChangeModel {model!r}, which "
                f"SUMO refuses with the sublane model that {manifest}'s sumo_options turn "
                f"on (--lateral-resolution): use {SUBLANE_MODEL} or drop the option"
            )
    _check_ego_vtype(routes, ego_vtype, manifest)
    for d in routes.demands:
        _resolve(routes, "vType", d.vtype, d.line, f"{d.tag} '{d.id}'")
        if d.route:
            _resolve(routes, "route", d.route, d.line, f"{d.tag} '{d.id}'")
    for kind, name, line, who in routes.refs:
        _resolve(routes, kind, name, line, who)
    return routes


def _check_ego_vtype(routes: RouteFile, vtype: str, manifest: Path) -> None:
    if vtype in routes.vtypes or vtype in BUILTIN_VTYPES:
        return
    where = f"(field 'ego.vtype' of {manifest})"
    if vtype in routes.commented:
        raise DLEError(
            f"{routes.path}: no vType '{vtype}' for the ego {where}: line "
            f"{routes.commented[vtype]} has it only inside an XML comment, which SUMO ignores"
        )
    raise DLEError(
        f"{routes.path}: no vType '{vtype}' for the ego {where}{_close(vtype, routes.vtypes)}"
    )


def _resolve(routes: RouteFile, kind: str, name: str, line: int, who: str) -> None:
    """A vType or route id that the file defines (vTypes: or SUMO's own)."""
    known = routes.vtypes if kind == "vType" else routes.routes
    if name in known or kind == "vType" and name in BUILTIN_VTYPES:
        return
    raise DLEError(
        f"{routes.at(line)}: {who} names {kind} '{name}', which {routes.path.name} does not "
        f"define{_close(name, known)}"
    )


def _close(name: str, known) -> str:
    close = difflib.get_close_matches(name, list(known), n=1)
    return f" (did you mean '{close[0]}'?)" if close else ""


def check_routes(route_file: Path, net_file: Path) -> None:
    """``check_routes_on_net`` with the net read from ``net_file``: the env's own check,
    for the commands that have no net at hand (``regions``, ``collect``)."""
    import sumolib

    try:
        net = sumolib.net.readNet(str(net_file))
    except Exception as exc:  # sumolib raises bare SAX/XML errors
        raise DLEError(f"{net_file}: cannot read SUMO net ({exc})") from None
    check_routes_on_net(route_file, net)


def check_routes_on_net(route_file: Path, net) -> None:
    """Every edge the route file names is in ``net`` (a sumolib net), each used route's
    consecutive edges are connected (a from/to demand's ends by some path), and every
    numbered departLane exists on its vehicle's first edge: SUMO would refuse them at its
    start or, for a flow, when the flow first inserts, mid-run."""
    routes = read_route_file(route_file)
    for rid, (edges, line) in routes.routes.items():
        _edges_in_net(routes, edges, line, f"route '{rid}'", net)
    used = {d.route for d in routes.demands} | {m for ms in routes.members.values() for m in ms}
    for rid in used & routes.routes.keys():
        edges, line = routes.routes[rid]
        _connected(routes, edges, line, f"route '{rid}'", net, False)
    for d in routes.demands:
        who = f"{d.tag} '{d.id}'"
        _edges_in_net(routes, d.edges, d.line, who, net)
        _connected(routes, d.edges, d.line, who, net, d.by_ends)
        first = (d.edges or routes.routes.get(d.route, ((), 0))[0])[:1]
        if not (first and d.depart_lane.isdigit()):  # a word (random, best, ...): SUMO's
            continue
        lanes = net.getEdge(first[0]).getLaneNumber()
        if int(d.depart_lane) >= lanes:
            raise DLEError(
                f"{routes.at(d.line)}: {who} departs on lane {d.depart_lane} of edge "
                f"'{first[0]}', which has {lanes} lane{'s' if lanes > 1 else ''} (0..{lanes - 1})"
            )


def _edges_in_net(routes: RouteFile, edges, line: int, who: str, net) -> None:
    for edge in edges:
        if not net.hasEdge(edge):
            raise DLEError(f"{routes.at(line)}: {who} names edge '{edge}', which is not in the net")


def _connected(routes: RouteFile, edges, line: int, who: str, net, by_ends: bool) -> None:
    """Each edge leads on to the next: directly (a route) or by some path (from, via, to),
    else SUMO finds "no valid route" when the vehicle is inserted, mid-run."""
    for a, b in itertools.pairwise(edges):
        start, end = net.getEdge(a), net.getEdge(b)
        if by_ends and net.getShortestPath(start, end)[0] is None:
            raise DLEError(f"{routes.at(line)}: {who}: no path in the net from edge '{a}' to '{b}'")
        if not by_ends and end not in start.getOutgoing():
            raise DLEError(
                f"{routes.at(line)}: {who}: edge '{a}' is not connected to the next edge "
                f"'{b}' in the net (SUMO: no valid route)"
            )
