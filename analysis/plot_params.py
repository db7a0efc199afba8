"""Parameter count against the number of regions n_s: GM grows with n_s, DLE stays
(the study's learners other than the plain LM, as the policy registry describes them).

usage: python analysis/plot_params.py RESULTS_DIR
"""

from __future__ import annotations

import json
import sys

from _common import figures_of, plt, results_dir, save

from dle_sumo.experiments.study.policies import STUDY, size_policies


def main() -> None:
    path = results_dir(sys.argv)
    counts = json.loads((path / "params.json").read_text())
    fig, ax = plt.subplots(figsize=(5, 3.5))
    for policy in (p for p in size_policies(STUDY) if not p.plain):  # those that differ
        counted = counts[policy.model]
        ax.plot(counts["n_s"], counted, "o-", color=policy.colour, label=policy.model)
    ax.set_xlabel("number of regions n_s")
    ax.set_ylabel("parameters")
    ax.set_title("model size against regions")
    ax.legend()
    ax.grid(alpha=0.3)
    save(fig, figures_of(path), "params_vs_regions")


if __name__ == "__main__":
    main()
