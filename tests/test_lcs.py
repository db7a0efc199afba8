"""The lane coordinate system: offsets along the lane graph from the ego's n^r_0."""

import pytest

from dle_sumo import spec
from dle_sumo.env.observation import ObservationBuilder, VehicleState
from dle_sumo.road.lane_graph import build_lane_graph


def vehicle(lane_id, lane_pos, lateral=0.0, y=None, speed=10.0):
    lane_y = {"0": -4.8, "1": -1.6}[lane_id[-1]]
    x = lane_pos + (300.0 if lane_id.startswith("BC") else 0.0)
    return VehicleState(lane_id, lane_pos, lateral, (x, lane_y + lateral), speed, 0.0, 0.0)


@pytest.fixture(scope="module")
def builder(road_region):
    return ObservationBuilder(build_lane_graph(road_region / "net.net.xml"))


def features(builder, ego, other):
    """The other vehicle's s and l relative to the ego (its row is stored relative to the ego)."""
    obs, _ = builder.build(ego, [other], None)
    s = obs["vehicles"][1, 0] * spec.S_SCALE
    lat = obs["vehicles"][1, 1] * spec.L_SCALE
    assert abs(obs["vehicles"][0, 0] * spec.S_SCALE) < 4.2  # the ego is within half a spacing
    return s, lat


def test_leader_on_the_same_lane_is_ahead_and_centred(builder):
    s, lat = features(builder, vehicle("AB_0", 100.0), vehicle("AB_0", 130.0))
    assert s == pytest.approx(30.0, abs=1e-3)
    assert lat == pytest.approx(0.0, abs=1e-3)


def test_leader_across_the_junction(builder):
    # ego 20 m before the junction, the other 25 m past it on the next edge; along the
    # lane graph that is 20 m + the internal lane + 25 m
    graph = builder.graph
    internal = graph.lane_ids[graph.lane[graph.successor[graph.node_at("AB_0", 299.9)]]]
    assert internal.startswith(":B_")
    s, lat = features(builder, vehicle("AB_0", 280.0), vehicle("BC_0", 25.0))
    assert s == pytest.approx(45.0, abs=0.5)  # the straight junction's internal lane is short
    assert lat == pytest.approx(0.0, abs=1e-3)


def test_vehicle_on_the_left_lane_and_behind(builder):
    s, lat = features(builder, vehicle("AB_0", 150.0), vehicle("AB_1", 120.0, lateral=0.4))
    assert s == pytest.approx(-30.0, abs=1e-3)
    assert lat == pytest.approx(3.2 + 0.4, abs=1e-3)


def test_speeds_ego_absolute_others_relative(builder):
    obs, _ = builder.build(
        vehicle("AB_0", 100.0, speed=14.0), [vehicle("AB_0", 130.0, speed=11.0)], None
    )
    assert obs["vehicles"][0, 2] * spec.V_SCALE == pytest.approx(14.0, abs=1e-4)
    assert obs["vehicles"][1, 2] * spec.DV_SCALE == pytest.approx(-3.0, abs=1e-4)  # closing


def test_ego_row_and_masks(builder):
    obs, ref = builder.build(vehicle("AB_0", 100.0), [vehicle("AB_1", 90.0)], None)
    assert obs["vehicles"][0, 5] == 1.0 and obs["vehicles"][1, 5] == 0.0
    assert obs["vehicle_mask"].tolist() == [1, 1, 0, 0, 0, 0, 0, 0]
    assert obs["local_mask"][0] == 0.0
    assert obs["nodes"][:, spec.NODE_GEOMETRY :].max() == 0.0  # no local data: zero channels
    # the reference node is in the window with zero offset
    nodes = obs["nodes"][obs["node_mask"] > 0]
    assert (abs(nodes[:, 0]) + abs(nodes[:, 1])).min() == pytest.approx(0.0, abs=1e-6)
    assert spec.observation_space().contains(obs)
