"""Drawing a ``Scene``: the roads around the ego, every vehicle coloured by where it came
from, the ego's decision and speed, and a collision marked.

``draw_on`` draws into any matplotlib axes (the case-study figure's snapshots);
``draw_scene`` makes the env's ``rgb_array`` frame with it, so a video and a figure show
one drawing.
"""

from __future__ import annotations

import math

import numpy as np

from dle_sumo.env.scene import Scene
from dle_sumo.road.lane_graph import LaneGraph

VIEW = 120.0  # m shown on each side of the ego
FRAME_INCHES, FRAME_DPI = (8.0, 3.0), 100  # 800 x 300 px: even sides, as mp4 encoders want
COLOURS = {"ego": "tab:red", "main": "tab:blue", "joining": "tab:orange", "crossing": "tab:green"}
UNKNOWN_COLOUR = "0.45"
LANE_FILL = 0.88  # share of a lane's width drawn: the white rest shows the lanes apart
CAR_LENGTH, CAR_WIDTH = 4.5, 1.9  # m, the drawn box (SUMO's position is the front bumper)


def caption(scene: Scene) -> str:
    action = scene.action or "start"
    return (
        f"{scene.region}  t = {scene.step} s  decision: {action}  "
        f"speed {scene.ego.speed * 3.6:.0f} km/h (target {scene.target_speed * 3.6:.0f})"
    )


def draw_on(ax, graph: LaneGraph, scene: Scene, view: float = VIEW, text: bool = True) -> None:
    """The scene in ``ax``, ``view`` m either side of the ego, at equal scale."""
    from matplotlib.collections import LineCollection
    from matplotlib.patches import Polygon

    ex, ey = scene.ego.x, scene.ego.y
    half_height = view * _aspect(ax)
    ax.set_xlim(ex - view, ex + view)
    ax.set_ylim(ey - half_height, ey + half_height)
    ax.set_aspect("equal")
    ax.set_axis_off()
    # lanes as their own width: points per metre from the axes' size on the figure
    width_in = ax.get_position().width * ax.figure.get_figwidth()
    points_per_m = width_in * 72.0 / (2.0 * view)
    pos = graph.position
    near = np.abs(pos - np.array([ex, ey])).max(axis=1) < 1.5 * view
    links = graph.edges[near[graph.edges[:, 0]] | near[graph.edges[:, 1]]]
    ax.add_collection(
        LineCollection(
            pos[links], colors="0.85", capstyle="round", zorder=1,
            linewidths=np.maximum(0.5, LANE_FILL * graph.width[links[:, 0]] * points_per_m),
        )
    )  # fmt: skip
    for vehicle in scene.vehicles:
        c, s = math.cos(vehicle.heading), math.sin(vehicle.heading)
        front = np.array([vehicle.x, vehicle.y])
        along, across = np.array([c, s]), np.array([-s, c]) * CAR_WIDTH / 2
        back = front - along * CAR_LENGTH
        box = [front + across, front - across, back - across, back + across]
        colour = COLOURS.get(vehicle.origin, UNKNOWN_COLOUR)
        ax.add_patch(Polygon(box, closed=True, fc=colour, ec="black", lw=0.4, zorder=3))
    if scene.crash is not None:
        ax.plot(ex, ey, marker="x", ms=18, mew=3, c="black", alpha=0.6, zorder=4)
    if text:
        ax.text(0.01, 0.97, caption(scene), transform=ax.transAxes, va="top", fontsize=9)
        if scene.crash is not None:
            crash = scene.crash
            other = crash.get("other_origin") or "unknown"
            note = f"COLLISION: {crash['kind']} with a {other} vehicle"
            ax.text(0.01, 0.03, note, transform=ax.transAxes, fontsize=10, color="tab:red",
                    weight="bold")  # fmt: skip


def _aspect(ax) -> float:
    """Height over width of the axes on its figure (the view's vertical half-extent)."""
    box = ax.get_position()
    fig_w, fig_h = ax.figure.get_size_inches()
    return (box.height * fig_h) / (box.width * fig_w)


def legend_handles():
    from matplotlib.patches import Patch

    names = {"ego": "ego", "main": "from the ego's road", "joining": "joining its road",
             "crossing": "crossing it or oncoming"}  # fmt: skip
    return [Patch(fc=COLOURS[k], ec="black", lw=0.4, label=v) for k, v in names.items()]


def draw_scene(graph: LaneGraph, scene: Scene) -> np.ndarray:
    """The ``rgb_array`` frame of a scene (``FRAME_INCHES`` at ``FRAME_DPI``)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=FRAME_INCHES, dpi=FRAME_DPI)
    canvas = FigureCanvasAgg(fig)
    ax = fig.add_axes((0, 0, 1, 1))
    draw_on(ax, graph, scene)
    ax.legend(handles=legend_handles(), loc="upper right", fontsize=7, ncols=2, framealpha=0.8)
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[..., :3].copy()
