"""An ``rgb_array`` frame of the scene: lane nodes, the ego (red) and its neighbours (blue)."""

from __future__ import annotations

import math

import numpy as np

from dle_sumo.env.observation import VehicleState
from dle_sumo.road.lane_graph import LaneGraph

VIEW = 120.0  # m shown ahead of and behind the ego


def draw_scene(graph: LaneGraph, ego: VehicleState, others: list[VehicleState]) -> np.ndarray:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6, 3), dpi=80)
    canvas = FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    x, y = ego.position
    near = np.abs(graph.position - np.array([x, y])).max(axis=1) < VIEW
    ax.scatter(graph.position[near, 0], graph.position[near, 1], s=2, c="0.6")
    for a, b in graph.edges:
        if near[a] and near[b]:
            ax.plot(*zip(graph.position[a], graph.position[b], strict=True), c="0.8", lw=0.5)
    for vehicle, colour in [(ego, "tab:red"), *((o, "tab:blue") for o in others)]:
        vx, vy = vehicle.position
        dx, dy = 2.5 * math.cos(vehicle.heading), 2.5 * math.sin(vehicle.heading)
        ax.plot([vx - dx, vx], [vy - dy, vy], c=colour, lw=4, solid_capstyle="butt")
    ax.set_xlim(x - VIEW, x + VIEW)
    ax.set_ylim(y - VIEW / 4, y + VIEW / 4)
    ax.set_aspect("equal")
    ax.set_axis_off()
    fig.tight_layout(pad=0)
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[..., :3].copy()
