"""Route-file conventions shared by the shipped regions and make-regions: the Table I
background vTypes, the ego's vType, the two families' routes, flow lines.

``networks/generate_routes.py`` (the shipped regions' style tables) and the region
generator both write through these, so a generated region's traffic is built exactly as
the shipped ones are (the shipped route files stay byte-identical).
"""

from __future__ import annotations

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
