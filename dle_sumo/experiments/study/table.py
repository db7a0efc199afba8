"""The study's results: APR (two normalisations), R_c, rear-ends, the driving score D,
speed, distance and passes, and the crash taxonomy per policy and test set with CIs over
seeds; the scripted references (rules and a parked car) on the same seeds; the safety
and driving checks per seed; a set with an oracle's context gap (``gap.py``); and the
markdown tables. The policies are the study's set (``plan.study_policies``)."""

from __future__ import annotations

from dataclasses import asdict

import numpy as np

from dle_sumo.env.crashes import KINDS
from dle_sumo.errors import OLD_VALUES
from dle_sumo.experiments.common.metrics import (
    CI_LEVEL,
    apr,
    better_rule,
    driving_score,
    mean_ci,
)
from dle_sumo.experiments.study.gap import gap_table, pair_gap
from dle_sumo.experiments.study.plan import StudyConfig, pair_regions, study_policies
from dle_sumo.experiments.study.policies import Policy, gap_policies, the_reference


# -- the table ---------------------------------------------------------------------------
def summarise(cfg: StudyConfig, results: list[dict]) -> dict:
    """APR (two normalisations), R_c, rear-ends and the crash taxonomy per policy and
    test set, with CIs over seeds; the final weights' scores beside the selected ones;
    the scripted policies' results; and the issue's safety checks per seed."""
    policies = study_policies(cfg)
    scripted = {r["pair"]: r for r in results if r.get("policy") == "scripted"}
    results = [r for r in results if r.get("policy") != "scripted"]
    rows, taxonomy = [], []
    for pair in cfg.pairs:
        runs = [r for r in results if r["pair"] == pair]
        pair_rows, pair_taxonomy = _pair(cfg, policies, pair, runs, scripted.get(pair, {}))
        rows += pair_rows
        taxonomy += pair_taxonomy + _scripted_taxonomy(pair, scripted.get(pair, {}))
    gaps = context_gaps(cfg, policies, rows)
    return {
        "config": asdict(cfg),
        "ci_level": CI_LEVEL,
        "rows": rows,
        **({"gaps": gaps} if gaps else {}),  # a set with an oracle
        "curves": _curves(cfg, policies, results),
        "taxonomy": taxonomy,
        "scripted": scripted,
        "checks": safety_checks(cfg, rows, scripted),
    }


def context_gaps(cfg: StudyConfig, policies: dict[str, Policy], rows: list[dict]) -> list[dict]:
    """Per pair, the context gap and the shares closed (``gap.pair_gap``), from the rows
    tested on both regions; none where the set has no oracle."""
    roles = gap_policies(policies)
    if roles is None:
        return []
    base, oracle, methods = roles
    labels = [p.label(v) for p in methods for v in p.variants]
    out = []
    for pair in cfg.pairs:
        regions = pair_regions(pair)
        both = "&".join(_short(r, regions) for r in regions)
        scores = {label: _row(rows, pair, label, both)["per_seed"]
                  for label in (base.name, oracle.name, *labels)}  # fmt: skip
        found = pair_gap(
            scores[base.name], scores[oracle.name], {k: scores[k] for k in labels}, CI_LEVEL
        )
        out.append({"pair": pair, "base": base.name, "oracle": oracle.name, **found})
    return out


def _row(rows: list[dict], pair: str, policy: str, tested: str) -> dict:
    """The table's row of a policy (its label) tested on ``tested``."""
    return next(
        r for r in rows
        if r["pair"] == pair and r["policy"] == policy and r["tested_on"] == tested
    )  # fmt: skip


def _per_seed(runs: list[dict], policy: str, test: str = "default") -> list[dict]:
    """Per seed, in seed order: region -> that test's summary."""
    chosen = sorted((r for r in runs if r["policy"] == policy), key=lambda r: r["seed"])
    return [r["tests"][test] for r in chosen]


def _pair(
    cfg: StudyConfig, policies: dict[str, Policy], pair: str, runs: list[dict], scripted: dict
) -> tuple[list[dict], list[dict]]:
    """The table's rows of one pair (each policy tested on both regions and on each) and
    its crash taxonomy, summed over seeds."""
    regions = pair_regions(pair)
    refs = references(scripted, regions)
    own = {r: np.mean([t[r]["mean_reward"] for t in _per_seed(runs, _own_of(policies, i).name)])
           for i, r in enumerate(regions)}  # fmt: skip
    gm_name = the_reference(policies, "all").name
    gm = {r: np.mean([t[r]["mean_reward"] for t in _per_seed(runs, gm_name)]) for r in regions}
    rows, taxonomy = [], []
    for p, test in _row_tests(policies):
        policy, name = p.name, p.label(test)
        per_seed = _per_seed(runs, policy, test)
        trained = next(r["train_regions"] for r in runs if r["policy"] == policy)
        for tested in (regions, *([r] for r in regions)):
            values = _scores(per_seed, tested, own, gm, refs)
            row = {
                "pair": pair,
                "policy": name,
                "trained_on": "&".join(_short(r, regions) for r in trained),
                "tested_on": "&".join(_short(r, regions) for r in tested),
                "seeds": len(per_seed),
                **{k: mean_ci(v, CI_LEVEL) for k, v in values.items()},
                "per_seed": values,
                "params": next(r["params"] for r in runs if r["policy"] == policy),
            }
            if test == "default" and cfg.test_weights == "best":  # judging the selection
                final = _scores(_per_seed(runs, policy, "final"), tested, own, gm, refs)
                row["final"] = {k: mean_ci(v, CI_LEVEL) for k, v in final.items()}
            rows.append(row)
        taxonomy += [
            {
                "pair": pair,
                "policy": name,
                "tested_on": _short(region, regions),
                "episodes": cfg.test_episodes * len(per_seed),
                "crashes": _sum_tallies([t[region]["crashes"] for t in per_seed]),
            }
            for region in regions
        ]
    return rows, taxonomy


def _row_tests(policies: dict[str, Policy]) -> list[tuple[Policy, str]]:
    """The table's rows in order: every policy as tested, then the variants beyond."""
    return [(p, "default") for p in policies.values()] + [
        (p, v) for p in policies.values() for v in p.variants[1:]
    ]


def _own_of(policies: dict[str, Policy], i: int) -> Policy:
    """The pair's region i's own-optimal policy (trained there alone)."""
    return the_reference(policies, "own", (i,))


def _scripted_taxonomy(pair: str, scripted: dict) -> list[dict]:
    regions = pair_regions(pair)
    return [
        {
            "pair": pair,
            "policy": f"scripted {policy}",
            "tested_on": _short(region, regions),
            "episodes": res["episodes"],
            "crashes": res["crashes"],
        }
        for region in regions
        for policy, res in (scripted.get("regions", {}).get(region) or {})
        .get("policies", {})
        .items()
    ]


def _curves(cfg: StudyConfig, policies: dict[str, Policy], results: list[dict]) -> list[dict]:
    """Each policy's training curve's end, over seeds (in seed order, not the order the
    runs finished in)."""
    results = sorted(results, key=lambda r: r["seed"])

    return [
        {
            "pair": pair,
            "policy": policy,
            "late_mean": mean_ci([r["curve"]["late_mean"] for r in chosen], CI_LEVEL),
            "late_change": mean_ci([r["curve"]["late_change"] for r in chosen], CI_LEVEL),
            "best_steps": [r.get("best_step") for r in chosen],
        }
        for pair in cfg.pairs
        for policy in policies
        if (chosen := [r for r in results if r["pair"] == pair and r["policy"] == policy])
    ]


def references(scripted: dict, regions: list[str]) -> dict[str, dict]:
    """Per region, D's two ends on the test seeds: the parked car's mean return (0) and
    the better scripted rule's (1), with that rule's name and collision rate; a region
    whose scripted results are missing (or predate the parked car), or whose rule does no
    better than parking (no scale to read D on), has none."""
    out = {}
    for region in regions:
        found = scripted.get("regions", {}).get(region) or {}
        rules = found.get("policies", {})
        if "park" not in found or not rules:
            continue
        best = better_rule(rules, rules)
        if rules[best]["mean_return"] <= found["park"]["mean_return"]:
            continue
        out[region] = {
            "park": found["park"]["mean_return"],
            "rule": rules[best]["mean_return"],
            "rule_name": best,
            "rule_collision_rate": rules[best]["collision_rate"],
        }
    return out


def pooled_d(test: dict, tested: list[str], refs: dict) -> float:
    """D over the tested regions, pooled as APR is (sums of the regions' mean returns);
    NaN without references."""
    if not all(r in refs for r in tested):
        return float("nan")
    d = driving_score(
        sum(test[r]["mean_reward"] for r in tested),
        sum(refs[r]["park"] for r in tested),
        sum(refs[r]["rule"] for r in tested),
    )
    return float("nan") if d is None else d


def mean_over(tests: list[dict], regions: list[str], key: str) -> list[float]:
    """Per seed (a test: region -> summary), ``key``'s mean over ``regions``; NaN where a
    summary lacks it (a run recorded before the metric existed, a region with no zone)."""

    def value(summary: dict) -> float:
        v = summary.get(key)
        return float("nan") if v is None else v

    return [float(np.mean([value(t[r]) for r in regions])) for t in tests]


def _scores(tests: list[dict], tested: list[str], own: dict, gm: dict, refs: dict) -> dict:
    """Per seed: APR (both normalisations), R_c, rear-end rate, mean reward, D, mean
    speed, distance and pass rate over the tested regions (NaN where a run's summaries
    predate a metric)."""

    def over(key):
        return mean_over(tests, tested, key)

    return {
        "apr_own": [apr({r: t[r]["mean_reward"] for r in tested}, own) for t in tests],
        "apr_gm": [apr({r: t[r]["mean_reward"] for r in tested}, gm) for t in tests],
        "collision_rate": over("collision_rate"),
        "rear_end_rate": over("rear_end_rate"),
        "mean_reward": over("mean_reward"),
        "D": [pooled_d(t, tested, refs) for t in tests],
        "mean_speed": over("mean_speed"),
        "distance": over("distance"),
        "pass_rate": over("pass_rate"),
    }


SAFETY_MARGIN = 0.03  # R_c at most this much above the safer scripted policy


REAR_END_BAR = 0.01  # rear-ends of an ordinary leader per test episode


OWN_APR_BAR = 0.9  # no seed's own-region APR below this


CI_BAR = 0.06  # APR half-width for the policies trained on both regions


# the learned drivers against the rule (issue "Learned drivers that drive"): LM_i in its
# own region reaches D >= D_POOLED_BAR over the seeds, no seed below D_SEED_BAR, and
# collides at most DRIVER_MARGIN more often than the better rule (the one D's 1 is)
D_POOLED_BAR, D_SEED_BAR, DRIVER_MARGIN = 0.95, 0.85, 0.02

LOWER_BOUNDS = ("own-region APR", "D", "D pooled")  # checks whose value must reach the bar


def _meets(what: str, value: float, bar: float) -> bool:
    """Whether check ``what``'s value meets its bar: from below for the checks of
    LOWER_BOUNDS, else from above (NaN meets neither)."""
    if what in LOWER_BOUNDS:
        return bool(value >= bar - 1e-9)
    return bool(value <= bar + 1e-9)


def _seed_checks(pair, policy, tested, what, values, bar) -> list[dict]:
    """One check per seed: ``values[seed]`` against ``bar``."""
    return [
        {"pair": pair, "policy": policy, "tested_on": tested, "check": what, "seed": seed,
         "value": value, "bar": bar, "ok": _meets(what, value, bar)}
        for seed, value in enumerate(values)
    ]  # fmt: skip


def _pooled_check(pair, policy, tested, what, value, bar, seeds) -> dict:
    """One check of a value over the seeds (a mean, an interval's half-width); ``ok``
    None where there is none (no interval from one seed: not judged, so not failed)."""
    known = value is not None and value == value
    return {"pair": pair, "policy": policy, "tested_on": tested, "check": what,
            "seed": None, "value": value if known else None, "bar": bar,
            "seeds": seeds, "ok": _meets(what, value, bar) if known else None}  # fmt: skip


def _driver_checks(pair, policy, tested, row, ref: dict | None) -> list[dict]:
    """LM_i in its own region against the rule: D per seed and pooled, and R_c against
    the better rule's, per seed and pooled (none without the scripted references). The
    pooled R_c is the learner issue's bar; one seed's 100 episodes are a noisy test of it
    (a driver exactly as safe as a 4 % rule exceeds 6 % in 11 % of the seeds)."""
    if ref is None:
        return []
    rc_bar = ref["rule_collision_rate"] + DRIVER_MARGIN
    seeds = row.get("seeds")
    return [
        *_seed_checks(pair, policy, tested, "D", row["per_seed"]["D"], D_SEED_BAR),
        _pooled_check(pair, policy, tested, "D pooled", row["D"][0], D_POOLED_BAR, seeds),
        *_seed_checks(pair, policy, tested, "R_c vs the better rule",
                      row["per_seed"]["collision_rate"], rc_bar),
        _pooled_check(pair, policy, tested, "R_c pooled vs the better rule",
                      row["collision_rate"][0], rc_bar, seeds),
    ]  # fmt: skip


def safety_checks(cfg: StudyConfig, rows: list[dict], scripted: dict) -> list[dict]:
    """The learned drivers against the bars of the study's acceptance criteria, per seed:
    LM_i and GM in their own regions collide at most SAFETY_MARGIN more often than the
    safer scripted policy there and rear-end a leader in at most REAR_END_BAR of the
    episodes; no seed's own-region APR is below OWN_APR_BAR; LM_12, GM and DLE have an
    APR half-width of at most CI_BAR; LM_i drives as well as the rule (``_driver_checks``)."""
    policies, checks = study_policies(cfg), []
    for pair in cfg.pairs:
        regions = pair_regions(pair)
        refs = references(scripted.get(pair, {}), regions)
        for i, region in enumerate(regions):
            tested = _short(region, regions)
            found = scripted.get(pair, {}).get("regions", {}).get(region)
            safest = min(
                (p["collision_rate"] for p in (found or {}).get("policies", {}).values()),
                default=float("nan"),
            )
            own = _own_of(policies, i).name
            for policy in (own, the_reference(policies, "all").name):
                per_seed = _row(rows, pair, policy, tested)["per_seed"]
                checks += _seed_checks(pair, policy, tested, "R_c", per_seed["collision_rate"],
                                       safest + SAFETY_MARGIN)  # fmt: skip
                checks += _seed_checks(pair, policy, tested, "rear-end rate",
                                       per_seed["rear_end_rate"], REAR_END_BAR)  # fmt: skip
            own_row = _row(rows, pair, own, tested)
            checks += _seed_checks(pair, own, tested, "own-region APR",
                                   own_row["per_seed"]["apr_own"], OWN_APR_BAR)  # fmt: skip
            checks += _driver_checks(pair, own, tested, own_row, refs.get(region))
        both = "&".join(_short(r, regions) for r in regions)
        for policy in [p.name for p in policies.values() if len(p.trains_on) == len(regions)]:
            row = _row(rows, pair, policy, both)
            checks += _seed_checks(pair, policy, both, "own-region APR",
                                   row["per_seed"]["apr_own"], OWN_APR_BAR)  # fmt: skip
            half = row["apr_own"][1]
            checks.append(
                _pooled_check(pair, policy, both, "APR half-width", half, CI_BAR, row.get("seeds"))
            )
    return checks


def _sum_tallies(tallies: list[dict]) -> dict:
    out: dict[str, dict[str, int]] = {}
    for t in tallies:
        for kind, by_origin in t.items():
            into = out.setdefault(kind, {})
            for origin, n in by_origin.items():
                into[origin] = into.get(origin, 0) + n
    return out


def _short(region: str, regions: list[str]) -> str:
    return str(regions.index(region) + 1)


def _fmt(value, percent: bool = False, digits: int = 2) -> str:
    """(mean, half-width) as "m ± h"; "n/a" without a mean (a metric older runs lack)."""
    mean, half = value
    if mean is None or mean != mean:
        return "n/a"
    half = float("nan") if half is None else half
    if percent:
        return f"{100 * mean:.0f}%" + ("" if np.isnan(half) else f" ± {100 * half:.0f}")
    return f"{mean:.{digits}f}" + ("" if np.isnan(half) else f" ± {half:.{digits}f}")


def _references_table(pairs: list[str], scripted: dict) -> list[str]:
    """The scripted rules and the parked car on the test seeds: D's two ends."""
    lines = [
        "",
        "Scripted references on the same test seeds (no training; ± one standard error over "
        "episodes): the better rule is D = 1, the parked car (the action 'slower' at every "
        "decision) D = 0.",
        "",
        "| pair | region | policy | mean return | R_c | speed | distance (m) | passes | D |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for pair in pairs:
        for region, res in scripted.get(pair, {}).get("regions", {}).items():
            named = {**res.get("policies", {}), **({"park": res["park"]} if "park" in res else {})}
            for name, r in named.items():
                d = r.get("D")
                lines.append(
                    f"| {pair} | {region} | {name} "
                    f"| {r['mean_return']:.2f} ± {r.get('se_return', float('nan')):.2f} "
                    f"| {100 * r['collision_rate']:.0f}% "
                    f"| {_fmt((r.get('mean_speed'), None), digits=1)} "
                    f"| {_fmt((r.get('distance'), None), digits=0)} "
                    f"| {_fmt((r.get('pass_rate'), None), percent=True)} "
                    f"| {'n/a' if d is None else f'{d:.2f}'} |"
                )
    return lines


def _kinds(crashes: dict) -> list[str]:
    """One cell per crash kind: the count, and by the other vehicle's origin."""
    cells = []
    for kind in KINDS:
        by_origin = crashes.get(kind, {})
        n = sum(by_origin.values())
        detail = ", ".join(f"{o} {k}" for o, k in sorted(by_origin.items()))
        cells.append(f"{n} ({detail})" if n else "0")
    return cells


def markdown(summary: dict, brief: str | None = None) -> str:
    """The study's tables: results, the context gap (a set with an oracle), crashes by
    kind, safety checks, curves' ends. ``brief`` (the results file's path): the results
    table only (with a context gap: its rows tested on both regions, and the gap), then
    where the rest is (what ``reproduce --quick`` prints, under 60 lines)."""
    gaps = gap_table(summary.get("gaps", []), summary["ci_level"])
    if brief is None:
        parts = [
            _results_table(summary, summary["rows"]),
            gaps,
            _references_table(summary["config"]["pairs"], summary.get("scripted", {})),
            _taxonomy_table(summary.get("taxonomy", [])),
            _checks_table(summary.get("checks", [])),
            _curves_table(summary.get("curves", [])),
        ]
    else:
        rows = [r for r in summary["rows"] if "&" in r["tested_on"] or not gaps]
        judged = [c for c in summary.get("checks", []) if c["ok"] is not None]
        failed = sum(not c["ok"] for c in judged)
        rest = "the rows tested on one region, " if gaps else ""
        parts = [
            _results_table(summary, rows),
            gaps,
            ["", f"Safety checks: {failed} of {len(judged)} judged failed; they, {rest}the "
             f"crashes by kind and the training curves' ends are in {brief}"],
        ]  # fmt: skip
    return "\n".join(line for part in parts for line in part) + "\n"


def _results_table(summary: dict, rows: list[dict]) -> list[str]:
    cfg = summary["config"]
    head = (
        "QUICK PRESET: tiny budget, one seed - the numbers are noise, not findings.\n"
        if cfg["quick"]
        else ""
    )
    # a study saved before test_weights existed reads as its old value (best.pt)
    selected = cfg.get("test_weights", OLD_VALUES["test_weights"]) == "best"
    tested = (
        "Each run is tested with the weights of its best validation evaluation; the final "
        "weights' scores are in the last two columns."
        if selected
        else "Each run is tested with its final weights (the averaged policy at the end of "
        "training)."
    )
    head += (
        f"Study: {cfg['seeds']} seed(s) x {cfg['steps']} training steps per run, "
        f"{cfg['test_episodes']} test episodes per policy, region and seed; "
        f"± is the {int(100 * summary['ci_level'])}% confidence half-width over seeds "
        f"(none with one seed). {tested} D = (G - G_park) "
        "/ (G_rule - G_park): 0 drives as well as a parked car, 1 as well as the better "
        "scripted rule on the same test seeds; speed is the mean over decisions (m/s), "
        "distance the ego's progress along its route per episode, passes the share of "
        "episodes that pass the conflict zone without a collision.\n"
    )
    columns = " | final weights: APR (own) | final weights: R_c |" if selected else " |"
    lines = [
        head,
        "| pair | policy | trained on | tested on | APR (own-optimal) | APR (GM) | R_c "
        "| rear-ends | mean reward | D | speed | distance (m) | passes | params" + columns,
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|" + "---|---|" * selected,
    ]
    for row in rows:
        final = row.get("final")
        lines.append(
            f"| {row['pair']} | {row['policy']} | {row['trained_on']} | {row['tested_on']} "
            f"| {_fmt(row['apr_own'])} | {_fmt(row['apr_gm'])} "
            f"| {_fmt(row['collision_rate'], percent=True)} "
            f"| {_fmt(row['rear_end_rate'], percent=True)} | {_fmt(row['mean_reward'])} "
            f"| {_fmt(row.get('D', (None, None)))} "
            f"| {_fmt(row.get('mean_speed', (None, None)), digits=1)} "
            f"| {_fmt(row.get('distance', (None, None)), digits=0)} "
            f"| {_fmt(row.get('pass_rate', (None, None)), percent=True)} "
            f"| {row['params']:,} |"
            + (
                f" {_fmt(final['apr_own']) if final else ''} "
                f"| {_fmt(final['collision_rate'], percent=True) if final else ''} |"
                if selected
                else ""
            )
        )
    return lines


def _taxonomy_table(taxonomy: list[dict]) -> list[str]:
    lines = [
        "",
        "Crashes by kind (SUMO's collision records; summed over seeds), with the other "
        "vehicle's origin: main = entered on the ego's route, joining = from a ramp or side "
        "road onto it, crossing = never on it.",
        "",
        "| pair | policy | tested on | episodes | collisions | " + " | ".join(KINDS) + " |",
        "|---|---|---|---|---|" + "---|" * len(KINDS),
    ]
    for row in taxonomy:
        total = sum(sum(v.values()) for v in row["crashes"].values())
        lines.append(
            f"| {row['pair']} | {row['policy']} | {row['tested_on']} | {row['episodes']} "
            f"| {total} | " + " | ".join(_kinds(row["crashes"])) + " |"
        )
    return lines


# the checks whose values are rates, shown in percent
PERCENT_CHECKS = ("R_c", "rear-end rate", "R_c vs the better rule", "R_c pooled vs the better rule")


def _checks_table(checks: list[dict]) -> list[str]:
    if not checks:
        return []
    lines = [
        "",
        "Safety and driving checks (per seed; the bar for R_c is the safer scripted "
        f"policy's rate in that region + {100 * SAFETY_MARGIN:.0f} points, for 'R_c vs "
        f"the better rule' the rate of the rule D's 1 is + {100 * DRIVER_MARGIN:.0f}; "
        "'D pooled' and 'R_c pooled vs the better rule' are the means over the seeds):",
        "",
        "| pair | policy | tested on | check | values per seed | bar | passed |",
        "|---|---|---|---|---|---|---|",
    ]
    groups: dict[tuple, list[dict]] = {}
    for c in checks:
        groups.setdefault((c["pair"], c["policy"], c["tested_on"], c["check"]), []).append(c)
    for (pair, policy, tested, what), found in groups.items():
        percent = what in PERCENT_CHECKS
        digits = 1 if found[0]["seed"] is None else 0  # a mean over seeds: one decimal
        values = ", ".join(
            "n/a" if c["value"] is None or c["value"] != c["value"]
            else (f"{100 * c['value']:.{digits}f}%" if percent else f"{c['value']:.2f}")
            for c in found
        )  # fmt: skip
        bar = found[0]["bar"]
        bar_text = f"{100 * bar:.{digits}f}%" if percent else f"{bar:.2f}"
        bound = ">=" if what in LOWER_BOUNDS else "<="
        lines.append(
            f"| {pair} | {policy} | {tested} | {what} | {values} | {bound} {bar_text} "
            f"| {_passed(found)} |"
        )
    return lines


def _passed(found: list[dict]) -> str:
    """The judged checks passed, as k/n; "n/a (1 seed)" where none could be judged."""
    judged = [c for c in found if c["ok"] is not None]
    if judged:
        return f"{sum(c['ok'] for c in judged)}/{len(judged)}"
    seeds = found[0].get("seeds")
    return "n/a (1 seed)" if seeds == 1 else "n/a (no interval)"


def _curves_table(curves: list[dict]) -> list[str]:
    lines = [
        "",
        "Training curves' end (mean evaluation reward over the policy's training regions, "
        "on the validation seeds): the last quarter of the evaluations, and its change from "
        "the quarter before; the step of each seed's tested weights (its best validation "
        "evaluation's, or its last).",
        "",
        "| pair | policy | curve, last quarter | change from the quarter before "
        "| tested weights' step |",
        "|---|---|---|---|---|",
    ]
    for row in curves:
        best = ", ".join(str(b) for b in row.get("best_steps", []))
        lines.append(
            f"| {row['pair']} | {row['policy']} | {_fmt(row['late_mean'])} "
            f"| {_fmt(row['late_change'])} | {best} |"
        )
    return lines
