"""The containers separate the regions of each pair (issue: "Must show").

Built from a short seeded collect of the shipped regions: at the merge, ramp drivers of
merge_2 cut on into the left (the ego's) lane after the merge point, which merge_1's do
not; at the T-junction, tjunction_2's side-road drivers enter without stopping far more
often.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest
import sumolib

from dle_sumo.local.collect import collect_sumo
from dle_sumo.local.container import lane_rate, non_yield_share, save_container
from dle_sumo.regions import NETWORKS_DIR, load_region

RUNS, SECONDS, SEED = 2, 300.0, 11
ANALYSIS = Path(__file__).resolve().parent.parent / "analysis"


@pytest.fixture(scope="module")
def collected(tmp_path_factory):
    """Containers of the shipped regions, collected once, saved under a temp folder."""
    folder = tmp_path_factory.mktemp("separation")
    cache = {}

    def get(name: str):
        if name not in cache:
            assert (NETWORKS_DIR / name / "region.toml").is_file(), f"{name} is not shipped"
            region = load_region(name)
            container, _ = collect_sumo(
                region, runs=RUNS, seconds=SECONDS, seed=SEED, progress=False
            )
            cache[name] = region, container, save_container(container, folder / f"{name}.npz")
        return cache[name]

    return get


def left_lane_after_merge(region) -> str:
    """The leftmost lane of the edge where the ramp joins (the ego's route, second edge)."""
    net = sumolib.net.readNet(str(region.net_file))
    return net.getEdge(region.ego.route[1]).getLanes()[-1].getID()


def test_merge_2_has_more_cut_ins_into_the_ego_lane(collected):
    rates = {}
    for name in ("merge_1", "merge_2"):
        region, container, _ = collected(name)
        rates[name] = lane_rate(container, [left_lane_after_merge(region)], "lc_in")
    assert rates["merge_2"] > 2.0 * rates["merge_1"], rates
    assert rates["merge_2"] - rates["merge_1"] > 0.1, rates


def test_tjunction_non_yield_shares_differ(collected):
    shares = {}
    for name in ("tjunction_1", "tjunction_2"):
        _, container, _ = collected(name)
        share, entries = non_yield_share(container)
        assert entries >= 10, (name, entries)
        shares[name] = share
    assert abs(shares["tjunction_2"] - shares["tjunction_1"]) > 0.2, shares


def _script(name: str):
    spec = importlib.util.spec_from_file_location(name, ANALYSIS / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_analysis_scripts_draw_pngs(collected, tmp_path):
    _, _, first = collected("merge_1")
    _, _, second = collected("merge_2")
    single = tmp_path / "one.png"
    assert (
        _script("plot_local_data").main(
            ["merge_2", "--container", str(second), "--stat", "lc_in_rate", "--out", str(single)]
        )
        == 0
    )
    pair = tmp_path / "pair.png"
    assert (
        _script("plot_pair").main(
            ["merge", "--containers", str(first), str(second), "--out", str(pair)]
        )
        == 0
    )
    for png in (single, pair):
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
