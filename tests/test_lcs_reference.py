"""The lazily walked LCS gives the dense tables' offsets and observations to the bit.

The reference (tests/data/lcs_reference.json) was recorded by the dense-table code of
commit d9a80f2; how, and what it holds, is in tests/lcs_reference.py.
"""

import json

import gymnasium as gym
import pytest
from lcs_reference import REFERENCE, dense_tables, digest, observation_digests

from dle_sumo.env import ENV_ID
from dle_sumo.regions import load_region
from dle_sumo.road.lane_graph import build_lane_graph

RECORDED = json.loads(REFERENCE.read_text())


def test_the_reference_covers_the_four_paper_regions():
    assert sorted(RECORDED) == ["merge_1", "merge_2", "tjunction_1", "tjunction_2"]


@pytest.mark.parametrize("region_id", sorted(RECORDED))
def test_lcs_offsets_within_the_radius_are_the_dense_tables(region_id):
    graph = build_lane_graph(load_region(region_id).net_file)
    assert digest(*dense_tables(graph)) == RECORDED[region_id]["tables"]


def test_observations_are_the_dense_tables_to_the_bit():
    regions = sorted(RECORDED)
    env = gym.make(ENV_ID, region=regions)
    try:
        for region_id in regions:
            got = observation_digests(env.unwrapped, region_id)
            assert got == RECORDED[region_id]["observations"], region_id
    finally:
        env.close()
