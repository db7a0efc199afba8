"""The APR / collision-rate table (the paper's Table III) drawn as a figure.

usage: python analysis/plot_table.py RESULTS_DIR
"""

from __future__ import annotations

import sys

from _common import figures_of, load_results, plt, results_dir, save


def cell(value, percent=False):
    mean, half = value
    if mean is None:  # a metric the study's runs predate
        return "n/a"
    half = float("nan") if half is None else half
    if percent:
        return f"{100 * mean:.0f}%" + ("" if half != half else f" ±{100 * half:.0f}")
    return f"{mean:.2f}" + ("" if half != half else f" ±{half:.2f}")


def main() -> None:
    path = results_dir(sys.argv)
    summary = load_results(path)
    header = ["pair", "policy", "trained", "tested", "APR (own opt.)", "APR (GM)", "R_c", "D"]
    rows = [
        [r["pair"], r["policy"], r["trained_on"], r["tested_on"], cell(r["apr_own"]),
         cell(r["apr_gm"]), cell(r["collision_rate"], percent=True),
         cell(r.get("D", (None, None)))]
        for r in summary["rows"]
    ]  # fmt: skip
    fig, ax = plt.subplots(figsize=(10, 0.3 * len(rows) + 1))
    ax.axis("off")
    table = ax.table(cellText=rows, colLabels=header, loc="center", cellLoc="center")
    table.auto_set_font_size(False)
    table.set_fontsize(8)
    table.scale(1, 1.2)
    cfg = summary["config"]
    ax.set_title(
        f"{cfg['seeds']} seed(s), {cfg['steps']} steps, {cfg['test_episodes']} test episodes"
        + (" - QUICK preset: noise" if cfg["quick"] else "")
    )
    save(fig, figures_of(path), "results_table")


if __name__ == "__main__":
    main()
