"""Builds the fixed-shape observation (``spec.py``) from the lane graph and SUMO's vehicles.

The lane-node part of an observation depends only on the ego's reference node n^r_0
(and on whether local data is given), so it is computed once per reference node and
reused; per step only the vehicles are new.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from dataclasses import dataclass

import numpy as np

from dle_sumo import spec
from dle_sumo.road.lane_graph import LaneGraph

WINDOW_CACHE = 4096  # reference nodes whose windows are kept (~8 kB each)


@dataclass(slots=True)
class VehicleState:
    """What the LCS needs of one vehicle, read from SUMO."""

    lane_id: str
    lane_pos: float
    lateral_pos: float
    position: tuple[float, float]
    speed: float
    lateral_speed: float
    heading: float  # rad, mathematical


@dataclass(frozen=True)
class _Window:
    """The lane-node part of the observation for one reference node."""

    nodes: np.ndarray  # global node indices, nearest first
    features: np.ndarray  # (N_NODES, NODE_FEATURES), local channels zero
    node_mask: np.ndarray
    edges: np.ndarray
    edge_mask: np.ndarray


class ObservationBuilder:
    def __init__(self, graph: LaneGraph, window_ahead: float = 40.0):
        self.graph = graph
        self.window_ahead = window_ahead
        self._windows: OrderedDict[int, _Window] = OrderedDict()  # least recently used out
        self._scratch = np.full(graph.n_nodes, -1, dtype=np.int64)

    def straight_lcs(self, ref: int, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Offsets along and across the reference node's heading (where the graph has none)."""
        g = self.graph
        d = xy - g.position[ref]
        c, s = math.cos(g.heading[ref]), math.sin(g.heading[ref])
        return d[:, 0] * c + d[:, 1] * s, -d[:, 0] * s + d[:, 1] * c

    def lcs(self, ref: int, nodes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """s, l of lane nodes relative to ``ref``: along the graph where it links them, else
        straight-line (opposite lanes, nodes beyond the LCS radius)."""
        g = self.graph
        along, across = self.straight_lcs(ref, g.position[nodes])
        s_graph, l_graph = g.lcs_at(ref, nodes)
        linked = ~np.isnan(s_graph)
        return np.where(linked, s_graph, along), np.where(linked, l_graph, across)

    def window(self, ref: int) -> _Window:
        cached = self._windows.get(ref)
        if cached is not None:
            self._windows.move_to_end(ref)
            return cached
        g = self.graph
        heading = g.heading[ref]
        centre = g.position[ref] + self.window_ahead * np.array(
            [math.cos(heading), math.sin(heading)]
        )
        dist = np.sum((g.position - centre) ** 2, axis=1)
        k = min(spec.N_NODES, g.n_nodes)
        # the k nearest, equal distances in node order: a stable sort's order is the same
        # on every CPU, where argpartition's order of ties follows its SIMD kernel
        # (AVX-512 and AVX2 machines built different windows; docs/environment.md)
        nodes = np.argsort(dist, kind="stable")[:k]
        ds, dl = self.lcs(ref, nodes)
        dx, dy = self.straight_lcs(ref, g.position[nodes])
        dh = g.heading[nodes] - heading
        features = np.zeros((spec.N_NODES, spec.NODE_FEATURES), dtype=np.float32)
        features[:k, : spec.NODE_GEOMETRY] = np.stack(
            [
                ds / spec.POS_SCALE,
                dl / spec.POS_SCALE,
                dx / spec.POS_SCALE,
                dy / spec.POS_SCALE,
                np.sin(dh),
                np.cos(dh),
                g.speed_limit[nodes] / spec.LIMIT_SCALE,
                g.width[nodes] / spec.WIDTH_SCALE,
            ],
            axis=1,
        )
        np.clip(features, -spec.BOUND, spec.BOUND, out=features)
        node_mask = np.zeros(spec.N_NODES, dtype=np.float32)
        node_mask[:k] = 1.0
        index = self._scratch
        index[nodes] = np.arange(k)
        e = index[g.edges]
        index[nodes] = -1
        e = e[(e >= 0).all(axis=1)][: spec.N_EDGES]
        edges = np.zeros((spec.N_EDGES, 2), dtype=np.int64)
        edges[: len(e)] = e
        edge_mask = np.zeros(spec.N_EDGES, dtype=np.float32)
        edge_mask[: len(e)] = 1.0
        cached = _Window(nodes, features, node_mask, edges, edge_mask)
        self._windows[ref] = cached
        if len(self._windows) > WINDOW_CACHE:
            self._windows.popitem(last=False)
        return cached

    def vehicle_values(
        self, ref: int, vehicles: list[VehicleState], v_nodes: np.ndarray
    ) -> np.ndarray:
        """Each vehicle's ``spec.VEHICLE_COLUMNS`` (ego first), unscaled and absolute but
        for the heading (the ego's against its lane, the others' against the ego's), in
        float64 until ``vehicle_rows``' one cast to float32 (the rounding the stored
        features always had)."""
        g = self.graph
        # per vehicle: lane_pos, lateral_pos, x, y, speed, lateral_speed, heading
        values = np.array(
            [(v.lane_pos, v.lateral_pos, *v.position, v.speed, v.lateral_speed, v.heading)
             for v in vehicles]
        )  # fmt: skip
        lane_pos, lateral_pos, xy = values[:, 0], values[:, 1], values[:, 2:4]
        heading = values[:, 6]
        s_graph, l_graph = g.lcs_at(ref, v_nodes)
        cols = np.empty((len(vehicles), spec.VEHICLE_FEATURES))
        cols[:, spec.V_S] = s_graph + lane_pos - g.offset[v_nodes]
        cols[:, spec.V_L] = l_graph + lateral_pos
        unlinked = np.isnan(s_graph)
        if unlinked.any():  # off the graph's reach: straight-line offsets instead
            straight_s, straight_l = self.straight_lcs(ref, xy[unlinked])
            cols[unlinked, spec.V_S] = straight_s
            cols[unlinked, spec.V_L] = straight_l
        cols[:, spec.V_SPEED] = values[:, 4]
        cols[:, spec.V_LAT_SPEED] = values[:, 5]
        # heading: the ego's relative to its lane; the others' relative to the ego's own,
        # so a car crossing the ego's path (a left-turner) shows as one
        cols[0, spec.V_HEADING] = heading[0] - g.heading[v_nodes[0]]
        cols[1:, spec.V_HEADING] = heading[1:] - heading[0]
        cols[:, spec.V_IS_EGO] = 0.0
        cols[0, spec.V_IS_EGO] = 1.0
        return cols

    def build(
        self,
        ego: VehicleState,
        others: list[VehicleState],
        local: tuple[np.ndarray, np.ndarray] | None,
    ) -> tuple[spec.Observation, int]:
        """The observation, and the ego's reference node n^r_0."""
        g = self.graph
        ref = g.node_at(ego.lane_id, ego.lane_pos)
        win = self.window(ref)
        vehicles = [ego, *others[: spec.N_VEHICLES - 1]]
        n_v = len(vehicles)
        v_nodes = np.array([g.node_at(v.lane_id, v.lane_pos) for v in vehicles])
        veh = np.zeros((spec.N_VEHICLES, spec.VEHICLE_FEATURES), dtype=np.float32)
        veh[:n_v] = vehicle_rows(self.vehicle_values(ref, vehicles, v_nodes))
        # np.clip's values, without its wrapper's per-call cost on this small array
        np.minimum(veh, spec.BOUND, out=veh)
        np.maximum(veh, -spec.BOUND, out=veh)
        v_mask = np.zeros(spec.N_VEHICLES, dtype=np.float32)
        v_mask[:n_v] = 1.0

        index = self._scratch
        index[win.nodes] = np.arange(len(win.nodes))
        links = np.empty((n_v, spec.LINKS_PER_VEHICLE), dtype=np.int64)
        links[:, 0], links[:, 1] = v_nodes, g.successor[v_nodes]
        in_window = np.where(links >= 0, index[links], -1)
        index[win.nodes] = -1
        vehicle_nodes = np.zeros((spec.N_VEHICLES, spec.LINKS_PER_VEHICLE), dtype=np.int64)
        vehicle_nodes[:n_v] = np.maximum(in_window, 0)
        link_mask = np.zeros((spec.N_VEHICLES, spec.LINKS_PER_VEHICLE), dtype=np.float32)
        link_mask[:n_v] = in_window >= 0

        nodes = win.features.copy()
        if local is not None:
            stats, valid = local
            k = len(win.nodes)
            nodes[:k, spec.NODE_GEOMETRY : spec.NODE_FEATURES - 1] = stats[win.nodes]
            nodes[:k, -1] = valid[win.nodes]
        obs: spec.Observation = {
            "vehicles": veh,
            "vehicle_mask": v_mask,
            "nodes": nodes,
            "node_mask": win.node_mask.copy(),
            "edges": win.edges.copy(),
            "edge_mask": win.edge_mask.copy(),
            "vehicle_nodes": vehicle_nodes,
            "vehicle_node_mask": link_mask,
            "local_mask": np.array([1.0 if local is not None else 0.0], dtype=np.float32),
        }
        return obs, ref


def vehicle_rows(values: np.ndarray, layout: spec.VehicleLayout = spec.VEHICLE) -> np.ndarray:
    """``vehicle_values`` as the observation's rows: float32, angles wrapped to
    [-pi, pi), the others' relative columns less the ego's (highway-env's way; relative
    angles ``vehicle_values`` takes itself), each column over its scale (the ego's over
    its own where the column table gives one)."""
    rows = values.astype(np.float32)
    angles = rows[:, layout.angles]
    angles += np.pi
    angles %= 2 * np.pi
    angles -= np.pi
    rows[:, layout.angles] = angles
    against = layout.against_ego_row
    rows[1:, against] -= rows[0, against]
    rows[0] /= layout.ego_scales
    rows[1:] /= layout.scales
    return rows
