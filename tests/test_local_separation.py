"""The containers separate the regions of each pair (issue: "Must show").

Built from a short seeded collect of the shipped regions: at the merge, ramp drivers of
merge_2 cut on into the left (the ego's) lane after the merge point, which merge_1's do
not; at the T-junction, tjunction_2's side-road drivers enter without stopping far more
often.
"""

from __future__ import annotations

import pytest
import sumolib

from dle_sumo.local.collect import collect_sumo
from dle_sumo.local.container import lane_rate, non_yield_share
from dle_sumo.regions import NETWORKS_DIR, load_region

RUNS, SECONDS, SEED = 2, 300.0, 11


def _collect(name: str):
    if not (NETWORKS_DIR / name / "region.toml").is_file():
        pytest.skip(f"region {name} is not shipped yet")
    region = load_region(name)
    return region, collect_sumo(region, runs=RUNS, seconds=SECONDS, seed=SEED, progress=False)[0]


def left_lane_after_merge(region) -> str:
    """The leftmost lane of the edge where the ramp joins (the ego's route, second edge)."""
    net = sumolib.net.readNet(str(region.net_file))
    edge = net.getEdge(region.ego.route[1])
    return edge.getLanes()[-1].getID()


def test_merge_2_has_more_cut_ins_into_the_ego_lane():
    rates = {}
    for name in ("merge_1", "merge_2"):
        region, container = _collect(name)
        rates[name] = lane_rate(container, [left_lane_after_merge(region)], "lc_in")
    assert rates["merge_2"] > 2.0 * rates["merge_1"], rates
    assert rates["merge_2"] - rates["merge_1"] > 0.1, rates


def test_tjunction_non_yield_shares_differ():
    shares = {}
    for name in ("tjunction_1", "tjunction_2"):
        _, container = _collect(name)
        share, entries = non_yield_share(container)
        assert entries >= 10, (name, entries)
        shares[name] = share
    assert abs(shares["tjunction_2"] - shares["tjunction_1"]) > 0.2, shares
