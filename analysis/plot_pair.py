"""Puts the two regions of a pair side by side, coloured by one local-data statistic.

    python analysis/plot_pair.py merge --stat lc_in_rate --out merge_lc_in.png
    python analysis/plot_pair.py tjunction --stat non_yield_share

Both panels share one colour scale, so the same colour means the same value.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from plot_local_data import colour_range, draw, region_values  # noqa: E402

from dle_sumo.errors import DLEError  # noqa: E402
from dle_sumo.local.schema import STAT_NAMES, STATS  # noqa: E402
from dle_sumo.regions import regions_of_pair  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("pair", help="pair name (merge, tjunction)")
    parser.add_argument("--stat", default="lc_in_rate", choices=STAT_NAMES)
    parser.add_argument("--out", type=Path, help="PNG file (default: <pair>_<stat>.png)")
    parser.add_argument(
        "--containers", nargs=2, type=Path, metavar="FILE",
        help="containers of the two regions, by id order (default: each region's own)",
    )  # fmt: skip
    args = parser.parse_args(argv)
    try:
        regions = regions_of_pair(args.pair)
        if len(regions) != 2:
            raise DLEError(f"pair '{args.pair}' has {len(regions)} regions, expected 2")
        files = args.containers or [None, None]
        pairs = zip(regions, files, strict=True)
        panels = [region_values(str(r.folder), args.stat, f) for r, f in pairs]
    except DLEError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    vmin, vmax = colour_range([p[2] for p in panels], [p[3] for p in panels])
    span = np.ptp(np.concatenate([p[1].position for p in panels]), axis=0)
    height = min(max(12 * span[1] / max(span[0], 1.0), 0.6), 5.0)  # inches per panel
    fig, axes = plt.subplots(2, 1, figsize=(12, 2 * height + 1.5), sharex=True, sharey=True)
    for ax, (region, graph, values, valid) in zip(axes, panels, strict=True):
        sc = draw(ax, region, graph, values, valid, args.stat, vmin, vmax)
    fig.colorbar(sc, ax=list(axes), label=STATS[args.stat][0], shrink=0.8)
    out = args.out or Path(f"{args.pair}_{args.stat}.png")
    fig.savefig(out, dpi=150, bbox_inches="tight")
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
