"""Every shipped region comes with a container that matches its net (not stale)."""

from __future__ import annotations

import pytest

from dle_sumo.local.features import load_node_features
from dle_sumo.local.schema import N_STATS
from dle_sumo.regions import load_region, shipped_region_folders
from dle_sumo.road.lane_graph import build_lane_graph

MAX_BYTES = 200_000  # "small": the committed containers are well under this


@pytest.mark.parametrize("folder", shipped_region_folders(), ids=lambda p: p.name)
def test_shipped_container_matches_its_net(folder):
    region = load_region(folder)
    graph = build_lane_graph(region.net_file)
    stats, valid = load_node_features(region, graph)  # refuses a stale one, naming the fix
    assert stats.shape == (graph.n_nodes, N_STATS)
    assert valid.mean() > 0.9  # nearly every node was driven on
    assert region.local_data_file.stat().st_size < MAX_BYTES
