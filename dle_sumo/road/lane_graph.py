"""The lane-node graph of a SUMO net, read with sumolib (paper Sec. IV-B, method.md §5).

Lane nodes lie on every lane's centre line (internal junction lanes included), spaced
half the distance driven in one second at the lane's speed limit. Each node links to its
predecessor, across junction connections too. Works on any SUMO net, not only the
shipped ones.

The lane coordinate system (LCS) needs distances *along* the graph: ``s_between`` and
``l_between`` hold, for every pair of nodes within ``LCS_RADIUS`` of each other along the
graph, the signed longitudinal distance (+ downstream) and the lateral offset (+ left),
found once by a breadth-first walk over successor, predecessor and side-by-side links.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import sumolib
from sumolib.geomhelper import positionAtShapeOffset, rotationAtShapeOffset

from dle_sumo.errors import DLEError

NODE_TIME_SPACING = 0.5  # s: nodes lie half the distance driven in 1 s apart
LCS_RADIUS = 300.0  # m: the LCS is defined this far along the graph from a node


@dataclass
class LaneGraph:
    lane_ids: list[str]
    lane_first: np.ndarray  # (lanes,) index of each lane's first node
    lane_count: np.ndarray  # (lanes,) nodes on each lane
    lane_spacing: np.ndarray  # (lanes,) m between nodes on each lane
    position: np.ndarray  # (n, 2) m
    heading: np.ndarray  # (n,) rad, mathematical (0 = east, counter-clockwise)
    lane: np.ndarray  # (n,) index into lane_ids
    offset: np.ndarray  # (n,) m along the lane
    speed_limit: np.ndarray  # (n,) m/s
    width: np.ndarray  # (n,) m
    edges: np.ndarray  # (e, 2) predecessor -> successor node indices
    successor: np.ndarray  # (n,) first successor node, -1 at a dead end
    s_between: np.ndarray  # (n, n) float32, NaN where unrelated
    l_between: np.ndarray  # (n, n) float32, NaN where unrelated

    @property
    def n_nodes(self) -> int:
        return len(self.offset)

    def lane_index(self, lane_id: str) -> int:
        return self._lane_lookup[lane_id]

    def __post_init__(self) -> None:
        self._lane_lookup = {lane_id: i for i, lane_id in enumerate(self.lane_ids)}

    def node_at(self, lane_id: str, lane_pos: float) -> int:
        """The lane node nearest a position on a lane (the vehicle's reference node)."""
        i = self._lane_lookup[lane_id]
        k = int(lane_pos / self.lane_spacing[i] + 0.5)
        return int(self.lane_first[i] + min(max(k, 0), self.lane_count[i] - 1))


def _read_net(net_file: Path):
    if not Path(net_file).is_file():
        raise DLEError(f"{net_file}: net file does not exist")
    try:
        return sumolib.net.readNet(str(net_file), withInternal=True)
    except Exception as exc:  # sumolib raises bare SAX/XML errors
        raise DLEError(f"{net_file}: cannot read SUMO net ({exc})") from None


def build_lane_graph(net_file: str | Path) -> LaneGraph:
    net = _read_net(Path(net_file))
    lanes = [lane for edge in net.getEdges(withInternal=True) for lane in edge.getLanes()]
    if not lanes:
        raise DLEError(f"{net_file}: net has no lanes")
    lane_ids = [lane.getID() for lane in lanes]
    first, count, spacing = [], [], []
    pos, head, lane_of, off, vmax, width = [], [], [], [], [], []
    for i, lane in enumerate(lanes):
        shape = _clean_shape(lane.getShape())
        length = lane.getLength()
        shape_len = sum(math.dist(a, b) for a, b in zip(shape, shape[1:], strict=False))
        scale = shape_len / length if length > 0 else 1.0
        step = max(NODE_TIME_SPACING * lane.getSpeed(), 0.5)
        n = max(1, int(math.ceil(length / step - 1e-9)))
        first.append(len(off))
        count.append(n)
        spacing.append(step)
        for k in range(n):
            o = k * step
            at = min(o * scale, shape_len - 1e-6)
            pos.append(positionAtShapeOffset(shape, at))
            angle = rotationAtShapeOffset(shape, at)
            if angle is None:  # a degenerate shape: take its last segment
                (x0, y0), (x1, y1) = shape[-2], shape[-1]
                angle = math.atan2(y1 - y0, x1 - x0)
            head.append(angle)
            lane_of.append(i)
            off.append(o)
            vmax.append(lane.getSpeed())
            width.append(lane.getWidth())
    first_a = np.array(first)
    count_a = np.array(count)
    last = first_a + count_a - 1
    index = {lane_id: i for i, lane_id in enumerate(lane_ids)}

    edges: list[tuple[int, int]] = []
    for i in range(len(lanes)):
        edges.extend((first_a[i] + k - 1, first_a[i] + k) for k in range(1, count_a[i]))
    for i, lane in enumerate(lanes):
        for conn in lane.getOutgoing():
            via = conn.getViaLaneID()
            target = via if via and via in index else conn.getToLane().getID()
            if target in index:
                edges.append((int(last[i]), int(first_a[index[target]])))
    edges_a = np.array(sorted(set(edges)), dtype=np.int64).reshape(-1, 2)

    n = len(off)
    successor = np.full(n, -1, dtype=np.int64)
    for a, b in edges_a[::-1]:
        successor[a] = b  # the first listed successor wins
    offsets = np.array(off)
    s_between, l_between = _lcs_tables(lanes, index, first_a, count_a, offsets, edges_a, width)
    return LaneGraph(
        lane_ids=lane_ids,
        lane_first=first_a,
        lane_count=count_a,
        lane_spacing=np.array(spacing),
        position=np.array(pos),
        heading=np.array(head),
        lane=np.array(lane_of),
        offset=offsets,
        speed_limit=np.array(vmax),
        width=np.array(width),
        edges=edges_a,
        successor=successor,
        s_between=s_between,
        l_between=l_between,
    )


def _lcs_tables(lanes, index, first, count, offsets, edges, width):
    """Signed along-graph (s) and lateral (l) offsets between nodes, by breadth-first walk."""
    n = len(offsets)
    links: list[list[tuple[int, float, float]]] = [[] for _ in range(n)]
    for a, b in edges:
        gap = (
            offsets[b] - offsets[a]
            if _same_lane(a, b, first, count)
            else _lane_gap(a, lanes, first, count, offsets)
        )
        links[a].append((b, gap, 0.0))
        links[b].append((a, -gap, 0.0))
    for lane in lanes:
        edge = lane.getEdge()
        left = next((x for x in edge.getLanes() if x.getIndex() == lane.getIndex() + 1), None)
        if left is None:
            continue
        i, j = index[lane.getID()], index[left.getID()]
        lateral = (lane.getWidth() + left.getWidth()) / 2
        for k in range(count[i]):
            a = first[i] + k
            b = first[j] + int(
                np.argmin(np.abs(offsets[first[j] : first[j] + count[j]] - offsets[a]))
            )
            ds = offsets[b] - offsets[a]
            links[a].append((b, ds, lateral))
            links[b].append((a, -ds, -lateral))
    s_tab = np.full((n, n), np.nan, dtype=np.float32)
    l_tab = np.full((n, n), np.nan, dtype=np.float32)
    for src in range(n):
        s_row = s_tab[src]
        l_row = l_tab[src]
        s_row[src] = 0.0
        l_row[src] = 0.0
        queue = deque([src])
        while queue:
            a = queue.popleft()
            sa, la = s_row[a], l_row[a]
            for b, ds, dl in links[a]:
                if np.isnan(s_row[b]) and abs(sa + ds) <= LCS_RADIUS:
                    s_row[b] = sa + ds
                    l_row[b] = la + dl
                    queue.append(b)
    return s_tab, l_tab


def _clean_shape(shape):
    """Drops repeated points (internal lanes have them) so every segment has a length."""
    clean = [shape[0]]
    for point in shape[1:]:
        if math.dist(point, clean[-1]) > 1e-6:
            clean.append(point)
    if len(clean) == 1:
        clean.append((clean[0][0] + 1e-3, clean[0][1]))
    return clean


def _same_lane(a: int, b: int, first, count) -> bool:
    lane = np.searchsorted(first, a, side="right") - 1
    return first[lane] <= b < first[lane] + count[lane]


def _lane_gap(a, lanes, first, count, offsets) -> float:
    """Distance from node a (the last of its lane) to the start of the next lane."""
    lane = np.searchsorted(first, a, side="right") - 1
    return float(lanes[lane].getLength() - offsets[a])
