"""The scaling study's figures (``dle-sumo scale``): APR and R_c against n_s on the
training and on the held-out regions (mean over seeds, 90% CI bars), parameters against
n_s as counted from the trained models, the zero-shot comparison on the held-out
regions, and, for a family with a latent field (results with a ``latent`` table), APR and
R_c per region against its latent value (``latent.png``).

usage: python analysis/plot_scale.py RESULTS_DIR
"""

from __future__ import annotations

import sys

import numpy as np
from _common import colour, figures_of, load_results, plt, results_dir, save

from dle_sumo.experiments.study.policies import SCALE, learners, the_reference

OWN = the_reference(SCALE, "own").name  # the own-region reference is the line at 1
GIVEN = {"default": "own data", "swapped": "wrong data", "nolocal": "no data"}


def policies_of(summary) -> list[str]:
    """The learners the results hold (LM_oracle only on a family with a latent field)."""
    found = {r["policy"] for r in summary["rows"]}
    return [p.name for p in learners(SCALE) if p.name in found]


def series(rows, policy, tested, key, variant="default"):
    """n_s, means, half-widths of one policy's ``key`` on one test set."""
    found = sorted(
        (r for r in rows
         if r["policy"] == policy and r["tested"] == tested and r["variant"] == variant),
        key=lambda r: r["n_s"],
    )  # fmt: skip
    half = [np.nan if r[key][1] is None else r[key][1] for r in found]
    return [r["n_s"] for r in found], [r[key][0] for r in found], half


def against_n_s(path, summary) -> None:
    rows = summary["rows"]
    n_values = sorted(summary["config"]["n_s"])
    fig, axes = plt.subplots(2, 2, figsize=(10, 7), sharex=True)
    for col, tested in enumerate(("training", "held-out")):
        for row, (key, label) in enumerate((("apr", "APR"), ("collision_rate", "R_c"))):
            ax = axes[row][col]
            for i, policy in enumerate(policies_of(summary)):
                n, mean, half = series(rows, policy, tested, key)
                x = np.array(n, dtype=float) * (1 + 0.03 * (i - 1))  # side by side
                ax.errorbar(x, mean, yerr=half, fmt="o-", capsize=3,
                            color=colour(policy), label=policy)  # fmt: skip
            ref = the_reference(SCALE, "all").name if tested == "training" else OWN
            norm = f" ({ref} = 1)" if key == "apr" else ""
            ax.set_title(f"{label} on the {tested} regions{norm}")
            ax.set_xscale("log", base=2)
            ax.set_xticks(n_values, [str(k) for k in n_values])
            ax.minorticks_off()
            ax.grid(alpha=0.3)
            if row == 1:
                ax.set_xlabel("training regions n_s")
    axes[0][0].legend()
    cfg = summary["config"]
    fig.suptitle(f"{cfg['family']}: {cfg['seeds']} seed(s), 90% CI over seeds"
                 + (" - QUICK preset: noise" if cfg["quick"] else ""))  # fmt: skip
    save(fig, figures_of(path), "scale_apr_rc")


def params(path, summary) -> None:
    fig, ax = plt.subplots(figsize=(5, 3.5))
    for policy in policies_of(summary):
        n, _, _ = series(summary["rows"], policy, "training", "apr")
        counts = [next(r["params"] for r in summary["rows"]
                       if r["policy"] == policy and r["n_s"] == k) for k in n]  # fmt: skip
        ax.plot(n, counts, "o-", color=colour(policy), label=policy)
    ax.set_xscale("log", base=2)
    ax.set_xlabel("training regions n_s")
    ax.set_ylabel("parameters (trained models)")
    ax.legend()
    ax.grid(alpha=0.3)
    save(fig, figures_of(path), "scale_params")


def zero_shot(path, summary) -> None:
    """APR on the held-out regions at the largest n_s: DLE with its data, another
    region's, none; GM; LM_all; the own-region LM."""
    rows = [r for r in summary["rows"] if r["tested"] == "held-out"]
    n = max(r["n_s"] for r in rows if r["n_s"] is not None)
    bars = [(p.name, v, _bar_label(p, v)) for p in learners(SCALE) for v in p.variants]
    labels, means, halves, colours = [], [], [], []
    for policy, variant, label in bars:
        found = [r for r in rows if r["policy"] == policy and r["variant"] == variant
                 and r["n_s"] == n]  # fmt: skip
        if found:
            labels.append(label)
            means.append(found[0]["apr"][0])
            halves.append(np.nan if found[0]["apr"][1] is None else found[0]["apr"][1])
            colours.append(colour(policy))
    fig, ax = plt.subplots(figsize=(7, 3.5))
    ax.bar(range(len(means)), means, yerr=halves, capsize=3, color=colours)
    ax.axhline(1.0, color=colour(OWN), linestyle="--", label=f"{OWN} (trained there)")
    ax.set_xticks(range(len(labels)), labels)
    ax.set_ylabel("APR on the held-out regions")
    ax.set_ylim(min(0.8, np.nanmin(means) - 0.05), max(1.05, np.nanmax(means) + 0.05))
    ax.set_title(f"zero-shot, n_s = {n}")
    ax.legend(loc="lower right")
    save(fig, figures_of(path), "scale_zero_shot")


MARKERS = ("o", "s", "^", "D", "v", "P")  # one per n_s


def latent(path, summary) -> None:
    """APR and R_c per region against its latent value: a line per policy and n_s (its
    marker), held-out regions' points hollow, the training regions' span shaded."""
    table = summary["latent"]
    rows, field = table["rows"], table["field"]
    n_values = sorted({r["n_s"] for r in rows if r["n_s"] is not None})
    trained = [r["latent"] for r in rows if r["tested"] == "training"]
    lines = [(p, n) for p in policies_of(summary) for n in n_values] + [(OWN, None)]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4), sharex=True)
    for ax, (key, label) in zip(axes, (("apr", "APR"), ("collision_rate", "R_c")), strict=True):
        ax.axvspan(min(trained), max(trained), color="0.92", label="training regions' span")
        for policy, n in lines:
            marker = MARKERS[n_values.index(n) % len(MARKERS)] if n is not None else "*"
            _latent_line(ax, rows, policy, n, key, marker)
        ax.set_xlabel(f"latent parameter {field}")
        ax.set_title(f"{label} per region" + (" (GM = 1 training, LM_own = 1 held-out)"
                                              if key == "apr" else ""))  # fmt: skip
        ax.grid(alpha=0.3)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=5, fontsize=7, bbox_to_anchor=(0.5, -0.1))
    cfg = summary["config"]
    fig.suptitle(f"{cfg['family']}: held-out regions hollow; {cfg['seeds']} seed(s), 90% CI"
                 + (" - QUICK preset: noise" if cfg["quick"] else ""))  # fmt: skip
    save(fig, figures_of(path), "latent")


def _latent_line(ax, rows, policy, n, key, marker) -> None:
    """One policy's points at one n_s, by latent value: the training regions' joined by
    a line, the held-out ones hollow and apart (their APR has another reference)."""
    found = sorted((r for r in rows if r["policy"] == policy and r["n_s"] == n),
                   key=lambda r: r["latent"])  # fmt: skip
    c = colour(policy)
    label = policy if n is None else f"{policy}, n_s = {n}"
    for tested, style in (("training", dict(ls="-")),
                          ("held-out", dict(ls="none", ms=8, mfc="white", mew=1.5))):  # fmt: skip
        points = [r for r in found if r["tested"] == tested]
        if not points:
            continue
        x = [r["latent"] for r in points]
        mean = [np.nan if r[key][0] is None else r[key][0] for r in points]
        half = [np.nan if r[key][1] is None else r[key][1] for r in points]
        ax.errorbar(x, mean, yerr=half, marker=marker, color=c, mec=c, capsize=2, label=label,
                    **style)  # fmt: skip
        label = None  # one legend entry per line


def _bar_label(policy, variant: str) -> str:
    """What the policy drove with: its own, another region's or no local data; GM its
    nearest expert; a plain LM nothing."""
    if policy.uses_local:
        return f"{policy.name}\n{GIVEN[variant]}"
    if policy.experts_per_region:
        return f"{policy.name}\nnearest expert"
    return policy.name


def main() -> None:
    path = results_dir(sys.argv)
    summary = load_results(path)
    against_n_s(path, summary)
    params(path, summary)
    zero_shot(path, summary)
    if "latent" in summary:
        latent(path, summary)


if __name__ == "__main__":
    main()
