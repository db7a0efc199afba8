"""Draws a region's lane graph coloured by one local-data statistic, saved as PNG.

    python analysis/plot_local_data.py merge_2 --stat lc_in_rate --out merge_2_lc_in.png

Lanes are drawn grey; each lane node with data is a dot coloured by the statistic
(nodes without enough observation are hollow).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import sumolib  # noqa: E402

from dle_sumo.errors import DLEError  # noqa: E402
from dle_sumo.local.container import load_container  # noqa: E402
from dle_sumo.local.schema import STAT_NAMES, STATS  # noqa: E402
from dle_sumo.regions import load_region  # noqa: E402
from dle_sumo.road.lane_graph import build_lane_graph  # noqa: E402


def region_values(name: str, stat: str, container_file: Path | None = None):
    """(region, graph, values, valid) for one statistic of a region's container."""
    if stat not in STAT_NAMES:
        raise DLEError(f"unknown statistic '{stat}' (known: {', '.join(STAT_NAMES)})")
    region = load_region(name)
    graph = build_lane_graph(region.net_file)
    container = load_container(container_file or region.local_data_file, region, graph)
    return region, graph, container.stat(stat), container.valid > 0


def draw(ax, region, graph, values, valid, stat, vmin, vmax, cmap="viridis"):
    net = sumolib.net.readNet(str(region.net_file), withInternal=True)
    for edge in net.getEdges(withInternal=True):
        for lane in edge.getLanes():
            xy = np.array(lane.getShape())
            ax.plot(xy[:, 0], xy[:, 1], color="0.8", lw=2.5, zorder=1, solid_capstyle="butt")
    p = graph.position
    ax.scatter(p[~valid, 0], p[~valid, 1], s=8, facecolors="none", edgecolors="0.5", lw=0.5)
    sc = ax.scatter(
        p[valid, 0], p[valid, 1], c=values[valid], s=10, cmap=cmap, vmin=vmin, vmax=vmax, zorder=2
    )
    ax.set_aspect("equal")
    ax.set_title(f"{region.id}: {stat}", fontsize=10)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    return sc


def colour_range(values: list[np.ndarray], valids: list[np.ndarray]) -> tuple[float, float]:
    """A shared colour range: 0 .. 98th percentile of the valid values (robust to spikes)."""
    data = np.concatenate([v[m] for v, m in zip(values, valids, strict=True)])
    if not len(data):
        return 0.0, 1.0
    lo = min(0.0, float(np.percentile(data, 2)))
    hi = float(np.percentile(data, 98))
    return lo, hi if hi > lo else lo + 1.0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("region", help="region name or folder")
    parser.add_argument("--stat", default="lc_in_rate", choices=STAT_NAMES)
    parser.add_argument("--container", type=Path, help="default: the region's local_data.npz")
    parser.add_argument("--out", type=Path, help="PNG file (default: <region>_<stat>.png)")
    args = parser.parse_args(argv)
    try:
        region, graph, values, valid = region_values(args.region, args.stat, args.container)
    except DLEError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    vmin, vmax = colour_range([values], [valid])
    fig, ax = plt.subplots(figsize=(12, 4))
    sc = draw(ax, region, graph, values, valid, args.stat, vmin, vmax)
    fig.colorbar(sc, ax=ax, label=STATS[args.stat][0], shrink=0.8)
    out = args.out or Path(f"{region.id}_{args.stat}.png")
    fig.tight_layout()
    fig.savefig(out, dpi=150)
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
