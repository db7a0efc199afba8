"""Parameter count against the number of regions n_s: GM grows with n_s, DLE stays.

usage: python analysis/plot_params.py RESULTS_DIR
"""

from __future__ import annotations

import json
import sys

from _common import POLICY_COLOURS, figures_of, plt, results_dir, save


def main() -> None:
    path = results_dir(sys.argv)
    counts = json.loads((path / "params.json").read_text())
    fig, ax = plt.subplots(figsize=(5, 3.5))
    for name in ("GM", "DLE"):
        ax.plot(counts["n_s"], counts[name], "o-", color=POLICY_COLOURS[name], label=name)
    ax.set_xlabel("number of regions n_s")
    ax.set_ylabel("parameters")
    ax.set_title("model size against regions")
    ax.legend()
    ax.grid(alpha=0.3)
    save(fig, figures_of(path), "params_vs_regions")


if __name__ == "__main__":
    main()
