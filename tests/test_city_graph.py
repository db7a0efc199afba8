"""The lane graph on city-scale nets that netgenerate builds: traffic lights, internal lanes.

A 22 lane-km grid runs by default; a 158 lane-km one (the scale of a city net) with
``-m slow``. Each is built once per test run.
"""

from __future__ import annotations

import subprocess

import numpy as np
import pytest
import sumolib

from dle_sumo.experiments.bench.graph import bench_graph
from dle_sumo.road.lane_graph import LCS_RADIUS, NODE_TIME_SPACING, build_lane_graph
from dle_sumo.road.lcs import LcsRows
from dle_sumo.sim.binaries import sumo_binary

GRIDS = {"small": (5, 160.0), "city": (11, 200.0)}  # junctions per side, block length (m)


def netgenerate(folder, junctions: int, block: float):
    net = folder / "grid.net.xml"
    command = [
        sumo_binary("netgenerate"), "--grid", "--grid.number", str(junctions),
        "--grid.length", str(block), "--default.lanenumber", "2", "--default.speed", "13.89",
        "--default.junctions.type", "traffic_light", "--no-turnarounds", "true",
        "--seed", "1", "--output-file", str(net),
    ]  # fmt: skip
    subprocess.run(command, check=True, capture_output=True)
    return net


@pytest.fixture(scope="module", params=["small", pytest.param("city", marks=pytest.mark.slow)])
def city(request, tmp_path_factory):
    net = netgenerate(tmp_path_factory.mktemp(request.param), *GRIDS[request.param])
    return net, sumolib.net.readNet(str(net), withInternal=True), build_lane_graph(net)


def test_the_net_is_what_the_test_claims(city):
    net_file, net, graph = city
    normal = [lane for e in net.getEdges(withInternal=False) for lane in e.getLanes()]
    lane_km = sum(lane.getLength() for lane in normal) / 1000
    assert lane_km >= (150 if "city" in str(net_file) else 20)
    assert len(net.getTrafficLights()) > 0
    assert any(lane_id.startswith(":") for lane_id in graph.lane_ids)  # internal lanes
    assert graph.lane_length.sum() / 1000 > lane_km  # internal lanes counted too


def test_nodes_are_spaced_half_a_second_of_driving(city):
    _, _, graph = city
    for i, lane_id in enumerate(graph.lane_ids):
        first, n = graph.lane_first[i], graph.lane_count[i]
        expected = max(NODE_TIME_SPACING * graph.speed_limit[first], 0.5)
        assert np.allclose(np.diff(graph.offset[first : first + n]), expected)
        # the nodes cover the lane, one spacing apart, the last within a spacing of its end
        assert (n - 1) * expected < graph.lane_length[i] + 1e-6 <= n * expected + 1e-6
        if not lane_id.startswith(":"):  # straight streets: the chords are the spacing
            steps = np.linalg.norm(np.diff(graph.position[first : first + n], axis=0), axis=1)
            assert np.allclose(steps, expected, atol=1e-6)


def test_every_connection_is_a_link_and_every_link_joins_neighbours(city):
    _, net, graph = city
    last = graph.lane_first + graph.lane_count - 1
    links = {tuple(e) for e in graph.edges.tolist()}
    expected = set()
    for edge in net.getEdges(withInternal=True):
        for lane in edge.getLanes():
            i = graph.lane_index(lane.getID())
            for conn in lane.getOutgoing():
                target = conn.getViaLaneID() or conn.getToLane().getID()
                expected.add((int(last[i]), int(graph.lane_first[graph.lane_index(target)])))
    along = {
        (a, a + 1) for i in range(len(graph.lane_ids)) for a in range(graph.lane_first[i], last[i])
    }
    assert links == expected | along
    gaps = np.linalg.norm(
        graph.position[graph.edges[:, 1]] - graph.position[graph.edges[:, 0]], axis=1
    )
    assert gaps.max() < 2 * graph.lane_spacing.max()  # never across the map
    # a node has no successor only at the end of a lane that leads nowhere (the fringe)
    ends = set(np.flatnonzero(graph.successor < 0).tolist())
    leads_nowhere = {
        int(last[graph.lane_index(lane.getID())])
        for edge in net.getEdges(withInternal=True)
        for lane in edge.getLanes()
        if not lane.getOutgoing()
    }
    assert ends == leads_nowhere


def test_lcs_rows_stay_local_and_measure_along_the_graph(city):
    _, net, graph = city
    refs = np.random.default_rng(0).choice(graph.n_nodes, 40, replace=False)
    for ref in refs.tolist():
        nodes, s, lat = graph.lcs.row(ref)
        assert nodes[np.searchsorted(nodes, ref)] == ref
        dist = np.linalg.norm(graph.position[nodes] - graph.position[ref], axis=1)
        assert dist.max() <= LCS_RADIUS and np.abs(s).max() <= LCS_RADIUS
        same = graph.lane[nodes] == graph.lane[ref]  # along its own lane: offset differences
        assert np.allclose(s[same], graph.offset[nodes[same]] - graph.offset[ref], atol=1e-3)
        assert np.all(lat[same] == 0.0)
    # a straight run through a signalised junction: s adds the internal lane's length
    for edge in net.getEdges(withInternal=False):
        for lane in edge.getLanes():
            for conn in lane.getOutgoing():
                if conn.getDirection() != "s" or not conn.getViaLaneID():
                    continue
                i, via = graph.lane_index(lane.getID()), graph.lane_index(conn.getViaLaneID())
                to = graph.lane_index(conn.getToLane().getID())
                ref = int(graph.lane_first[i] + graph.lane_count[i] - 3)
                target = int(graph.lane_first[to] + 2)
                s, lat = graph.lcs_at(ref, np.array([target]))
                expected = (
                    lane.getLength() - graph.offset[ref] + graph.lane_length[via]
                    + graph.offset[target]
                )  # fmt: skip
                assert s[0] == pytest.approx(expected, abs=1e-3)
                assert lat[0] == 0.0
                if lane.getIndex() == 0:  # the left neighbour, one lane width across
                    left = graph.lane_index(edge.getLanes()[1].getID())
                    _, lat = graph.lcs_at(ref, np.array([graph.lane_first[left] + 3]))
                    assert lat[0] == pytest.approx(lane.getWidth(), abs=1e-5)
                return
    pytest.fail("no straight connection through an internal lane in the grid")


def test_nothing_is_n_by_n_and_the_row_cache_is_bounded(city):
    _, _, graph = city
    n = graph.n_nodes
    arrays = [v for v in vars(graph).values() if isinstance(v, np.ndarray)]
    assert max(a.size for a in arrays) <= 4 * n  # position (n, 2), edges (~n, 2)
    rows = LcsRows(graph.lcs.links, graph.position, cache=8)
    first = [tuple(a.copy() for a in rows.row(r)) for r in range(20)]
    assert len(rows._rows) == 8
    again = rows.row(0)  # evicted, walked again: the same to the bit
    assert all(np.array_equal(x, y) for x, y in zip(first[0], again, strict=True))


def test_bench_graph_reports_the_figures(city):
    net_file, _, graph = city
    result = bench_graph(net_file, refs=10, seed=0)
    assert result["nodes"] == graph.n_nodes and result["links"] == len(graph.edges)
    assert result["lanes"] == len(graph.lane_ids) and result["refs"] == 10
    assert result["peak_rss_mb"] >= result["rss_before_build_mb"] > 0
    assert result["build_s"] > 0 and result["build_traced_peak_mb"] > 0
    for key in ("first_lcs_row_ms", "first_window_ms"):
        assert 0 < result[key]["median"] <= result[key]["p95"] <= result[key]["max"]
    reached = result["lcs_row_nodes"]
    assert 1 <= reached["median"] <= reached["max"] <= graph.n_nodes
