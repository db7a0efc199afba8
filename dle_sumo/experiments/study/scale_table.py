"""The scaling study's results: per n_s and policy, APR (normalised by GM on the training
regions, by the own-region LM on the held-out ones), R_c, rear-ends and crashes by kind
with CIs over seeds; the zero-shot table (DLE with the held-out region's data, another
region's, none; GM's nearest expert; LM_all); parameters against n_s; the curves' ends;
on a family with a latent field, APR, R_c and D per region against its latent value."""

from __future__ import annotations

import math
from dataclasses import asdict
from pathlib import Path

import numpy as np

from dle_sumo.env.crashes import KINDS
from dle_sumo.experiments.common.metrics import CI_LEVEL, apr, mean_ci
from dle_sumo.experiments.study.policies import SCALE, VARIANT_NAMES, learners, the_reference
from dle_sumo.experiments.study.scale_plan import (
    ScaleConfig,
    region_folders,
    scale_learners,
    steps_for,
)
from dle_sumo.experiments.study.table import (
    _fmt,
    _kinds,
    _sum_tallies,
    mean_over,
    pooled_d,
    references,
)
from dle_sumo.regions.registry import FAMILIES

VARIANTS = {  # test name -> what the policy got on the held-out regions
    "default": "as trained",
    "swapped": "another held-out region's local data",
    "nolocal": VARIANT_NAMES["nolocal"],
}


def _by_name(tests: dict) -> dict:
    """A test's regions by folder name: the same whether a run got relative folders (the
    pool) or absolute ones (Ray)."""
    return {Path(k).name: v for k, v in tests.items()}


def _mean_reward(runs: list[dict], region: str, test: str = "default") -> float:
    return float(np.mean([_by_name(r["tests"][test])[region]["mean_reward"] for r in runs]))


def _row(runs: list[dict], regions: list[str], reference: dict, test: str, refs: dict) -> dict:
    """Scores over seeds of one policy on one set of regions (folder names), with one
    test's weights; D against ``refs`` (``table.references``: the scripted rules and the
    parked car on the same test seeds, by folder name)."""
    tests = [_by_name(r["tests"][test]) for r in sorted(runs, key=lambda r: r["seed"])]

    def over(key):
        return mean_over(tests, regions, key)

    per_seed = {
        "apr": [apr({g: t[g]["mean_reward"] for g in regions}, reference) for t in tests],
        "collision_rate": over("collision_rate"),
        "rear_end_rate": over("rear_end_rate"),
        "mean_reward": over("mean_reward"),
        "D": [pooled_d(t, regions, refs) for t in tests],
        "mean_speed": over("mean_speed"),
        "distance": over("distance"),
        "pass_rate": over("pass_rate"),
    }
    return {
        "seeds": len(tests),
        **{k: mean_ci(v, CI_LEVEL) for k, v in per_seed.items()},
        "per_seed": per_seed,
        "crashes": _sum_tallies([t[g]["crashes"] for t in tests for g in regions]),
    }


def summarise_scale(
    cfg: ScaleConfig, results: list[dict], positions: dict, latents: dict | None = None
) -> dict:
    """All of the study's tables as data; ``positions``: region folder -> global (x, y);
    ``latents`` (a family with a latent field): region folder -> its latent value."""
    train, held = ([Path(g).name for g in f] for f in region_folders(cfg))
    scripted = [r for r in results if r["policy"] == "scripted"]
    found = {Path(g).name: v for r in scripted for g, v in r["regions"].items()}
    refs = references({"regions": found}, train + held)
    # in a fixed order, not the order the runs finished in: the same runs, the same table
    results = [r for r in results if r["policy"] != "scripted"]
    results = sorted(results, key=lambda r: (r["n_s"], r["policy"], r["train_regions"], r["seed"]))
    own_name = the_reference(SCALE, "own").name
    own = _own_runs(results, held)
    own_ref = {h: _mean_reward(own[h], h) for h in held}
    rows = [
        {"n_s": None, "policy": own_name, "tested": "held-out", "variant": "default",
         **_row(own[h], [h], own_ref, "default", refs), "region": h}
        for h in held
    ]  # fmt: skip
    names = [p.name for p in scale_learners(cfg.family)]
    for n in sorted(cfg.n_s):
        runs = [r for r in results if r["n_s"] == n and r["policy"] in names]
        gm_ref = _gm_ref(runs, train[:n])
        for policy in names:
            mine = [r for r in runs if r["policy"] == policy]
            base = {"n_s": n, "policy": policy, "params": mine[0]["params"]}
            rows.append({**base, "tested": "training", "variant": "default",
                         **_row(mine, train[:n], gm_ref, "default", refs)})  # fmt: skip
            for test in VARIANTS:
                if test in mine[0]["tests"]:
                    rows.append({**base, "tested": "held-out", "variant": test,
                                 **_row(mine, held, own_ref, test, refs)})  # fmt: skip
    latent = {} if latents is None else {"latent": latent_table(cfg, results, refs, latents)}
    return {
        "config": asdict(cfg),
        "ci_level": CI_LEVEL,
        "steps": {n: steps_for(cfg, n) for n in (1, *cfg.n_s)},
        "rows": rows,
        "scripted": {
            g: {k: v for k, v in found[g].items() if k in ("policies", "park")} for g in found
        },  # fmt: skip
        "gm_fallback": gm_fallback(cfg, positions),
        "curves": _curves(results),
        **latent,
    }


def _own_runs(results: list[dict], held: list[str]) -> dict[str, list[dict]]:
    """Each held-out region's own-region LM runs (by folder name)."""
    own_name = the_reference(SCALE, "own").name
    return {h: [r for r in results
                if r["policy"] == own_name and Path(r["train_regions"][0]).name == h]
            for h in held}  # fmt: skip


def _gm_ref(runs: list[dict], regions: list[str]) -> dict[str, float]:
    """GM's mean return on each training region: the training regions' APR reference."""
    gm_name = the_reference(SCALE, "all").name
    return {g: _mean_reward([r for r in runs if r["policy"] == gm_name], g) for g in regions}


def latent_table(cfg: ScaleConfig, results: list[dict], refs: dict, latents: dict) -> dict:
    """The continuum's curves: per policy, n_s and region (training and held-out, by
    latent value), the region's latent value beside its APR (normalised as the main
    table: by GM on a training region, by LM_own on a held-out one), R_c and D over
    seeds; LM_own on its own region. ``results``: the learned runs, sorted."""
    train, held = ([Path(g).name for g in f] for f in region_folders(cfg))
    value = {Path(k).name: float(v) for k, v in latents.items()}
    own = _own_runs(results, held)
    own_ref = {h: _mean_reward(own[h], h) for h in held}
    own_name = the_reference(SCALE, "own").name
    rows = [_latent_row((None, own_name, h, "held-out"), value[h], own[h], own_ref, refs)
            for h in held]  # fmt: skip
    for n in sorted(cfg.n_s):
        runs = [r for r in results if r["n_s"] == n]
        gm_ref = _gm_ref(runs, train[:n])
        for policy in scale_learners(cfg.family):
            mine = [r for r in runs if r["policy"] == policy.name]
            for g in sorted(train[:n] + held, key=lambda g: value[g]):
                tested, reference = ("training", gm_ref) if g in gm_ref else ("held-out", own_ref)
                key = (n, policy.name, g, tested)
                rows.append(_latent_row(key, value[g], mine, reference, refs))
    return {"field": FAMILIES[cfg.family].latent, "rows": rows}


def _latent_row(key: tuple, value: float, runs: list[dict], reference: dict, refs: dict) -> dict:
    """One row: ``key`` = (n_s, policy, region, tested on), the region's latent value."""
    n, policy, region, tested = key
    row = _row(runs, [region], reference, "default", refs)
    return {
        "n_s": n, "policy": policy, "region": region, "tested": tested, "latent": value,
        **{k: row[k] for k in ("seeds", "apr", "collision_rate", "D", "mean_reward")},
        "per_seed": {k: row["per_seed"][k] for k in ("apr", "collision_rate")},
    }  # fmt: skip


def gm_fallback(cfg: ScaleConfig, positions: dict) -> dict:
    """Per n_s, the training region whose expert GM drives each held-out region with (the
    nearest by global position, as ``MixtureOfExperts.route`` picks), and how far it is."""
    train, held = region_folders(cfg)
    positions = {Path(k).name: v for k, v in positions.items()}
    train, held = [Path(g).name for g in train], [Path(h).name for h in held]
    out: dict[str, dict] = {}
    for n in sorted(cfg.n_s):
        out[str(n)] = {}
        for h in held:
            nearest = min(train[:n], key=lambda g: math.dist(positions[g], positions[h]))
            out[str(n)][h] = {
                "expert": nearest,
                "km": math.dist(positions[nearest], positions[h]),
            }
    return out


def _curves(results: list[dict]) -> list[dict]:
    keys = sorted({(r["n_s"], r["policy"]) for r in results}, key=lambda k: (k[0], k[1]))
    out = []
    for n, policy in keys:
        chosen = [r for r in results if r["n_s"] == n and r["policy"] == policy]
        out.append({
            "n_s": n,
            "policy": policy,
            "steps": chosen[0]["steps"],
            "late_mean": mean_ci([r["curve"]["late_mean"] for r in chosen], CI_LEVEL),
            "late_change": mean_ci([r["curve"]["late_change"] for r in chosen], CI_LEVEL),
            "best_steps": [r.get("best_step") for r in sorted(chosen, key=lambda r: r["seed"])],
        })  # fmt: skip
    return out


# -- markdown ----------------------------------------------------------------------------
def markdown_scale(summary: dict, ranking: str = "") -> str:
    parts = [
        _head(summary),
        _main_table(summary),
        _zero_shot_table(summary),
        _latent_lines(summary),
        _params_table(summary),
        _crash_table(summary),
        _curves_table(summary),
    ]
    if ranking:
        parts.append(["", "Scripted policies per region (make-regions ranking):", "", ranking])
    return "\n".join(line for part in parts for line in part) + "\n"


def _head(summary: dict) -> list[str]:
    cfg = summary["config"]
    steps = ", ".join(f"n_s={n}: {s:,}" for n, s in summary["steps"].items() if n != 1)
    lines = [
        f"Scaling study, family {cfg['family']}: n_s = {', '.join(map(str, cfg['n_s']))} "
        f"training regions, {cfg['held_out']} held-out, {cfg['seeds']} seed(s); steps per "
        f"run {steps} (the own-region LM: {summary['steps'][1]:,}); {cfg['test_episodes']} "
        f"test episodes per policy, region and seed; ± is the "
        f"{int(100 * summary['ci_level'])}% confidence half-width over seeds.",
    ]
    if "latent" in summary:
        values = ", ".join(f"{v:g}" for v in cfg["held_out_latent"])
        lines.append(f"The held-out regions' {summary['latent']['field']}: {values}.")
    if cfg["quick"]:
        lines.append("QUICK PRESET: tiny budget - the numbers are noise, not findings.")
    return lines


def _main_table(summary: dict) -> list[str]:
    lines = [
        "",
        "APR on the training regions is normalised by GM's mean return there (GM = 1); on "
        "the held-out regions by the own-region LM's (LM_own = 1). D: 0 a parked car, 1 the "
        "better scripted rule, per region on the same test seeds, pooled over the regions; "
        "speed in m/s; distance: the ego's progress along its route per episode; passes: "
        "episodes past the conflict zone without a collision.",
        "",
        "| n_s | policy | params | tested on | APR | R_c | rear-ends | mean reward | D "
        "| speed | distance (m) | passes |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for row in summary["rows"]:
        if row["variant"] != "default" or SCALE[row["policy"]].apr_reference == "own":
            continue
        lines.append(
            f"| {row['n_s']} | {row['policy']} | {row['params']:,} | {row['tested']} "
            f"| {_fmt(row['apr'])} | {_fmt(row['collision_rate'], percent=True)} "
            f"| {_fmt(row['rear_end_rate'], percent=True)} | {_fmt(row['mean_reward'])} "
            f"{_driving_cells(row)}"
        )
    return lines


def _driving_cells(row: dict) -> str:
    """D, speed, distance and passes: the last cells of a row of the main and zero-shot
    tables ("n/a" for a results file that predates them)."""
    missing = (None, None)
    return (
        f"| {_fmt(row.get('D', missing))} | {_fmt(row.get('mean_speed', missing), digits=1)} "
        f"| {_fmt(row.get('distance', missing), digits=0)} "
        f"| {_fmt(row.get('pass_rate', missing), percent=True)} |"
    )


def _zero_shot_table(summary: dict) -> list[str]:
    lines = [
        "",
        "Zero-shot on the held-out regions (no policy but LM_own trained there): DLE with "
        "the region's own collected local data, with another held-out region's (laid onto "
        "this road by lane id), and with none; GM drives with the expert of the training "
        "region nearest by global position; LM_all uses nothing.",
        "",
        "| n_s | policy | given | APR (LM_own = 1) | R_c | rear-ends | mean reward | D "
        "| speed | distance (m) | passes |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for row in summary["rows"]:
        if row["tested"] != "held-out":
            continue
        given = _given(row)
        n = "-" if row["n_s"] is None else row["n_s"]
        lines.append(
            f"| {n} | {row['policy']} | {given} | {_fmt(row['apr'])} "
            f"| {_fmt(row['collision_rate'], percent=True)} "
            f"| {_fmt(row['rear_end_rate'], percent=True)} | {_fmt(row['mean_reward'])} "
            f"{_driving_cells(row)}"
        )
    fallback = summary["gm_fallback"]
    picks = "; ".join(
        f"n_s={n}: " + ", ".join(f"{h} -> {v['expert']} ({v['km']:.0f} km)" for h, v in f.items())
        for n, f in fallback.items()
    )
    return [*lines, "", f"GM's expert for each held-out region: {picks}."]


def _given(row: dict) -> str:
    """What a policy drove a held-out region with, from what the policy is."""
    policy = SCALE[row["policy"]]
    if policy.apr_reference == "own":
        return f"trained on {row['region']} alone"
    if policy.experts_per_region:
        return "its nearest expert"
    if policy.oracle:
        return "the region's true behaviour probabilities"
    if not policy.uses_local:
        return "nothing (it reads no local data)"
    return VARIANTS[row["variant"]]


def _latent_lines(summary: dict) -> list[str]:
    """The latent table (a family with a latent field; none in other results)."""
    if "latent" not in summary:
        return []
    field = summary["latent"]["field"]
    lines = [
        "",
        f"Against the latent parameter {field} (each region's sampled value; the held-out "
        "regions' pinned, held_out_latent): APR per region, normalised as above (by GM's "
        "mean return on a training region, by LM_own's on a held-out one), R_c and D; "
        "LM_oracle is told each region's true value.",
        "",
        f"| n_s | policy | region | tested on | {field} | APR | R_c | D |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for row in summary["latent"]["rows"]:
        n = "-" if row["n_s"] is None else row["n_s"]
        lines.append(
            f"| {n} | {row['policy']} | {row['region']} | {row['tested']} | {row['latent']:g} "
            f"| {_fmt(row['apr'])} | {_fmt(row['collision_rate'], percent=True)} "
            f"| {_fmt(row['D'])} |"
        )
    return lines


def _params_table(summary: dict) -> list[str]:
    by_n: dict[int, dict[str, int]] = {}
    for row in summary["rows"]:
        if row["n_s"] is not None:
            by_n.setdefault(row["n_s"], {})[row["policy"]] = row["params"]
    names = [p.name for p in learners(SCALE) if any(p.name in f for f in by_n.values())]
    lines = ["", "Parameters (counted from the trained models):", "",
             "| n_s | " + " | ".join(names) + " |", "|---|" + "---|" * len(names)]  # fmt: skip
    for n, found in sorted(by_n.items()):
        lines.append(f"| {n} | " + " | ".join(f"{found.get(p, 0):,}" for p in names) + " |")
    return lines


def _crash_table(summary: dict) -> list[str]:
    lines = [
        "",
        "Crashes by kind (SUMO's collision records, summed over seeds and regions; origin "
        "of the other vehicle as in the paper study's table):",
        "",
        "| n_s | policy | tested on | given | collisions | " + " | ".join(KINDS) + " |",
        "|---|---|---|---|---|" + "---|" * len(KINDS),
    ]
    for row in summary["rows"]:
        total = sum(sum(v.values()) for v in row["crashes"].values())
        n = "-" if row["n_s"] is None else row["n_s"]
        lines.append(
            f"| {n} | {row['policy']} | {row['tested']} | {VARIANTS[row['variant']]} "
            f"| {total} | " + " | ".join(_kinds(row["crashes"])) + " |"
        )
    return lines


def _curves_table(summary: dict) -> list[str]:
    lines = [
        "",
        "Training curves' end (validation reward over the training regions): the last "
        "quarter of the evaluations and its change from the quarter before (a change "
        "within its ± is a levelled-off curve: the budget sufficed).",
        "",
        "| n_s | policy | steps | curve, last quarter | change | best at step |",
        "|---|---|---|---|---|---|",
    ]
    for row in summary["curves"]:
        best = ", ".join(str(b) for b in row["best_steps"])
        lines.append(
            f"| {row['n_s']} | {row['policy']} | {row['steps']:,} | {_fmt(row['late_mean'])} "
            f"| {_fmt(row['late_change'])} | {best} |"
        )
    return lines
