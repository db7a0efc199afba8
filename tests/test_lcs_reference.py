"""The lazily walked LCS gives the dense tables' offsets and observations, on any CPU.

The reference (tests/data/lcs_reference.npz) was recorded by the dense-table code of
commit d9a80f2; how, what it holds and the tolerance are in tests/lcs_reference.py.
"""

import gymnasium as gym
import numpy as np
import pytest
from lcs_reference import FLOAT_TOL, REFERENCE, compare, episodes, table_arrays

from dle_sumo.env import ENV_ID
from dle_sumo.env.config import EnvConfig
from dle_sumo.env.stall import StallConfig
from dle_sumo.regions import load_region
from dle_sumo.road.lane_graph import build_lane_graph

with np.load(REFERENCE) as _file:
    RECORDED = dict(_file)
REGIONS = sorted({key.split("/")[0] for key in RECORDED})
# recorded by code that had no stall rule: its episodes run to their horizon without it
RECORDED_CONFIG = EnvConfig(stall=StallConfig(decisions=0))


def part(region_id: str, kind: str) -> dict[str, np.ndarray]:
    prefix = f"{region_id}/{kind}/"
    return {k[len(prefix) :]: v for k, v in RECORDED.items() if k.startswith(prefix)}


def test_the_reference_covers_the_four_paper_regions():
    assert REGIONS == ["merge_1", "merge_2", "tjunction_1", "tjunction_2"]


@pytest.mark.parametrize("region_id", REGIONS)
def test_lcs_offsets_within_the_radius_are_the_dense_tables(region_id):
    graph = build_lane_graph(load_region(region_id).net_file)
    assert compare(table_arrays(graph), part(region_id, "tables")) == []


def test_observations_are_the_dense_tables():
    env = gym.make(ENV_ID, region=REGIONS, config=RECORDED_CONFIG)
    try:
        for region_id in REGIONS:
            assert compare(episodes(env.unwrapped, region_id), part(region_id, "episodes")) == []
    finally:
        env.close()


def test_the_comparison_sees_a_wrong_offset_and_a_wrong_window():
    want = part("merge_1", "tables")
    moved = want["s"].copy()
    moved[7] += np.float32(0.01)
    assert compare({**want, "s": moved}, want) == [
        f"s: off by up to {abs(float(moved[7]) - float(want['s'][7])):.3g} (tolerance {FLOAT_TOL})"
    ]
    ulp = {**want, "l": np.nextafter(want["l"], np.float32(np.inf))}
    assert compare(ulp, want) == []  # one float32 ulp everywhere is within the tolerance
    steps = part("merge_1", "episodes")
    swapped = {**steps, "0/0/edges": steps["0/0/edges"][..., ::-1].copy()}
    assert compare(swapped, steps)[0].startswith("0/0/edges: ")
