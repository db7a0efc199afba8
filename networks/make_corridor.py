"""Writes the candidate hidden-style corridor pair, ``tjunction_corridor_1`` and ``_2``.

Why a corridor: on the hidden pair's road (two side roads, the ego meeting the second at
the horizon's end) the cautious rule is slow for a few seconds an episode, so caution is
nearly free under the paper's mapped reward and no context is needed (networks/README.md,
"A hidden-style pair"). Here JUNCTIONS side roads join the main road every SPACING m, so
an ego that expects side-road drivers to pull out is slow for most of its route.

Both regions get the same plain XML and the same route file (tjunction_1's drivers, its
through and side-road traffic, a fifth of the through traffic "av" drivers); their
manifests differ only in their pull_out behaviour's ``prob``. The gauntlet pair
(``tjunction_gauntlet_1`` and ``_2``: tjunction_blindside's behaviours on this road) shares
the same plain XML and route file byte for byte, so they are written there too; its
manifests are written by hand. Run by a user, then:

    dle-sumo build-net tjunction_corridor_1   (and _2)
    dle-sumo collect tjunction_corridor_1     (and _2)
    dle-sumo check-regions --pair tjunction_corridor --rules A C --episodes 300
"""

from __future__ import annotations

import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))  # the package beside this folder, installed or not

from generate_routes import (  # noqa: E402  (tjunction_1's drivers, av share; its flows)
    TJ_HIDDEN,
    split_flows,
    tj_through,
)

from dle_sumo.experiments.make_regions import NETCONVERT  # noqa: E402
from dle_sumo.regions.families import _xml  # noqa: E402  (the generator's plain XML writer)
from dle_sumo.regions.routes import distribution, flow, routes_xml  # noqa: E402

JUNCTIONS = 6  # side roads from the south, j1 ... jN
FIRST, SPACING = 150.0, 150.0  # m: j1's position on the main road, and the spacing
AFTER = 500.0  # m of main road after the last junction (the route outlasts the horizon)
SIDE = 240.0  # m: each side road's length
PREFIX = "tjunction_corridor"  # the driver groups' ids (the two route files share them)
PROBS = {1: 0.0, 2: 1.0}  # the pull_out behaviour's probability per region
SHARING = ("tjunction_gauntlet",)  # pairs on this road and traffic (their own manifests)
# vehicles per hour per side road, left and right turners: tjunction_1's (the hidden
# pair's two side roads carry twice as many; six would jam the main road)
SIDE_VPH = (200.0, 100.0)


def plain_files() -> dict[str, str]:
    xs = [FIRST + k * SPACING for k in range(JUNCTIONS)]
    names = ["west", *(f"j{k + 1}" for k in range(JUNCTIONS)), "east"]
    pos = [0.0, *xs, xs[-1] + AFTER]
    nodes = [
        f'<node id="{n}" x="{x:.1f}" y="0.0" type="priority"/>'
        for n, x in zip(names, pos, strict=True)
    ]
    nodes += [
        f'<node id="south{k + 1}" x="{x:.1f}" y="{-SIDE:.1f}" type="priority"/>'
        for k, x in enumerate(xs)
    ]
    edge = '<edge id="{}" from="{}" to="{}" numLanes="{}" speed="{}" priority="{}"/>'
    edges, cons = [], []
    for k in range(len(names) - 1):
        a, b = names[k], names[k + 1]
        edges.append(edge.format(f"main_{k}", a, b, 2, 16.67, 3))
        edges.append(edge.format(f"opp_{k}", b, a, 1, 16.67, 3))
    for k in range(JUNCTIONS):
        edges.append(edge.format(f"side{k + 1}_in", f"south{k + 1}", f"j{k + 1}", 1, 13.89, 1))
        cons += [
            *(f'<connection from="main_{k}" to="main_{k + 1}" fromLane="{i}" toLane="{i}"/>'
              for i in (0, 1)),
            f'<connection from="opp_{k + 1}" to="opp_{k}" fromLane="0" toLane="0"/>',
            f'<connection from="side{k + 1}_in" to="main_{k + 1}" fromLane="0" toLane="0"/>',
            f'<connection from="side{k + 1}_in" to="opp_{k}" fromLane="0" toLane="0"/>',
        ]  # fmt: skip
    what = f"{JUNCTIONS} T-junctions every {SPACING:.0f} m on one main road (2 lanes east, 1 west)"
    return {
        "plain.nod.xml": _xml("nodes", what, nodes),
        "plain.edg.xml": _xml("edges", "Main road both ways and a side road per junction.", edges),
        "plain.con.xml": _xml(
            "connections", "Side-road right-turners enter the ego's right lane.", cons
        ),
    }


def routes() -> str:
    s, last = TJ_HIDDEN, JUNCTIONS
    main_edges = " ".join(f"main_{k}" for k in range(last + 1))
    opp_edges = " ".join(f"opp_{k}" for k in range(last, -1, -1))
    body = f'    <route id="r_main" edges="{main_edges}"/>\n'
    body += f'    <route id="r_opp" edges="{opp_edges}"/>\n'
    for k in range(1, last + 1):
        left = " ".join(f"opp_{i}" for i in range(k - 1, -1, -1))
        right = " ".join(f"main_{i}" for i in range(k, last + 1))
        body += f'    <route id="r_side{k}_left" edges="side{k}_in {left}"/>\n'
        body += f'    <route id="r_side{k}_right" edges="side{k}_in {right}"/>\n'
    main, side, av = (f"{PREFIX}_{g}" for g in ("main", "side", "av"))
    body += split_flows(tj_through(s), main, av, s["av_share"])
    for k in range(1, last + 1):
        body += flow(f"side{k}_left", side, f"r_side{k}_left", SIDE_VPH[0], "0")
        body += flow(f"side{k}_right", side, f"r_side{k}_right", SIDE_VPH[1], "0")
    dists = [
        distribution(main, s["main"], "0.6,0.6,0.9"),
        distribution(side, s["side"], "0.9,0.7,0.2"),
        distribution(av, s["main"], "0.6,0.6,0.9"),
    ]
    comment = (
        f"{PREFIX}: the corridor pair's traffic (both regions alike; their manifests' "
        "[[behaviour]] tables differ). Generated by networks/make_corridor.py."
    )
    return routes_xml(comment, dists, body)


def manifest(n: int) -> str:
    route = ", ".join(f'"main_{k}"' for k in range(JUNCTIONS + 1))
    zone = (FIRST - 60.0, FIRST + (JUNCTIONS - 1) * SPACING + 10.0)
    return f"""id = "{PREFIX}_{n}"
name = "T-junction corridor, hidden style, region {n}"
pair = "{PREFIX}"
study = false
hidden_context = true
rules = ["A", "C"]  # the scripted rules its check compares: bold A, cautious C
global_position = [{30.0 * n - 30.0:.1f}, 20.0]
net = "net.net.xml"
routes = "routes.rou.xml"
speed_limit = 16.67
horizon = 60
decision_period = 1.0
step_length = 0.1
warmup = 60.0
netconvert = "{NETCONVERT}"

[ego]
route = [{route}]
depart_pos = [10.0, 60.0]
depart_lanes = [0, 1]
depart_speed = [12.0, 15.0]
vtype = "ego"
conflict_zone = [{zone[0]:.1f}, {zone[1]:.1f}]

# side-road drivers standing at their stop line pull out in front of the ego and the
# "av" drivers 25-50 m out: never in region 1, with probability prob in region 2
[[behaviour]]
kind = "pull_out"
drivers = ["{PREFIX}_side"]
targets = ["{PREFIX}_av"]
prob = {PROBS[n]}
within = [25.0, 50.0]
wait_range = 15.0
"""


if __name__ == "__main__":
    shared = {**plain_files(), "routes.rou.xml": routes()}
    for n in PROBS:
        for pair in (PREFIX, *SHARING):
            folder = HERE / f"{pair}_{n}"
            folder.mkdir(exist_ok=True)
            for name, text in shared.items():
                (folder / name).write_text(text)
        corridor = HERE / f"{PREFIX}_{n}" / "region.toml"
        if not corridor.exists():  # hand-edited once written
            corridor.write_text(manifest(n))
