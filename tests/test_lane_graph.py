import numpy as np
import pytest

from dle_sumo.regions import shipped_regions
from dle_sumo.road.lane_graph import NODE_TIME_SPACING, build_lane_graph


def _graphs(road_region):
    yield build_lane_graph(road_region / "net.net.xml")
    for region in shipped_regions():
        yield build_lane_graph(region.net_file)


def test_nodes_are_spaced_half_a_second_of_driving(road_region):
    for graph in _graphs(road_region):
        for i in range(len(graph.lane_ids)):
            first, n = graph.lane_first[i], graph.lane_count[i]
            offsets = graph.offset[first : first + n]
            expected = max(NODE_TIME_SPACING * graph.speed_limit[first], 0.5)
            assert np.allclose(np.diff(offsets), expected)
            pos = graph.position[first : first + n]
            # along straight stretches the centre-line distance matches the spacing
            steps = np.linalg.norm(np.diff(pos, axis=0), axis=1)
            assert np.all(steps <= expected * 1.05 + 1e-6)


def test_every_link_joins_a_predecessor_to_its_successor(road_region):
    graph = build_lane_graph(road_region / "net.net.xml")
    a, b = graph.edges[:, 0], graph.edges[:, 1]
    gaps = np.linalg.norm(graph.position[b] - graph.position[a], axis=1)
    assert gaps.max() < 10.0  # links join neighbouring nodes, never across the map
    # across the junction: last node of AB_0 -> an internal lane -> first node of BC_0
    last_ab = (
        graph.lane_first[graph.lane_index("AB_0")] + graph.lane_count[graph.lane_index("AB_0")] - 1
    )
    nxt = graph.successor[last_ab]
    assert graph.lane_ids[graph.lane[nxt]].startswith(":B_")
    internal = graph.lane[nxt]
    end = graph.lane_first[internal] + graph.lane_count[internal] - 1
    assert graph.lane_ids[graph.lane[graph.successor[end]]] == "BC_0"


def test_node_attributes(road_region):
    graph = build_lane_graph(road_region / "net.net.xml")
    i = graph.node_at("AB_1", 100.0)
    assert graph.lane_ids[graph.lane[i]] == "AB_1"
    assert graph.offset[i] == pytest.approx(100.0, abs=graph.lane_spacing[graph.lane[i]] / 2)
    assert graph.heading[i] == pytest.approx(0.0, abs=1e-6)  # the road runs east
    assert graph.speed_limit[i] == pytest.approx(16.67)
    assert graph.width[i] == pytest.approx(3.2)
    assert graph.position[i][0] == pytest.approx(graph.offset[i], abs=1e-6)


def test_along_graph_offsets_cross_the_junction(road_region):
    graph = build_lane_graph(road_region / "net.net.xml")
    ref = graph.node_at("AB_0", 250.0)
    ahead = graph.node_at("BC_0", 50.0)
    left = graph.node_at("BC_1", 50.0)
    dist = graph.offset[ahead] + 300.0 - graph.offset[ref]
    s, lat = graph.lcs_at(ref, [ahead, left])
    assert s[0] == pytest.approx(dist, abs=1.0)
    assert lat[0] == pytest.approx(0.0)
    assert lat[1] == pytest.approx(3.2)
    back, _ = graph.lcs_at(ahead, [ref])
    assert back[0] == pytest.approx(-dist, abs=1.0)
