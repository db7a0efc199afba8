"""The ego route as one polyline, so that any vehicle near it has a position along it.

A space-time diagram needs the ego and the vehicles around it on one axis, the one the
region's conflict zone is given in; SUMO's own route distance exists only for vehicles on
the ego's route, so the others (a side-road car at the junction mouth, a ramp car) are
projected onto the route's centre line.
"""

from __future__ import annotations

import numpy as np


class RouteLine:
    def __init__(self, points: np.ndarray):
        points = np.asarray(points, dtype=float)
        keep = np.r_[True, np.any(np.diff(points, axis=0) != 0, axis=1)]
        self.points = points[keep]
        seg = np.diff(self.points, axis=0)
        self._seg = seg
        self._len = np.hypot(seg[:, 0], seg[:, 1])
        self._start = np.r_[0.0, np.cumsum(self._len)[:-1]]
        self.length = float(self._len.sum())

    @classmethod
    def from_net(cls, net, route: list[str] | tuple[str, ...]) -> RouteLine:
        """The rightmost lane's centre line of each route edge, joined straight across the
        junctions (a junction's internal lane is a few metres: the error is that small)."""
        points = [p for edge in route for p in net.getEdge(edge).getLanes()[0].getShape()]
        return cls(np.array(points))

    def project(self, xy) -> tuple[np.ndarray, np.ndarray]:
        """(s, d) of each point: metres along the line from its start, and signed metres
        off it (+ left of the direction of travel)."""
        xy = np.atleast_2d(np.asarray(xy, dtype=float))
        rel = xy[:, None, :] - self.points[None, :-1, :]  # (n, segments, 2)
        t = np.einsum("nsk,sk->ns", rel, self._seg) / np.maximum(self._len**2, 1e-12)
        t = np.clip(t, 0.0, 1.0)
        foot = self.points[None, :-1, :] + t[..., None] * self._seg[None]
        dist = np.hypot(*(xy[:, None, :] - foot).transpose(2, 0, 1))
        best = np.argmin(dist, axis=1)
        rows = np.arange(len(xy))
        s = self._start[best] + t[rows, best] * self._len[best]
        seg, r = self._seg[best], rel[rows, best]
        side = np.sign(seg[:, 0] * r[:, 1] - seg[:, 1] * r[:, 0])
        return s, dist[rows, best] * np.where(side == 0, 1.0, side)
