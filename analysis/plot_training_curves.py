"""The paper's Fig. "Training Process": mean evaluation reward over the pair's two regions
against environment steps, per policy, mean over seeds with a shaded 90% confidence band.

usage: python analysis/plot_training_curves.py RESULTS_DIR
"""

from __future__ import annotations

import json
import sys

import numpy as np
from _common import figures_of, load_results, plt, results_dir, run_dirs, save

from dle_sumo.experiments.common.metrics import mean_ci
from dle_sumo.experiments.study.plan import StudyConfig, study_policies


def curves(path, pair, policy):
    """steps, per-seed rewards (seeds x evaluations), cut to the evaluations all seeds have."""
    series = []
    for run in run_dirs(path, pair, policy):
        lines = [json.loads(x) for x in (run / "evals.jsonl").read_text().splitlines() if x]
        series.append([(e["step"], e["mean_reward"]) for e in lines])
    if not series:
        return None, None
    n = min(len(s) for s in series)
    steps = np.array([s[0] for s in series[0][:n]])
    return steps, np.array([[r for _, r in s[:n]] for s in series])


def main() -> None:
    path = results_dir(sys.argv)
    summary = load_results(path)
    pairs = summary["config"]["pairs"]
    fig, axes = plt.subplots(1, len(pairs), figsize=(6 * len(pairs), 4), squeeze=False)
    policies = study_policies(StudyConfig(policies=summary["config"].get("policies", "paper")))
    for ax, pair in zip(axes[0], pairs, strict=True):
        for policy, colour in ((p.name, p.colour) for p in policies.values()):
            steps, rewards = curves(path, pair, policy)
            if steps is None:
                continue
            stats = [mean_ci(rewards[:, i], 0.9) for i in range(rewards.shape[1])]
            mean = np.array([m for m, _ in stats])
            half = np.nan_to_num(np.array([h for _, h in stats]))
            ax.plot(steps, mean, color=colour, label=f"{policy} ({rewards.shape[0]} seeds)")
            ax.fill_between(steps, mean - half, mean + half, color=colour, alpha=0.2)
        episodes = summary["config"]["eval_episodes"]
        ax.set_title(f"{pair}: evaluation reward ({episodes} episodes per region)")
        ax.set_xlabel("environment steps")
        ax.set_ylabel("mean episode reward over the training regions")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
    save(fig, figures_of(path), "training_curves")


if __name__ == "__main__":
    main()
