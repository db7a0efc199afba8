"""The context gap of a hidden-style pair (issue 24): what knowing the region is worth,
G = score(oracle) - score(the context-free LM over both regions), for APR, R_c and D,
and the share of it each context method closes, (score(method) - score(LM)) / G; and
whether the pair counts: a gap worth closing (G's interval excludes 0 and G >= 0.05 APR,
or the same for R_c with 5 points).

G is oriented so that a positive gap is the oracle doing better (for R_c: colliding less);
the share needs no orientation. Read over the tested regions together (the table's 1&2 row).

The intervals (CI_LEVEL, 90 %). The unit of replication is the training seed (3 in the
study): every run is tested on the same 100 test episodes, so each seed's score carries
that episode noise, and the spread over the seeds holds both sources without modelling
them apart. G: Student t over the seeds' paired differences (seed k of the oracle minus
seed k of the LM). The share S = a / b (a: the method's mean difference from the LM, b:
G): Fieller's interval from the seeds' (a_k, b_k), their covariance included (both hold
the LM's run k). Not a bootstrap: 3 seeds give 10 distinct resamples, whose percentile
interval covers far less than 90 %; not the delta method: it gives a finite interval even
where G may be 0. Fieller's interval is bounded exactly where |b| > t se(b), i.e. where
G's own interval excludes 0; elsewhere (and with one seed) the share is undefined and says
why, never an inf or a NaN.
"""

from __future__ import annotations

import math

import numpy as np

from dle_sumo.errors import DLEError
from dle_sumo.experiments.common.metrics import t_quantile

# the row key -> (its name, the sign that makes a positive gap the oracle's advantage,
# the least gap that makes a pair count; None: not a reason to count)
GAP_METRICS: dict[str, tuple[str, float, float | None]] = {
    "apr_own": ("APR", 1.0, 0.05),
    "collision_rate": ("R_c", -1.0, 0.05),
    "D": ("D", 1.0, None),
}


def paired_gap(diffs, level: float) -> dict:
    """The mean of per-seed differences and its Student-t interval (NaN bounds with one
    seed, all NaN where a seed lacks the metric)."""
    x = np.asarray(diffs, dtype=float)
    mean = float(x.mean()) if x.size else float("nan")
    half = float("nan")
    if x.size >= 2:
        half = t_quantile(0.5 + level / 2, x.size - 1) * float(x.std(ddof=1)) / math.sqrt(x.size)
    return {"mean": mean, "half": half, "lo": mean - half, "hi": mean + half}


def fieller(a, b, level: float) -> dict:
    """The ratio mean(a) / mean(b) of paired per-seed values and Fieller's ``level``
    interval: the r whose per-seed a_k - r b_k has a mean within t standard errors of 0.
    ``value`` and ``ci`` None, with ``why``, where the interval is unbounded (mean(b) not
    clear of 0) or cannot be had (one seed, a missing metric)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if not a.size or not (np.isfinite(a).all() and np.isfinite(b).all()):
        return _undefined("no values")
    if a.size < 2:
        return _undefined("one seed: no interval")
    n = a.size
    t2 = t_quantile(0.5 + level / 2, n - 1) ** 2
    cov = np.cov(a, b, ddof=1) / n  # the means' (co)variances
    ma, mb = float(a.mean()), float(b.mean())
    qa = mb * mb - t2 * float(cov[1, 1])  # (qa r^2 - 2 qb r + qc <= 0): the r kept
    if qa <= 0:
        return _undefined(f"G's {100 * level:.0f}% interval includes 0")
    qb = ma * mb - t2 * float(cov[0, 1])
    qc = ma * ma - t2 * float(cov[0, 0])
    root = math.sqrt(max(qb * qb - qa * qc, 0.0))
    return {"value": ma / mb, "ci": [float((qb - root) / qa), float((qb + root) / qa)], "why": None}


def _undefined(why: str) -> dict:
    return {"value": None, "ci": None, "why": why}


def pair_gap(base: dict, oracle: dict, methods: dict[str, dict], level: float) -> dict:
    """G per metric (``GAP_METRICS``) from the per-seed scores of the context-free LM
    (``base``) and the oracle, the share each of ``methods`` (its label -> its per-seed
    scores) closes, and whether the pair counts (``counts``: None where no metric with a
    bar has an interval, one seed)."""
    seeds = len(base["apr_own"])
    for label, scores in (("oracle", oracle), *methods.items()):
        if len(scores["apr_own"]) != seeds:
            raise DLEError(
                f"context gap: {label} has {len(scores['apr_own'])} seeds, the context-free "
                f"LM {seeds}; the gap pairs their runs by seed"
            )

    def diffs(scores: dict, key: str) -> np.ndarray:
        sign = GAP_METRICS[key][1]
        return sign * (np.asarray(scores[key], float) - np.asarray(base[key], float))

    gap = {key: paired_gap(diffs(oracle, key), level) for key in GAP_METRICS}
    shares = [
        {"policy": label,
         **{key: fieller(diffs(scores, key), diffs(oracle, key), level) for key in GAP_METRICS}}
        for label, scores in methods.items()
    ]  # fmt: skip
    counts, by = pair_counts(gap)
    return {"seeds": seeds, "gap": gap, "counts": counts, "counted_by": by, "shares": shares}


def pair_counts(gap: dict) -> tuple[bool | None, list[str]]:
    """Whether a pair counts: some metric with a bar whose gap's interval lies above 0
    and whose gap reaches the bar; the metrics that make it count. None where it does
    not and some such metric has no interval to judge."""
    by, unjudged = [], False
    for key, (name, _, bar) in GAP_METRICS.items():
        g = gap[key]
        if bar is None:
            continue
        if not (math.isfinite(g["lo"]) and math.isfinite(g["mean"])):
            unjudged = True
        elif g["lo"] > 0 and g["mean"] >= bar - 1e-12:
            by.append(name)
    return (True, by) if by else (None if unjudged else False, by)


# -- the markdown ------------------------------------------------------------------------
def _gap_cell(key: str, g: dict) -> str:
    """G as "m [lo, hi]": R_c in points, the others to 3 decimals; "n/a" without it."""
    scale, unit, digits = (100.0, " pts", 1) if key == "collision_rate" else (1.0, "", 3)
    if g["mean"] is None or not math.isfinite(g["mean"]):
        return "n/a"
    text = f"{scale * g['mean']:.{digits}f}{unit}"
    if g["lo"] is None or not math.isfinite(g["lo"]):
        return text
    return f"{text} [{scale * g['lo']:.{digits}f}, {scale * g['hi']:.{digits}f}]"


def _share_cell(s: dict) -> str:
    if s["value"] is None:
        return f"undefined ({s['why']})"
    return f"{s['value']:.2f} [{s['ci'][0]:.2f}, {s['ci'][1]:.2f}]"


def gap_table(gaps: list[dict], level: float) -> list[str]:
    """The context gap per pair and the shares the context methods close (none: no lines)."""
    if not gaps:
        return []
    pct = f"{100 * level:.0f}%"
    counted = {True: "yes", False: "no", None: "n/a (no interval)"}
    lines = [
        "",
        f"Context gap G = {gaps[0]['oracle']} - {gaps[0]['base']} (the oracle minus the "
        "context-free LM, tested on both regions; "
        f"positive: the oracle better, for R_c colliding less; Student t {pct} interval over "
        "the seeds' paired differences) and the share of it each context method closes, "
        f"(method - {gaps[0]['base']}) / G (Fieller's {pct} interval; undefined where G's interval "
        "includes 0). A pair counts where G's interval excludes 0 and G >= 0.05 APR or "
        ">= 5 points of R_c.",
        "",
        "| pair | seeds | G: APR (own-optimal) | G: R_c | G: D | counts |",
        "|---|---|---|---|---|---|",
    ]
    for g in gaps:
        why = f" ({', '.join(g['counted_by'])})" if g["counted_by"] else ""
        cells = " | ".join(_gap_cell(key, g["gap"][key]) for key in GAP_METRICS)
        lines.append(f"| {g['pair']} | {g['seeds']} | {cells} | {counted[g['counts']]}{why} |")
    lines += ["", "| pair | policy | share of G: APR | of G: R_c | of G: D |"]
    lines.append("|---|---|---|---|---|")
    for g in gaps:
        for s in g["shares"]:
            cells = " | ".join(_share_cell(s[key]) for key in GAP_METRICS)
            lines.append(f"| {g['pair']} | {s['policy']} | {cells} |")
    return lines
