"""The lane-node graph of a SUMO net, read with sumolib (paper Sec. IV-B, docs/method.md §5).

Lane nodes lie on every lane's centre line (internal junction lanes included), spaced
half the distance driven in one second at the lane's speed limit. Each node links to its
predecessor, across junction connections too. Works on any SUMO net, not only the
shipped ones: nothing here is (n, n), and the lane coordinate system's offsets along the
graph are walked per reference node when first needed (``lcs.py``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType

import numpy as np
import sumolib
from sumolib.geomhelper import positionAtShapeOffset, rotationAtShapeOffset

from dle_sumo.errors import DLEError
from dle_sumo.road.lcs import LCS_RADIUS, LcsRows, lcs_links

__all__ = ["LCS_RADIUS", "NODE_TIME_SPACING", "LaneGraph", "build_lane_graph"]

NODE_TIME_SPACING = 0.5  # s: nodes lie half the distance driven in 1 s apart


@dataclass
class LaneGraph:
    lane_ids: list[str]
    lane_first: np.ndarray  # (lanes,) index of each lane's first node
    lane_count: np.ndarray  # (lanes,) nodes on each lane
    lane_spacing: np.ndarray  # (lanes,) m between nodes on each lane
    lane_length: np.ndarray  # (lanes,) m
    position: np.ndarray  # (n, 2) m
    heading: np.ndarray  # (n,) rad, mathematical (0 = east, counter-clockwise)
    lane: np.ndarray  # (n,) index into lane_ids
    offset: np.ndarray  # (n,) m along the lane
    speed_limit: np.ndarray  # (n,) m/s
    width: np.ndarray  # (n,) m
    edges: np.ndarray  # (e, 2) predecessor -> successor node indices
    successor: np.ndarray  # (n,) first successor node, -1 at a dead end
    lcs: LcsRows = field(repr=False)  # offsets along the graph, per reference node
    lanes_by_id: MappingProxyType = field(repr=False)  # lane id -> index into lane_ids

    def __post_init__(self):
        # lane id -> (first node, spacing, last index on the lane) as Python numbers:
        # node_at runs for every vehicle at every decision, and numpy scalars are slow
        self._nodes_of_lane = {
            lane_id: (int(first), float(spacing), int(count) - 1)
            for lane_id, first, spacing, count in zip(
                self.lane_ids, self.lane_first, self.lane_spacing, self.lane_count, strict=True
            )
        }

    @property
    def n_nodes(self) -> int:
        return len(self.offset)

    def lane_index(self, lane_id: str) -> int:
        return self.lanes_by_id[lane_id]

    def lcs_at(self, ref: int, nodes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """s (+ downstream) and l (+ left) of ``nodes`` from ``ref`` along the graph, NaN
        where the LCS does not reach (opposite lanes, beyond LCS_RADIUS)."""
        return self.lcs.at(ref, np.asarray(nodes))

    def node_at(self, lane_id: str, lane_pos: float) -> int:
        """The lane node nearest a position on a lane (the vehicle's reference node)."""
        first, spacing, last = self._nodes_of_lane[lane_id]
        return first + min(max(int(lane_pos / spacing + 0.5), 0), last)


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
    nodes = _lane_nodes(lanes)
    first_a = np.array(nodes["first"])
    count_a = np.array(nodes["count"])
    index = {lane_id: i for i, lane_id in enumerate(lane_ids)}
    edges_a = _node_edges(lanes, index, first_a, count_a)
    n = len(nodes["offset"])
    successor = np.full(n, -1, dtype=np.int64)
    heads, first_listed = np.unique(edges_a[:, 0], return_index=True)
    successor[heads] = edges_a[first_listed, 1]  # the first listed successor wins
    offsets = np.array(nodes["offset"])
    lane_a = np.array(nodes["lane"], dtype=np.int64)
    position = np.array(nodes["position"])
    length = np.array([lane.getLength() for lane in lanes])
    links = lcs_links(lanes, index, lane_a, first_a, count_a, offsets, edges_a, length)
    return LaneGraph(
        lane_ids=lane_ids,
        lane_first=first_a,
        lane_count=count_a,
        lane_spacing=np.array(nodes["spacing"]),
        lane_length=length,
        position=position,
        heading=np.array(nodes["heading"]),
        lane=lane_a,
        offset=offsets,
        speed_limit=np.array(nodes["speed_limit"]),
        width=np.array(nodes["width"]),
        edges=edges_a,
        successor=successor,
        lcs=LcsRows(links, position),
        lanes_by_id=MappingProxyType(index),
    )


def _lane_nodes(lanes) -> dict[str, list]:
    """Each lane cut into nodes NODE_TIME_SPACING s of its speed limit apart: per lane its
    first node, node count and spacing; per node its position, heading, lane, offset along
    the lane, speed limit and width."""
    out: dict[str, list] = {key: [] for key in (
        "first", "count", "spacing", "position", "heading", "lane", "offset", "speed_limit",
        "width",
    )}  # fmt: skip
    for i, lane in enumerate(lanes):
        shape = _clean_shape(lane.getShape())
        length = lane.getLength()
        shape_len = sum(math.dist(a, b) for a, b in zip(shape, shape[1:], strict=False))
        scale = shape_len / length if length > 0 else 1.0
        step = max(NODE_TIME_SPACING * lane.getSpeed(), 0.5)
        n = max(1, int(math.ceil(length / step - 1e-9)))
        out["first"].append(len(out["offset"]))
        out["count"].append(n)
        out["spacing"].append(step)
        for k in range(n):
            o = k * step
            at = min(o * scale, shape_len - 1e-6)
            out["position"].append(positionAtShapeOffset(shape, at))
            angle = rotationAtShapeOffset(shape, at)
            if angle is None:  # a degenerate shape: take its last segment
                (x0, y0), (x1, y1) = shape[-2], shape[-1]
                angle = math.atan2(y1 - y0, x1 - x0)
            out["heading"].append(angle)
            out["lane"].append(i)
            out["offset"].append(o)
            out["speed_limit"].append(lane.getSpeed())
            out["width"].append(lane.getWidth())
    return out


def _node_edges(lanes, index: dict[str, int], first: np.ndarray, count: np.ndarray) -> np.ndarray:
    """The directed (from, to) node links: along each lane, and from a lane's last node to
    the first of each lane it connects to (through the junction's internal lane)."""
    last = first + count - 1
    edges: list[tuple[int, int]] = []
    for i in range(len(lanes)):
        edges.extend((first[i] + k - 1, first[i] + k) for k in range(1, count[i]))
    for i, lane in enumerate(lanes):
        for conn in lane.getOutgoing():
            via = conn.getViaLaneID()
            target = via if via and via in index else conn.getToLane().getID()
            if target in index:
                edges.append((int(last[i]), int(first[index[target]])))
    return np.array(sorted(set(edges)), dtype=np.int64).reshape(-1, 2)


def _clean_shape(shape):
    """Drops repeated points (internal lanes have them) so every segment has a length."""
    clean = [shape[0]]
    for point in shape[1:]:
        if math.dist(point, clean[-1]) > 1e-6:
            clean.append(point)
    if len(clean) == 1:
        clean.append((clean[0][0] + 1e-3, clean[0][1]))
    return clean
