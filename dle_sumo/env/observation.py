"""Builds the fixed-shape observation (``spec.py``) from the lane graph and SUMO's vehicles.

Everything here is numpy over precomputed graph tables; the only per-vehicle work is the
handful of libsumo getters for the ego's nearest neighbours.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from dle_sumo.env import spec
from dle_sumo.road.lane_graph import LaneGraph


@dataclass
class VehicleState:
    """What the LCS needs of one vehicle, read from SUMO."""

    lane_id: str
    lane_pos: float
    lateral_pos: float
    position: tuple[float, float]
    speed: float
    lateral_speed: float
    heading: float  # rad, mathematical


class ObservationBuilder:
    def __init__(self, graph: LaneGraph, window_ahead: float = 40.0):
        self.graph = graph
        self.window_ahead = window_ahead
        self.window_index = np.full(graph.n_nodes, -1, dtype=np.int64)
        self.space = spec.observation_space()

    def lcs(self, ref: int, nodes: np.ndarray, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """s, l of lane nodes relative to node ``ref``: along the graph where it links them,
        else the straight-line offset in ref's frame (opposite lanes, far nodes)."""
        g = self.graph
        d = xy - g.position[ref]
        c, s_ = math.cos(g.heading[ref]), math.sin(g.heading[ref])
        along = d[:, 0] * c + d[:, 1] * s_
        across = -d[:, 0] * s_ + d[:, 1] * c
        s_graph = g.s_between[ref, nodes]
        l_graph = g.l_between[ref, nodes]
        linked = ~np.isnan(s_graph)
        return np.where(linked, s_graph, along), np.where(linked, l_graph, across)

    def build(
        self,
        ego: VehicleState,
        others: list[VehicleState],
        local: tuple[np.ndarray, np.ndarray] | None,
    ) -> tuple[dict[str, np.ndarray], int]:
        """The observation, and the ego's reference node n^r_0."""
        g = self.graph
        ref = g.node_at(ego.lane_id, ego.lane_pos)
        vehicles = [ego, *others[: spec.N_VEHICLES - 1]]
        n_v = len(vehicles)
        v_nodes = np.array([g.node_at(v.lane_id, v.lane_pos) for v in vehicles])
        v_xy = np.array([v.position for v in vehicles], dtype=np.float64)
        lane_pos = np.array([v.lane_pos for v in vehicles])
        lat_pos = np.array([v.lateral_pos for v in vehicles])
        node_s, node_l = self.lcs(ref, v_nodes, g.position[v_nodes])
        graph_linked = ~np.isnan(g.s_between[ref, v_nodes])
        straight_s, straight_l = self.lcs_point(ref, v_xy)
        s = np.where(graph_linked, node_s + lane_pos - g.offset[v_nodes], straight_s)
        lat = np.where(graph_linked, node_l + lat_pos, straight_l)
        rel_heading = _wrap(np.array([v.heading for v in vehicles]) - g.heading[v_nodes])

        veh = np.zeros((spec.N_VEHICLES, spec.VEHICLE_FEATURES), dtype=np.float32)
        veh[:n_v, 0] = s / spec.S_SCALE
        veh[:n_v, 1] = lat / spec.L_SCALE
        veh[:n_v, 2] = np.array([v.speed for v in vehicles]) / spec.V_SCALE
        veh[:n_v, 3] = np.array([v.lateral_speed for v in vehicles]) / spec.VLAT_SCALE
        veh[:n_v, 4] = rel_heading / math.pi
        veh[0, 5] = 1.0
        v_mask = np.zeros(spec.N_VEHICLES, dtype=np.float32)
        v_mask[:n_v] = 1.0

        # lane-node window: the nodes nearest a point ahead of the ego
        centre = g.position[ref] + self.window_ahead * np.array(
            [math.cos(g.heading[ref]), math.sin(g.heading[ref])]
        )
        dist = np.sum((g.position - centre) ** 2, axis=1)
        k = min(spec.N_NODES, g.n_nodes)
        window = np.argpartition(dist, k - 1)[:k] if k < g.n_nodes else np.arange(k)
        window = window[np.argsort(dist[window], kind="stable")]
        ds, dl = self.lcs(ref, window, g.position[window])
        d = g.position[window] - g.position[ref]
        c, sn = math.cos(g.heading[ref]), math.sin(g.heading[ref])
        dh = g.heading[window] - g.heading[ref]
        nodes = np.zeros((spec.N_NODES, spec.NODE_FEATURES), dtype=np.float32)
        nodes[:k, 0] = ds / spec.POS_SCALE
        nodes[:k, 1] = dl / spec.POS_SCALE
        nodes[:k, 2] = (d[:, 0] * c + d[:, 1] * sn) / spec.POS_SCALE
        nodes[:k, 3] = (-d[:, 0] * sn + d[:, 1] * c) / spec.POS_SCALE
        nodes[:k, 4] = np.sin(dh)
        nodes[:k, 5] = np.cos(dh)
        nodes[:k, 6] = g.speed_limit[window] / spec.LIMIT_SCALE
        nodes[:k, 7] = g.width[window] / spec.WIDTH_SCALE
        if local is not None:
            stats, valid = local
            nodes[:k, spec.NODE_GEOMETRY : spec.NODE_FEATURES - 1] = stats[window]
            nodes[:k, -1] = valid[window]
        node_mask = np.zeros(spec.N_NODES, dtype=np.float32)
        node_mask[:k] = 1.0

        index = self.window_index
        index[window] = np.arange(k)
        e = index[g.edges]
        e = e[(e >= 0).all(axis=1)][: spec.N_EDGES]
        edges = np.zeros((spec.N_EDGES, 2), dtype=np.int64)
        edges[: len(e)] = e
        edge_mask = np.zeros(spec.N_EDGES, dtype=np.float32)
        edge_mask[: len(e)] = 1.0

        links = np.stack([v_nodes, g.successor[v_nodes]], axis=1)
        linked = np.where(links >= 0, index[np.maximum(links, 0)], -1)
        linked[links < 0] = -1
        vehicle_nodes = np.zeros((spec.N_VEHICLES, spec.LINKS_PER_VEHICLE), dtype=np.int64)
        vehicle_nodes[:n_v] = np.maximum(linked, 0)
        link_mask = np.zeros((spec.N_VEHICLES, spec.LINKS_PER_VEHICLE), dtype=np.float32)
        link_mask[:n_v] = linked >= 0
        index[window] = -1  # leave the scratch table clean for the next call

        np.clip(veh, -spec.BOUND, spec.BOUND, out=veh)
        np.clip(nodes, -spec.BOUND, spec.BOUND, out=nodes)
        obs = {
            "vehicles": veh,
            "vehicle_mask": v_mask,
            "nodes": nodes,
            "node_mask": node_mask,
            "edges": edges,
            "edge_mask": edge_mask,
            "vehicle_nodes": vehicle_nodes,
            "vehicle_node_mask": link_mask,
            "local_mask": np.array([1.0 if local is not None else 0.0], dtype=np.float32),
        }
        return obs, ref

    def lcs_point(self, ref: int, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        g = self.graph
        d = xy - g.position[ref]
        c, s_ = math.cos(g.heading[ref]), math.sin(g.heading[ref])
        return d[:, 0] * c + d[:, 1] * s_, -d[:, 0] * s_ + d[:, 1] * c

    def empty(self) -> dict[str, np.ndarray]:
        return {key: np.zeros(box.shape, dtype=box.dtype) for key, box in self.space.items()}


def _wrap(angle: np.ndarray) -> np.ndarray:
    return (angle + np.pi) % (2 * np.pi) - np.pi
