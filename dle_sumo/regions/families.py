"""A generated region's files from its sampled values: plain XML, routes, ego windows.

One function per family turns the values ``ranges.sample`` drew into the files of a
region folder, laid out like the shipped region of that family (same edge ids, routes
and driver groups), so the env, the scripted policies and the collector treat a
generated region exactly as a shipped one. Each is a ``Family`` record's writer
(``registry.py``). A writer may add manifest lines of its own (``RegionFiles``): the
hidden-style family's declared behaviour, hidden_context and rules.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from dle_sumo.regions.behaviours import Behaviour
from dle_sumo.regions.routes import (
    MAIN_COLOR,
    MERGE_ROUTES,
    MERGING_COLOR,
    TJ_ROUTES,
    base,
    distribution,
    flow,
    routes_xml,
)

HORIZON = 60  # decisions of DECISION_PERIOD s, as the shipped regions (not sampled: the
DECISION_PERIOD = 1.0  # study compares regions over episodes of one length)
ROUTE_MARGIN = 150.0  # m the ego route exceeds horizon x limit: episodes end at the horizon
DEPART_POS = (10.0, 60.0)


@dataclass(frozen=True)
class RegionFiles:
    """What a family writes: file name -> text, and the manifest's ego fields."""

    files: dict[str, str]
    ego_route: tuple[str, ...]
    depart_lanes: tuple[int, ...]
    conflict_zone: tuple[float, float]
    values: dict  # the sampled values, with the derived lengths as built
    # manifest lines of the family's own: top-level fields, and tables after [ego]
    manifest_fields: tuple[str, ...] = ()
    manifest_tables: tuple[str, ...] = ()


def _xml(root: str, comment: str, lines: list[str]) -> str:
    body = "".join(f"    {line}\n" for line in lines)
    head = '<?xml version="1.0" encoding="UTF-8"?>\n'
    return f"{head}<!-- {comment} -->\n<{root}>\n{body}</{root}>\n"


def _node(nid: str, x: float, y: float) -> str:
    return f'<node id="{nid}" x="{x:.2f}" y="{y:.2f}" type="priority"/>'


def _edge(eid: str, a: str, b: str, lanes: int, speed: float, priority: int) -> str:
    return (
        f'<edge id="{eid}" from="{a}" to="{b}" numLanes="{lanes}" speed="{speed:.2f}" '
        f'priority="{priority}"/>'
    )


def _con(a: str, b: str, i: int, j: int) -> str:
    return f'<connection from="{a}" to="{b}" fromLane="{i}" toLane="{j}"/>'


def _downstream(v: dict, before: float) -> float:
    """The sampled length after the conflict zone, raised so that the route outlasts the
    horizon at the speed limit (the ego's speed, not the road's end, decides the return)."""
    need = HORIZON * DECISION_PERIOD * v["speed_limit"] + ROUTE_MARGIN - before
    return round(max(v["downstream_length"], math.ceil(need)), 3)


def _flow(fid: str, vtype: str, route: str, vph: float, lane: str, extra: str = "") -> str:
    """A flow line, or nothing for a flow too thin to write (a share of 0)."""
    return flow(fid, vtype, route, vph, lane, extra) if round(vph / 3600, 4) > 0 else ""


def _style(v: dict, prefix: str, names: dict[str, str]) -> dict:
    return {sumo: v[f"{prefix}_{ours}"] for sumo, ours in names.items()}


def merge(region_id: str, v: dict) -> RegionFiles:
    """An on-ramp merge: n main lanes, an acceleration lane (lane 0 of main_merge) fed
    by a one-lane ramp and ending at merge_end, n lanes on."""
    v = dict(v)
    n, up, zone = v["main_lanes"], v["upstream_length"], v["merge_length"]
    v["downstream_length"] = down = _downstream(v, up + zone)
    angle = math.radians(v["ramp_angle"])
    ramp_x, ramp_y = up - v["ramp_length"] * math.cos(angle), -v["ramp_length"] * math.sin(angle)
    limit = v["speed_limit"]
    nodes = [
        _node("start", 0.0, 0.0),
        _node("merge_begin", up, 0.0),
        _node("merge_end", up + zone, 0.0),
        _node("end", up + zone + down, 0.0),
        _node("ramp_start", ramp_x, ramp_y),
    ]
    edges = [
        _edge("main_in", "start", "merge_begin", n, limit, 3),
        _edge("main_merge", "merge_begin", "merge_end", n + 1, limit, 3),
        _edge("main_out", "merge_end", "end", n, limit, 3),
        _edge("ramp", "ramp_start", "merge_begin", 1, limit * v["ramp_speed"], 1),
    ]
    cons = [_con("main_in", "main_merge", i, i + 1) for i in range(n)]
    cons.append(_con("ramp", "main_merge", 0, 0))
    cons += [_con("main_merge", "main_out", i + 1, i) for i in range(n)]
    main = _style(v, "main", {"lcKeepRight": "keep_right", "lcSpeedGain": "speed_gain",
                              "lcCooperative": "cooperative"})  # fmt: skip
    ramp = _style(v, "ramp", {
        "lcKeepRight": "keep_right", "lcSpeedGain": "speed_gain", "lcCooperative": "cooperative",
        "lcAssertive": "assertive", "lcImpatience": "impatience", "lcStrategic": "strategic",
    })  # fmt: skip
    left = v["ramp_vph"] * v["ramp_left_share"]
    body = (
        MERGE_ROUTES
        + _flow("main", f"{region_id}_main", "r_main", v["main_vph"], "random")
        + _flow("ramp", f"{region_id}_ramp", "r_ramp", v["ramp_vph"] - left, "0")
        + _flow("ramp_left", f"{region_id}_ramp", "r_ramp", left, "0", f' arrivalLane="{n - 1}"')
    )
    files = {
        "plain.nod.xml": _xml(
            "nodes", f"On-ramp merge: {n}-lane main road, {zone:g} m acceleration lane.", nodes
        ),
        "plain.edg.xml": _xml("edges", "Main road and on-ramp.", edges),
        "plain.con.xml": _xml(
            "connections", "The ramp feeds the acceleration lane (lane 0 of main_merge).", cons
        ),
        "routes.rou.xml": _routes(
            region_id, v, [("main", main, MAIN_COLOR), ("ramp", ramp, MERGING_COLOR)], body
        ),
    }
    return RegionFiles(
        files=files,
        ego_route=("main_in", "main_merge", "main_out"),
        depart_lanes=tuple(range(n)),
        conflict_zone=(max(0.0, round(up - 25.0, 3)), round(up + zone, 3)),
        values=v,
    )


def tjunction(region_id: str, v: dict, av_share: float = 0.0) -> RegionFiles:
    """Two priority T-junctions on an east-west main road, each with a one-lane side road
    from the south whose drivers turn right into the ego's right lane or left across it.
    ``av_share`` of each through flow (both ways) is driven by an "av" driver group with
    the main road's style (none at 0): what a declared behaviour can aim at besides the
    ego (``tjunction_hidden``)."""
    v = dict(v)
    n, m = v["main_lanes"], v["opp_lanes"]
    j1 = v["upstream_length"]
    j2 = j1 + v["junction_spacing"]
    v["downstream_length"] = down = _downstream(v, j2)
    angle, side = math.radians(v["side_angle"]), v["side_length"]
    dx, dy = side * math.sin(angle), -side * math.cos(angle)
    limit = v["speed_limit"]
    nodes = [
        _node("west", 0.0, 0.0),
        _node("j1", j1, 0.0),
        _node("j2", j2, 0.0),
        _node("east", j2 + down, 0.0),
        _node("south1", j1 + dx, dy),
        _node("south2", j2 + dx, dy),
    ]
    edges = [
        _edge("main_w", "west", "j1", n, limit, 3),
        _edge("main_m", "j1", "j2", n, limit, 3),
        _edge("main_e", "j2", "east", n, limit, 3),
        _edge("opp_in", "east", "j2", m, limit, 3),
        _edge("opp_m", "j2", "j1", m, limit, 3),
        _edge("opp_out", "j1", "west", m, limit, 3),
        _edge("side1_in", "south1", "j1", 1, limit * v["side_speed"], 1),
        _edge("side2_in", "south2", "j2", 1, limit * v["side_speed"], 1),
    ]
    cons = _tj_connections(n, m)
    files = {
        "plain.nod.xml": _xml(
            "nodes", f"Two T-junctions on one main road ({n} lanes east, {m} west).", nodes
        ),
        "plain.edg.xml": _xml("edges", "Main road both ways and two side roads.", edges),
        "plain.con.xml": _xml(
            "connections", "Side-road right-turners enter the ego's right lane.", cons
        ),
        "routes.rou.xml": _tj_routes(region_id, v, n, av_share),
    }
    return RegionFiles(
        files=files,
        ego_route=("main_w", "main_m", "main_e"),
        depart_lanes=tuple(range(n)),
        conflict_zone=(max(0.0, round(j1 - 60.0, 3)), round(j2 + 10.0, 3)),
        values=v,
    )


def _tj_routes(region_id: str, v: dict, n: int, av_share: float) -> str:
    """The driver groups (main, side; av with the main style where ``av_share``) and flows."""
    main = {"lcKeepRight": v["main_keep_right"], "lcSpeedGain": v["main_speed_gain"]}
    side = {
        "jmTimegapMinor": v["side_timegap"],
        "impatience": v["side_impatience"],
        "jmSigmaMinor": v["side_sigma"],
        "jmIgnoreFoeProb": v["side_ignore_foe"],
        "jmIgnoreFoeSpeed": 20,
    }
    groups = [("main", main, MAIN_COLOR), ("side", side, MERGING_COLOR)]
    groups += [("av", main, MAIN_COLOR)] if av_share else []
    return _routes(region_id, v, groups, TJ_ROUTES + _tj_flows(region_id, v, n, av_share))


def _tj_connections(n: int, m: int) -> list[str]:
    """Lane by lane along both main directions; each side road turns right and left."""
    straight = [("main_w", "main_m", n), ("main_m", "main_e", n)]
    straight += [("opp_in", "opp_m", m), ("opp_m", "opp_out", m)]
    cons = [_con(a, b, i, i) for a, b, lanes in straight for i in range(lanes)]
    return cons + [
        _con("side1_in", "main_m", 0, 0),
        _con("side1_in", "opp_out", 0, 0),
        _con("side2_in", "main_e", 0, 0),
        _con("side2_in", "opp_m", 0, 0),
    ]


def _tj_flows(region_id: str, v: dict, n: int, av_share: float) -> str:
    """Through traffic: ``left_share`` on the leftmost lane, the rest split over the
    others; then the opposite flow (each of these ``av_share`` av drivers, their flow id
    suffixed ``_av``), and each side road's turners."""
    main, side, av = f"{region_id}_main", f"{region_id}_side", f"{region_id}_av"

    def through(fid: str, route: str, vph: float, lane: str) -> str:
        text = _flow(fid, main, route, vph * (1 - av_share), lane)
        return text + (_flow(f"{fid}_av", av, route, vph * av_share, lane) if av_share else "")

    vph = v["main_vph"]
    text = through("main_left", "r_main", vph * v["left_share"], str(n - 1))
    for lane in range(n - 1):
        fid = "main_right" if lane == 0 else f"main_lane{lane}"
        text += through(fid, "r_main", vph * (1 - v["left_share"]) / (n - 1), str(lane))
    text += through("opp", "r_opp", v["opp_vph"], "0")
    for k in (1, 2):
        text += _flow(f"side{k}_left", side, f"r_side{k}_left", v["left_vph"], "0")
        text += _flow(f"side{k}_right", side, f"r_side{k}_right", v["right_vph"], "0")
    return text


def _routes(region_id: str, v: dict, groups: list[tuple[str, dict, str]], body: str) -> str:
    """The route file: one driver group per (name, style, colour), then ``body``."""
    attrs = base(v["tau"], v["speed_mean"])
    dists = [
        distribution(f"{region_id}_{name}", style, color, attrs) for name, style, color in groups
    ]
    return routes_xml(f"{region_id}: generated by dle-sumo make-regions.", dists, body)


_DEFAULT = Behaviour("pull_out", frozenset(), frozenset(), 0.0)  # within, wait_range


def tjunction_hidden(region_id: str, v: dict) -> RegionFiles:
    """The shipped hidden pair's design with its probability a continuum: ``tjunction``
    with an av group, and a declared pull_out of the side-road drivers aimed at the ego and
    the avs with the sampled ``pull_out_prob`` (within and wait_range the defaults); a
    hidden-context region compared by the bold and the cautious rule (A, C), as the pair."""
    files = tjunction(region_id, v, av_share=v["av_share"])
    within = [float(d) for d in _DEFAULT.within]
    table = (
        "# side-road drivers waiting at the stop line pull out in front of the ego and the",
        '# "av" drivers as they approach, with probability prob (the latent parameter)',
        "[[behaviour]]",
        'kind = "pull_out"',
        f'drivers = ["{region_id}_side"]',
        f'targets = ["{region_id}_av"]',
        f"prob = {float(v['pull_out_prob'])!r}",
        f"within = {within}",
        f"wait_range = {float(_DEFAULT.wait_range)!r}",
        "",
    )
    top = ("hidden_context = true", 'rules = ["A", "C"]  # bold A against cautious C')
    return replace(files, manifest_fields=top, manifest_tables=table)
