"""One aggregator turns trajectory snapshots into per-lane-node sums (docs/method.md §6).

Both sources feed it the same snapshot (time step, vehicle ids, lane ids, lane positions,
speeds, SUMO angles): a live libsumo run (``collect``) or SUMO FCD files (``fcd``). Every
statistic is therefore defined once, here, from what an FCD file holds, so trajectories
logged elsewhere fill a container exactly as this tool's own runs do.

Events are detected between consecutive snapshots of one vehicle:

- a lane change: the lane changes within one (non-internal) edge; left when the lane
  index goes up. The "out" event goes to the node left, the "in" event to the node
  entered, with the gap accepted: the new follower's time gap (distance front to front
  over the follower's speed), searched on the new lane and up to two lanes upstream.
- a junction entry: the vehicle crosses a minor link (connection state m/s/w, i.e. it
  must yield, read from the net, so it works on any net). The event goes to the node it
  left; the gap accepted is the smallest time-to-junction of the vehicles approaching on
  the lanes whose links have priority over it; it did not yield when it never went below
  ``STOP_SPEED`` within ``STOP_ZONE`` of the stop line.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import sumolib

from dle_sumo.errors import DLEError
from dle_sumo.road.lane_graph import LaneGraph

GAP_CAP = 10.0  # s: gaps and headways are capped here (also where nobody is in sight)
STOP_SPEED = 0.1  # m/s: below this a vehicle has stopped
STOP_ZONE = 20.0  # m before the stop line where a yielding vehicle stops
MINOR_STATES = frozenset("msw")  # SUMO link states that must yield: minor, stop, all-way stop
MIN_SPEED = 0.1  # m/s: divides distances into times

# The raw per-node sums a container stores; the statistics derive from them (schema.py).
SUMS: dict[str, str] = {
    "time": "vehicle-seconds observed on the node (s)",
    "distance": "vehicle-metres driven on the node (m)",
    "speed_sum": "integral of speed over vehicle-time (m)",
    "speed_sq_sum": "integral of speed squared over vehicle-time (m^2/s)",
    "lat_sum": "integral of lateral speed over vehicle-time (m), + is left",
    "headway_sum": "integral of the capped time headway over vehicle-time (s^2)",
    "lc_out_left": "lane changes out of the node's lane to the left (count)",
    "lc_out_right": "lane changes out of the node's lane to the right (count)",
    "lc_in": "lane changes into the node's lane (count)",
    "gap_count": "lane changes and entries with an accepted gap (count)",
    "gap_sum": "sum of the accepted gaps (s)",
    "gap_min": "smallest accepted gap (s), GAP_CAP where none",
    "entries": "minor-link junction entries leaving the node (count)",
    "non_yield": "of those, entries without a stop (count)",
}


@dataclass
class Snapshot:
    """All vehicles at one instant; ``dt`` is the time this snapshot stands for."""

    dt: float
    ids: list[str]
    lanes: list[str]
    pos: np.ndarray
    speed: np.ndarray
    angle: np.ndarray  # SUMO degrees, clockwise from north


def first_bad_value(pos, speed, angle) -> tuple[str, int, str] | None:
    """(attribute, vehicle index, rule) of the first position or angle that is not finite
    or speed not finite and >= 0; None when all hold. NaN would spread over every sum."""
    for name, values, lo in (("pos", pos, None), ("speed", speed, 0.0), ("angle", angle, None)):
        bad = ~np.isfinite(values) if lo is None else ~(np.isfinite(values) & (values >= lo))
        if bad.any():
            return name, int(np.flatnonzero(bad)[0]), "finite" if lo is None else "finite and >= 0"
    return None


def _check_snapshot(dt: float, ids, pos, speed, angle) -> None:
    """A backstop for any source of snapshots (FCD files are checked with their lines)."""
    if not (math.isfinite(dt) and dt > 0):
        raise DLEError(f"snapshot time step must be finite and > 0, got {dt!r}")
    bad = first_bad_value(pos, speed, angle)
    if bad:
        name, i, rule = bad
        value = {"pos": pos, "speed": speed, "angle": angle}[name][i]
        raise DLEError(f"vehicle '{ids[i]}': {name} must be {rule}, got {float(value)!r}")


class _NetTables:
    """What the event rules need from the net, per lane index of the graph."""

    def __init__(self, net_file, graph: LaneGraph):
        net = sumolib.net.readNet(str(net_file), withInternal=True)
        index = graph.lanes_by_id
        n = len(graph.lane_ids)
        self.edge = np.full(n, -1, dtype=np.int64)  # -1 for internal lanes
        self.side = np.zeros(n, dtype=np.int64)  # lane index on its edge
        self.length = np.zeros(n)
        self.successors: list[list[int]] = [[] for _ in range(n)]
        self.predecessors: list[list[int]] = [[] for _ in range(n)]
        self.approach = np.zeros(n, dtype=bool)  # has a minor link at its end
        self.minor: dict[tuple[int, int], np.ndarray] = {}  # (from, to) -> foe approach lanes
        edge_ids: dict[str, int] = {}
        for lane_id, i in index.items():
            lane = net.getLane(lane_id)
            edge = lane.getEdge()
            if edge.getFunction() != "internal":
                self.edge[i] = edge_ids.setdefault(edge.getID(), len(edge_ids))
            self.side[i] = lane.getIndex()
            self.length[i] = lane.getLength()
            for conn in lane.getOutgoing():
                via = conn.getViaLaneID()
                nxt = via if via and via in index else conn.getToLane().getID()
                if nxt in index:
                    self.successors[i].append(index[nxt])
                    self.predecessors[index[nxt]].append(i)
        for node in net.getNodes():
            connections = node.getConnections()
            for conn in connections:
                if conn.getState() not in MINOR_STATES:
                    continue
                src = index.get(conn.getFromLane().getID())
                if src is None:
                    continue
                foes = sorted(
                    {
                        index[other.getFromLane().getID()]
                        for other in connections
                        if other is not conn
                        and other.getFromLane().getID() in index
                        and node.forbids(other, conn)
                    }
                )
                foe_lanes = np.array(foes, dtype=np.int64)
                self.approach[src] = True
                for target in (conn.getViaLaneID(), conn.getToLane().getID()):
                    if target and target in index:
                        self.minor[(src, index[target])] = foe_lanes


class Aggregator:
    """Accumulates snapshots of one or more runs into per-node sums."""

    def __init__(self, net_file, graph: LaneGraph):
        self.graph = graph
        self.net = _NetTables(net_file, graph)
        self._lookup = graph.lanes_by_id
        n = graph.n_nodes
        self.sums = {name: np.zeros(n) for name in SUMS}
        self.sums["gap_min"][:] = GAP_CAP
        self.vehicle_seconds = 0.0
        self.snapshots = 0
        self.new_run()

    def new_run(self) -> None:
        """Forgets the vehicles of the previous run (their ids may come back)."""
        self._state: dict[str, tuple[int, int, bool]] = {}

    # -- one snapshot ----------------------------------------------------------------
    def add(self, snap: Snapshot) -> None:
        g, net, s = self.graph, self.net, self.sums
        lane = np.fromiter((self._lookup.get(x, -1) for x in snap.lanes), np.int64, len(snap.lanes))
        keep = lane >= 0
        if not keep.all():
            lane = lane[keep]
            ids = [v for v, k in zip(snap.ids, keep, strict=True) if k]
            pos, speed, angle = snap.pos[keep], snap.speed[keep], snap.angle[keep]
        else:
            ids, pos, speed, angle = snap.ids, snap.pos, snap.speed, snap.angle
        self.snapshots += 1
        if not len(lane):
            self._state = {}
            return
        _check_snapshot(snap.dt, ids, pos, speed, angle)
        dt = snap.dt
        k = np.floor(pos / g.lane_spacing[lane] + 0.5).astype(np.int64)
        node = g.lane_first[lane] + np.clip(k, 0, g.lane_count[lane] - 1)
        heading = np.pi / 2 - np.radians(angle)
        lat = speed * np.sin(heading - g.heading[node])
        order = self._index_lanes(lane, pos)
        headway = self._headways(order, lane, pos, speed)
        n = g.n_nodes
        for name, weight in (
            ("time", None),
            ("distance", speed),
            ("speed_sum", speed),
            ("speed_sq_sum", speed * speed),
            ("lat_sum", lat),
            ("headway_sum", headway),
        ):
            s[name] += np.bincount(node, weight, minlength=n) * dt
        self.vehicle_seconds += dt * len(lane)

        old = self._state
        new: dict[str, tuple[int, int, bool]] = {}
        approach, length = net.approach, net.length
        for i, vid in enumerate(ids):
            li, ni = int(lane[i]), int(node[i])
            prev = old.get(vid)
            stopped = False
            if prev is not None:
                pli, pni, stopped = prev
                if pli != li:
                    self._transition(pli, pni, stopped, li, ni, pos[i], i, order, lane, pos, speed)
                    stopped = False
            if approach[li] and speed[i] < STOP_SPEED and length[li] - pos[i] <= STOP_ZONE:
                stopped = True
            new[vid] = (li, ni, stopped)
        self._state = new

    def _transition(self, pli, pni, stopped, li, ni, p, me, order, lane, pos, speed) -> None:
        net, s = self.net, self.sums
        if net.edge[pli] >= 0 and net.edge[pli] == net.edge[li]:
            if net.side[li] > net.side[pli]:
                s["lc_out_left"][pni] += 1
            else:
                s["lc_out_right"][pni] += 1
            s["lc_in"][ni] += 1
            self._gap(ni, self._follower_gap(li, p, me, order, lane, pos, speed))
            return
        foes = net.minor.get((pli, li))
        if foes is None:
            return
        s["entries"][pni] += 1
        if not stopped:
            s["non_yield"][pni] += 1
        self._gap(pni, self._foe_gap(foes, order, pos, speed))

    def _gap(self, node: int, gap: float) -> None:
        s = self.sums
        s["gap_count"][node] += 1
        s["gap_sum"][node] += gap
        s["gap_min"][node] = min(s["gap_min"][node], gap)

    # -- neighbours within one snapshot --------------------------------------------------
    @staticmethod
    def _index_lanes(lane, pos) -> dict[int, np.ndarray]:
        """Vehicle indices per lane, ordered by position (rear first)."""
        order = np.lexsort((pos, lane))
        sorted_lanes = lane[order]
        cuts = [0, *(np.flatnonzero(sorted_lanes[1:] != sorted_lanes[:-1]) + 1), len(order)]
        return {int(sorted_lanes[a]): order[a:b] for a, b in zip(cuts, cuts[1:], strict=False)}

    def _headways(self, order, lane, pos, speed) -> np.ndarray:
        """Time headway to the leader (same lane, else up to two lanes on), capped."""
        headway = np.full(len(lane), GAP_CAP)
        ranked = np.lexsort((pos, lane))
        follower, leader = ranked[:-1], ranked[1:]
        same = lane[follower] == lane[leader]
        follower, leader = follower[same], leader[same]
        headway[follower] = (pos[leader] - pos[follower]) / np.maximum(speed[follower], MIN_SPEED)
        length = self.net.length
        for li, members in order.items():
            front = members[-1]
            v = max(speed[front], MIN_SPEED)
            dist = self._nearest(li, length[li] - pos[front], GAP_CAP * v, order, pos, True)
            headway[front] = dist / v
        return np.minimum(headway, GAP_CAP)

    def _nearest(self, li, dist, reach, order, pos, downstream, hops=2) -> float:
        """Distance to the nearest vehicle on the lanes after (or before) lane li."""
        best = math.inf
        if dist > reach or hops == 0:
            return best
        lanes = self.net.successors[li] if downstream else self.net.predecessors[li]
        for nxt in lanes:
            members = order.get(nxt)
            if members is not None:
                d = dist + (
                    pos[members[0]] if downstream else self.net.length[nxt] - pos[members[-1]]
                )
            else:
                d = self._nearest(
                    nxt, dist + self.net.length[nxt], reach, order, pos, downstream, hops - 1
                )
            best = min(best, d)
        return best

    def _follower_gap(self, li, p, me, order, lane, pos, speed) -> float:
        members = order[li]
        behind = members[pos[members] < p]
        behind = behind[behind != me]
        if len(behind):
            f = behind[-1]
            return min((p - pos[f]) / max(speed[f], MIN_SPEED), GAP_CAP)
        best = GAP_CAP
        for pred in self.net.predecessors[li]:
            ms = order.get(pred)
            if ms is not None:
                f = ms[-1]
                d = p + self.net.length[pred] - pos[f]
                best = min(best, d / max(speed[f], MIN_SPEED))
        return best

    def _foe_gap(self, foes, order, pos, speed) -> float:
        best = GAP_CAP
        for foe in foes:
            ms = order.get(int(foe))
            if ms is not None:
                f = ms[-1]
                best = min(best, (self.net.length[foe] - pos[f]) / max(speed[f], MIN_SPEED))
        return best
