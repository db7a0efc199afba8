"""The learned drivers against the scripted rule and a parked car: the driving score D
(0: a parked car, 1: the better scripted rule on the same test seeds) and the mean speed,
per policy and test region, mean over seeds with each seed's value as a dot.

usage: python analysis/plot_driving.py RESULTS_DIR
"""

from __future__ import annotations

import sys

import numpy as np
from _common import colour, figures_of, load_results, plt, results_dir, save

from dle_sumo.experiments.study.policies import colours


def singles(summary: dict, pair: str) -> list[dict]:
    """The rows of one pair tested on one region (not both), as tested (no variants)."""
    return [
        r
        for r in summary["rows"]
        if r["pair"] == pair and "&" not in r["tested_on"] and r["policy"] in colours()
    ]


def panel(ax, rows: list[dict], key: str, label: str) -> None:
    regions = sorted({r["tested_on"] for r in rows})
    policies = list(dict.fromkeys(r["policy"] for r in rows))
    width = 0.8 / max(1, len(policies))
    for j, policy in enumerate(policies):
        for i, region in enumerate(regions):
            row = next(r for r in rows if r["policy"] == policy and r["tested_on"] == region)
            mean, half = row.get(key, (None, None))  # None: results older than the metric
            if mean is None or mean != mean:
                continue
            x = i + (j - (len(policies) - 1) / 2) * width
            err = None if half is None else [[half], [half]]
            ax.bar(x, mean, width, yerr=err, color=colour(policy), alpha=0.7,
                   label=policy if i == 0 else None)  # fmt: skip
            seeds = [v for v in row["per_seed"].get(key, []) if v is not None and np.isfinite(v)]
            ax.plot([x] * len(seeds), seeds, "k.", markersize=3)
    ax.set_xticks(range(len(regions)), [f"region {r}" for r in regions])
    ax.set_ylabel(label)
    ax.grid(alpha=0.3, axis="y")


def main() -> None:
    path = results_dir(sys.argv)
    summary = load_results(path)
    pairs = summary["config"]["pairs"]
    fig, axes = plt.subplots(2, len(pairs), figsize=(6 * len(pairs), 7), squeeze=False)
    for col, pair in enumerate(pairs):
        rows = singles(summary, pair)
        panel(axes[0][col], rows, "D", "driving score D")
        for level, text in ((1.0, "better rule"), (0.0, "parked car")):
            axes[0][col].axhline(level, color="gray", linestyle="--", linewidth=0.8)
            axes[0][col].text(-0.45, level, text, fontsize=7, va="bottom", color="gray")
        axes[0][col].set_title(f"{pair}: D per test region (dots: seeds)")
        panel(axes[1][col], rows, "mean_speed", "mean speed (m/s)")
        axes[0][col].legend(fontsize=7, ncol=3)
    save(fig, figures_of(path), "driving")


if __name__ == "__main__":
    main()
