"""Offsets along the lane graph from a reference node: the lane coordinate system (LCS).

The observation reads, for the ego's reference node n^r_0, the signed longitudinal
distance s (+ downstream) and lateral offset l (+ left) of lane nodes along the graph.
A row of them is walked when a reference node is first needed and kept in a bounded
cache, so memory grows with the neighbourhood, never with the net (an (n, n) table of a
35,000-node city net is 9.8 GB).

The walk is breadth-first over successor, predecessor and side-by-side links, the first
node to reach another giving its offsets. It keeps |s| <= LCS_RADIUS and, so that it stays
local on a city grid (where forward-back zigzags through junctions would cross the whole
net without |s| ever passing the radius), never enters a node more than LCS_RADIUS away
in a straight line. Sums are rounded to float32 at every node, with junction steps and
lateral steps rounded to float32 before the add, as numpy did in the dense tables this
replaces: the offsets within the radius are those tables' to the bit
(tests/test_lcs_reference.py).

The walk is a plain queue over per-node step tuples: 1.8 ms a row (median, about 1,750
nodes) on a 158 lane-km grid of 29,000 nodes (``dle-sumo bench graph``). scipy's csgraph
was not used: its searches cannot stop on the path-dependent |s| bound, and its shortest
paths would sum the offsets along other paths (other values, other float32 bits).
"""

from __future__ import annotations

from array import array
from collections import OrderedDict, deque
from dataclasses import dataclass

import numpy as np

LCS_RADIUS = 300.0  # m: the LCS reaches this far, along the graph and in a straight line
ROW_CACHE = 2048  # reference nodes whose rows are kept (a city row: ~2,000 nodes, 24 kB)


@dataclass(frozen=True)
class LcsLinks:
    """Every walkable step, grouped by the node it starts from (CSR), in walk order."""

    start: np.ndarray  # (n + 1,) node a's steps are start[a]:start[a + 1]
    target: np.ndarray  # (m,) node reached
    ds: np.ndarray  # (m,) along-graph step, m
    dl: np.ndarray  # (m,) lateral step, m (already float32-valued)
    rounded: np.ndarray  # (m,) bool: ds is float32-valued, the sum is checked rounded


def lcs_links(lanes, index, lane_of, first, count, offsets, edges, length) -> LcsLinks:
    """The steps of the walk from the graph's links and each lane's left neighbour.

    ``lanes`` are sumolib lanes in graph order, ``index`` the graph's lane id -> index,
    ``lane_of`` each node's lane index, ``length`` each lane's. The order of the steps
    decides which path reaches a node first, so it is the dense tables' order: each link
    forwards then backwards, links in order, then side links by lane and node."""
    a, b = edges[:, 0], edges[:, 1]
    same = lane_of[a] == lane_of[b]
    gap = np.where(same, offsets[b] - offsets[a], length[lane_of[a]] - offsets[a])
    # a junction step: numpy added a Python float to a float32 sum in float32
    gap = np.where(same, gap, gap.astype(np.float32).astype(np.float64))
    owner = [np.stack([a, b], 1).ravel()]
    target = [np.stack([b, a], 1).ravel()]
    ds = [np.stack([gap, -gap], 1).ravel()]
    dl = [np.zeros(2 * len(a))]
    rounded = [np.repeat(~same, 2)]
    for i, lane in enumerate(lanes):
        edge = lane.getEdge()
        left = next((x for x in edge.getLanes() if x.getIndex() == lane.getIndex() + 1), None)
        if left is None:
            continue
        j = index[left.getID()]
        mine = first[i] + np.arange(count[i])
        theirs = offsets[first[j] : first[j] + count[j]]
        near = first[j] + np.abs(theirs[None, :] - offsets[mine][:, None]).argmin(axis=1)
        step = offsets[near] - offsets[mine]
        lateral = float(np.float32((lane.getWidth() + left.getWidth()) / 2))
        owner.append(np.stack([mine, near], 1).ravel())
        target.append(np.stack([near, mine], 1).ravel())
        ds.append(np.stack([step, -step], 1).ravel())
        dl.append(np.tile([lateral, -lateral], len(mine)))
        rounded.append(np.zeros(2 * len(mine), dtype=bool))
    owner_a = np.concatenate(owner).astype(np.int64)
    order = np.argsort(owner_a, kind="stable")
    start = np.zeros(len(offsets) + 1, dtype=np.int64)
    np.cumsum(np.bincount(owner_a, minlength=len(offsets)), out=start[1:])
    return LcsLinks(
        start=start,
        target=np.concatenate(target).astype(np.int64)[order],
        ds=np.concatenate(ds)[order],
        dl=np.concatenate(dl)[order],
        rounded=np.concatenate(rounded)[order],
    )


class LcsRows:
    """The LCS rows of one graph, walked on first use and cached (least recently used out)."""

    def __init__(self, links: LcsLinks, position: np.ndarray, cache: int = ROW_CACHE):
        self.links = links
        self.position = position
        self.cache = cache
        self.n_steps = len(links.target)
        self._rows: OrderedDict[int, tuple[np.ndarray, np.ndarray, np.ndarray]] = OrderedDict()
        target, ds = links.target.tolist(), links.ds.tolist()
        dl, rounded = links.dl.tolist(), links.rounded.tolist()
        bounds = links.start.tolist()
        self._steps = [
            tuple(zip(target[i:j], ds[i:j], dl[i:j], rounded[i:j], strict=True))
            for i, j in zip(bounds, bounds[1:], strict=False)
        ]

    def row(self, ref: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(nodes ascending, s, l) of the nodes the LCS of ``ref`` reaches."""
        found = self._rows.get(ref)
        if found is not None:
            self._rows.move_to_end(ref)
            return found
        found = self._walk(ref)
        self._rows[ref] = found
        if len(self._rows) > self.cache:
            self._rows.popitem(last=False)
        return found

    def at(self, ref: int, nodes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """s and l of ``nodes`` relative to ``ref``, NaN where the LCS does not reach."""
        reached, s, lat = self.row(ref)
        k = np.minimum(np.searchsorted(reached, nodes), len(reached) - 1)
        hit = reached[k] == nodes
        return np.where(hit, s[k], np.nan), np.where(hit, lat[k], np.nan)

    def _walk(self, ref: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        p = self.position
        d2 = (p[:, 0] - p[ref, 0]) ** 2 + (p[:, 1] - p[ref, 1]) ** 2
        near = set(np.flatnonzero(d2 <= LCS_RADIUS * LCS_RADIUS).tolist())
        s_of, l_of = {ref: 0.0}, {ref: 0.0}
        f32 = array("f", [0.0])  # stores a float as float32: the rounding the tables had
        steps = self._steps
        queue = deque([ref])
        while queue:
            a = queue.popleft()
            sa, la = s_of[a], l_of[a]
            for b, ds, dl, rounded in steps[a]:
                if b in s_of or b not in near:
                    continue
                f32[0] = sa + ds
                if abs(f32[0] if rounded else sa + ds) > LCS_RADIUS:
                    continue
                s_of[b] = f32[0]
                f32[0] = la + dl
                l_of[b] = f32[0]
                queue.append(b)
        nodes = np.fromiter(s_of, np.int64, len(s_of))
        order = np.argsort(nodes)
        s = np.fromiter(s_of.values(), np.float32, len(s_of))[order]
        lat = np.fromiter(l_of.values(), np.float32, len(l_of))[order]
        return nodes[order], s, lat
