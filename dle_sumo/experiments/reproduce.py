"""``dle-sumo reproduce``: the paper's study (Tables II-III, Figs. "Training Process" and
"Test results in a specific region") on the shipped region pairs.

Every policy of Table II (LM_1, LM_2, LM_12, GM, DLE) is trained on a pair's regions with
several seeds, in parallel processes (libsumo holds one simulation per process), then
tested on each region of the pair on fixed test seeds shared by all policies. DLE is
tested with local data and, to show what the data adds, without. Each finished run
writes ``test.json``; an interrupted study reuses finished runs and resumes the others
from their checkpoints.

Output folder: ``<pair>/<policy>/seed_<k>/`` run directories, ``results.json``,
``results.md`` (the table), ``params.json`` (parameter count against n_s).
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np

from dle_sumo.errors import DLEError, nonneg_int, positive_int, writable_dir
from dle_sumo.experiments.executors import EXECUTORS, import_ray, run_jobs
from dle_sumo.experiments.metrics import apr

# Table II: policy -> (agent, indices of the pair's regions it trains on)
POLICIES = {
    "LM_1": ("lm", (0,)),
    "LM_2": ("lm", (1,)),
    "LM_12": ("lm", (0, 1)),
    "GM": ("gm", (0, 1)),
    "DLE": ("dle", (0, 1)),
}
CASE_POLICIES = ("LM_12", "DLE")  # the case study compares these two
CASE_SEED = 3_000_000  # its one fixed episode seed
CI_LEVEL = 0.9


@dataclass(frozen=True)
class StudyConfig:
    """The full study's defaults; ``QUICK`` is the few-minutes preset."""

    pairs: tuple[str, ...] = ()  # empty: every pair of the shipped regions
    seeds: int = 3
    steps: int = 40_000  # env steps of training per run
    test_episodes: int = 100  # per policy, region and seed
    eval_every: int = 5_000  # training-curve / validation evaluations ...
    eval_episodes: int = 20  # ... of this many episodes per region (validation seeds)
    jobs: int = 0  # parallel processes; 0: one per CPU core
    executor: str = "pool"  # or "ray": each run a Ray task of one CPU (executors.py)
    address: str | None = None  # Ray: an existing cluster's address; None: a local Ray
    out: str = "results/study"
    quick: bool = False


QUICK = {"seeds": 1, "steps": 3_000, "test_episodes": 10, "eval_every": 1_000, "eval_episodes": 3}


def pair_regions(pair: str) -> list[str]:
    from dle_sumo.regions import regions_of_pair

    regions = [r.id for r in regions_of_pair(pair)]
    if len(regions) != 2:
        raise DLEError(f"pair '{pair}' has {len(regions)} shipped regions; the study needs two")
    return regions


def jobs_of(cfg: StudyConfig) -> list[dict]:
    jobs = []
    for pair in cfg.pairs:
        regions = pair_regions(pair)
        for policy, (agent, used) in POLICIES.items():
            for seed in range(cfg.seeds):
                jobs.append(
                    {
                        "pair": pair,
                        "regions": regions,
                        "policy": policy,
                        "agent": agent,
                        "train_regions": [regions[i] for i in used],
                        "seed": seed,
                        "dir": str(Path(cfg.out) / pair / policy / f"seed_{seed}"),
                        "steps": cfg.steps,
                        "test_episodes": cfg.test_episodes,
                        "eval_every": cfg.eval_every,
                        "eval_episodes": cfg.eval_episodes,
                    }
                )
    # the slowest runs (several regions, bigger models) first: better packing on few cores
    jobs = sorted(jobs, key=lambda j: (-len(j["train_regions"]), j["agent"] == "lm"))
    for pair in cfg.pairs:  # the scripted policies: no training, 400 episodes a pair
        jobs.append(
            {
                "kind": "scripted",
                "pair": pair,
                "regions": pair_regions(pair),
                "dir": str(Path(cfg.out) / pair),
                "test_episodes": cfg.test_episodes,
            }
        )
    return jobs


def run_job(job: dict) -> dict:
    """Trains (or resumes) one run, tests it, records the case-study episode."""
    from dle_sumo.experiments.evaluate import evaluate
    from dle_sumo.experiments.setup import make_env
    from dle_sumo.experiments.train import TrainConfig, train

    run_dir = Path(job["dir"])
    done_file = run_dir / "test.json"
    if done_file.is_file():
        try:
            result = json.loads(done_file.read_text())
        except json.JSONDecodeError:
            done_file.unlink()  # written atomically, so only a hand-edited file is broken
        else:
            if "curve" not in result:  # written before the curves' end was recorded
                result["curve"] = curve_end(run_dir / "evals.jsonl")
                _write(done_file, _json(result))
            return result
    if job.get("kind") == "scripted":
        return run_scripted(job)
    cfg = TrainConfig(
        agent=job["agent"],
        regions=tuple(job["train_regions"]),
        steps=job["steps"],
        out=str(run_dir),
        seed=job["seed"],
        eval_every=job["eval_every"],
        eval_episodes=job["eval_episodes"],
        checkpoint_every=job["eval_every"],
        progress=False,
    )
    resume = (run_dir / "checkpoint.pt").is_file()
    if run_dir.exists() and not resume:
        shutil.rmtree(run_dir)  # killed before its first checkpoint: nothing to keep
    start = time.perf_counter()
    env = make_env(job["regions"], cfg.env_config)
    try:
        train(cfg, env=env, resume=resume)

        def test(which: str, local: bool | None = None) -> dict:
            return evaluate(
                run_dir, job["regions"], job["test_episodes"], local, env=env, which=which
            )

        # the policy tested is the one of the best validation evaluation; the final
        # weights are tested beside it, so the selection can be judged
        tests = {"default": test("best")}
        selected_final = tests["default"]["trained_steps"] == job["steps"]
        tests["final"] = tests["default"] if selected_final else test("final")
        if job["agent"] == "dle":
            tests["nolocal"] = test("best", local=False)
        if job["policy"] in CASE_POLICIES:
            case = case_study(run_dir, job["regions"][-1], env)
            (run_dir / "case_study.json").write_text(json.dumps(case))
    finally:
        env.close()
    result = {
        **{k: job[k] for k in ("pair", "policy", "agent", "train_regions", "seed", "steps")},
        "params": tests["default"]["params"],
        "best_step": tests["default"]["trained_steps"],
        "wall_s": time.perf_counter() - start,
        "tests": {
            name: {r: _summary(v) for r, v in t["regions"].items()} for name, t in tests.items()
        },
        "decision_latency_ms_median": tests["default"]["decision_latency_ms_median"],
        "curve": curve_end(run_dir / "evals.jsonl"),
    }
    _write(done_file, _json(result))
    return result


def curve_end(evals_path: Path) -> dict:
    """The training curve's end: its mean over the last quarter of the evaluations and
    the change from the quarter before. A change within the noise is what "converged"
    means in the results."""
    rewards = [json.loads(line)["mean_reward"] for line in evals_path.read_text().splitlines()]
    q = max(1, len(rewards) // 4)
    last, before = rewards[-q:], rewards[-2 * q : -q] or rewards[-q:]
    return {
        "late_mean": float(np.mean(last)),
        "late_change": float(np.mean(last) - np.mean(before)),
    }


def _summary(region_result: dict) -> dict:
    keys = (
        "mean_reward",
        "collision_rate",
        "rear_end_rate",
        "crashes",
        "mean_speed",
        "lane_changes_per_episode",
    )
    return {k: region_result[k] for k in keys}


def run_scripted(job: dict) -> dict:
    """The region check's scripted policies on the study's test seeds: the safety bar
    the learned drivers are held to."""
    from dle_sumo.experiments.evaluate import EVAL_SEED_BASE
    from dle_sumo.experiments.region_check import compare_policies
    from dle_sumo.experiments.setup import make_env

    path = Path(job["dir"]) / "scripted.json"
    if path.is_file():
        return json.loads(path.read_text())
    start = time.perf_counter()
    env = make_env(job["regions"])
    try:
        found = [
            compare_policies(r, job["test_episodes"], EVAL_SEED_BASE, env=env)
            for r in job["regions"]
        ]
    finally:
        env.close()
    result = {
        "pair": job["pair"],
        "policy": "scripted",
        "regions": {r["region"]: r for r in found},
        "wall_s": time.perf_counter() - start,
    }
    path.parent.mkdir(parents=True, exist_ok=True)
    _write(path, _json(result))
    return result


def case_study(run_dir: Path, region: str, env) -> dict:
    """One greedy episode on a fixed seed, step by step: the ego's path and decisions."""
    from dle_sumo.experiments.evaluate import load_policy
    from dle_sumo.experiments.runner import run_episode

    agent, _ = load_policy(run_dir)
    steps = []

    def policy(obs, info):
        return agent.act(obs, info, 0.0, None)

    def record(info, action):
        steps.append(
            {
                "t": info["step"],
                "x": info["ego_position"][0],
                "y": info["ego_position"][1],
                "speed": info["speed"],
                "heading": info["ego_heading"],
                "lane": info["ego_lane"],
                "action": action,
                "crashed": info["crashed"],
            }
        )

    def on_reset(obs, info):
        record(info, None)

    def on_step(obs, action, reward, next_obs, terminated, truncated, info):
        record(info, int(action))

    stats = run_episode(
        env,
        policy,
        seed=CASE_SEED,
        options={"region": region, "local_data": agent.use_local},
        on_reset=on_reset,
        on_step=on_step,
    )
    return {"region": region, "seed": CASE_SEED, "episode": stats.to_dict(), "steps": steps}


# -- the table ---------------------------------------------------------------------------
def summarise(cfg: StudyConfig, results: list[dict]) -> dict:
    """APR (two normalisations), R_c, rear-ends and the crash taxonomy per policy and
    test set, with CIs over seeds; the final weights' scores beside the selected ones;
    the scripted policies' results; and the issue's safety checks per seed."""
    from dle_sumo.experiments.metrics import mean_ci

    scripted = {r["pair"]: r for r in results if r.get("policy") == "scripted"}
    results = [r for r in results if r.get("policy") != "scripted"]
    rows, taxonomy = [], []
    for pair in cfg.pairs:
        regions = pair_regions(pair)
        runs = [r for r in results if r["pair"] == pair]

        def means(policy, test="default", runs=runs):
            """Per seed: region -> that test's summary."""
            chosen = sorted((r for r in runs if r["policy"] == policy), key=lambda r: r["seed"])
            return [r["tests"][test] for r in chosen]

        own = {r: np.mean([t[r]["mean_reward"] for t in means(POLICIES_OWN[i])])
               for i, r in enumerate(regions)}  # fmt: skip
        gm = {r: np.mean([t[r]["mean_reward"] for t in means("GM")]) for r in regions}
        entries = [(p, "default") for p in POLICIES] + [("DLE", "nolocal")]
        for policy, test in entries:
            name = policy if test == "default" else "DLE (no local data)"
            per_seed = means(policy, test)
            trained = next(r["train_regions"] for r in runs if r["policy"] == policy)
            for tested in (regions, *([r] for r in regions)):
                values = _scores(per_seed, tested, own, gm)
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
                if test == "default":  # the final weights, for judging the selection
                    final = _scores(means(policy, "final"), tested, own, gm)
                    row["final"] = {k: mean_ci(v, CI_LEVEL) for k, v in final.items()}
                rows.append(row)
            for region in regions:  # the crash taxonomy, summed over seeds
                taxonomy.append(
                    {
                        "pair": pair,
                        "policy": name,
                        "tested_on": _short(region, regions),
                        "episodes": cfg.test_episodes * len(per_seed),
                        "crashes": _sum_tallies([t[region]["crashes"] for t in per_seed]),
                    }
                )
        for region in regions:
            found = scripted.get(pair, {}).get("regions", {}).get(region)
            for policy, res in (found or {}).get("policies", {}).items():
                taxonomy.append(
                    {
                        "pair": pair,
                        "policy": f"scripted {policy}",
                        "tested_on": _short(region, regions),
                        "episodes": res["episodes"],
                        "crashes": res["crashes"],
                    }
                )
    curves = [
        {
            "pair": pair,
            "policy": policy,
            "late_mean": mean_ci([r["curve"]["late_mean"] for r in chosen], CI_LEVEL),
            "late_change": mean_ci([r["curve"]["late_change"] for r in chosen], CI_LEVEL),
            "best_steps": [r.get("best_step") for r in chosen],
        }
        for pair in cfg.pairs
        for policy in POLICIES
        if (chosen := [r for r in results if r["pair"] == pair and r["policy"] == policy])
    ]
    return {
        "config": asdict(cfg),
        "ci_level": CI_LEVEL,
        "rows": rows,
        "curves": curves,
        "taxonomy": taxonomy,
        "scripted": scripted,
        "checks": safety_checks(cfg, rows, scripted),
    }


def _scores(tests: list[dict], tested: list[str], own: dict, gm: dict) -> dict:
    """Per seed: APR (both normalisations), R_c, rear-end rate and mean reward over the
    tested regions."""

    def over(key):
        return [float(np.mean([t[r][key] for r in tested])) for t in tests]

    return {
        "apr_own": [apr({r: t[r]["mean_reward"] for r in tested}, own) for t in tests],
        "apr_gm": [apr({r: t[r]["mean_reward"] for r in tested}, gm) for t in tests],
        "collision_rate": over("collision_rate"),
        "rear_end_rate": over("rear_end_rate"),
        "mean_reward": over("mean_reward"),
    }


SAFETY_MARGIN = 0.03  # R_c at most this much above the safer scripted policy
REAR_END_BAR = 0.01  # rear-ends of an ordinary leader per test episode
OWN_APR_BAR = 0.9  # no seed's own-region APR below this
CI_BAR = 0.06  # APR half-width for the policies trained on both regions


def safety_checks(cfg: StudyConfig, rows: list[dict], scripted: dict) -> list[dict]:
    """The learned drivers against the bars of the study's acceptance criteria, per seed:
    LM_i and GM in their own regions collide at most SAFETY_MARGIN more often than the
    safer scripted policy there and rear-end a leader in at most REAR_END_BAR of the
    episodes; no seed's own-region APR is below OWN_APR_BAR; LM_12, GM and DLE have an
    APR half-width of at most CI_BAR."""
    checks = []

    def row_of(pair, policy, tested):
        return next(
            r for r in rows
            if r["pair"] == pair and r["policy"] == policy and r["tested_on"] == tested
        )  # fmt: skip

    def add(pair, policy, tested, what, values, bar, upper=True):
        for seed, value in enumerate(values):
            ok = value <= bar + 1e-9 if upper else value >= bar - 1e-9
            checks.append(
                {"pair": pair, "policy": policy, "tested_on": tested, "check": what,
                 "seed": seed, "value": value, "bar": bar, "ok": bool(ok)}
            )  # fmt: skip

    for pair in cfg.pairs:
        regions = pair_regions(pair)
        for i, region in enumerate(regions):
            tested = _short(region, regions)
            found = scripted.get(pair, {}).get("regions", {}).get(region)
            safest = min(
                (p["collision_rate"] for p in (found or {}).get("policies", {}).values()),
                default=float("nan"),
            )
            for policy in (POLICIES_OWN[i], "GM"):
                row = row_of(pair, policy, tested)
                add(pair, policy, tested, "R_c", row["per_seed"]["collision_rate"],
                    safest + SAFETY_MARGIN)  # fmt: skip
                add(pair, policy, tested, "rear-end rate", row["per_seed"]["rear_end_rate"],
                    REAR_END_BAR)  # fmt: skip
            own_row = row_of(pair, POLICIES_OWN[i], tested)
            add(pair, POLICIES_OWN[i], tested, "own-region APR", own_row["per_seed"]["apr_own"],
                OWN_APR_BAR, upper=False)  # fmt: skip
        both = "&".join(_short(r, regions) for r in regions)
        for policy in ("LM_12", "GM", "DLE"):
            row = row_of(pair, policy, both)
            add(pair, policy, both, "own-region APR", row["per_seed"]["apr_own"], OWN_APR_BAR,
                upper=False)  # fmt: skip
            half = row["apr_own"][1]
            checks.append(
                {"pair": pair, "policy": policy, "tested_on": both, "check": "APR half-width",
                 "seed": None, "value": half, "bar": CI_BAR,
                 "ok": bool(half == half and half <= CI_BAR + 1e-9)}
            )  # fmt: skip
    return checks


def _sum_tallies(tallies: list[dict]) -> dict:
    out: dict[str, dict[str, int]] = {}
    for t in tallies:
        for kind, by_origin in t.items():
            into = out.setdefault(kind, {})
            for origin, n in by_origin.items():
                into[origin] = into.get(origin, 0) + n
    return out


POLICIES_OWN = ("LM_1", "LM_2")  # the regions' own optimal policies, by region index


def _short(region: str, regions: list[str]) -> str:
    return str(regions.index(region) + 1)


def _fmt(value: tuple[float, float | None], percent: bool = False) -> str:
    mean, half = value
    half = float("nan") if half is None else half
    if percent:
        return f"{100 * mean:.0f}%" + ("" if np.isnan(half) else f" ± {100 * half:.0f}")
    return f"{mean:.2f}" + ("" if np.isnan(half) else f" ± {half:.2f}")


def _kinds(crashes: dict) -> list[str]:
    """One cell per crash kind: the count, and by the other vehicle's origin."""
    from dle_sumo.env.crashes import KINDS

    cells = []
    for kind in KINDS:
        by_origin = crashes.get(kind, {})
        n = sum(by_origin.values())
        detail = ", ".join(f"{o} {k}" for o, k in sorted(by_origin.items()))
        cells.append(f"{n} ({detail})" if n else "0")
    return cells


def markdown(summary: dict) -> str:
    from dle_sumo.env.crashes import KINDS

    cfg = summary["config"]
    head = (
        f"Study: {cfg['seeds']} seed(s) x {cfg['steps']} training steps per run, "
        f"{cfg['test_episodes']} test episodes per policy, region and seed; "
        f"± is the {int(100 * summary['ci_level'])}% confidence half-width over seeds "
        "(none with one seed). Each run is tested with the weights of its best validation "
        "evaluation; the final weights' scores are in the last two columns.\n"
    )
    if cfg["quick"]:
        head += "QUICK PRESET: tiny budget, one seed - the numbers are noise, not findings.\n"
    lines = [
        head,
        "| pair | policy | trained on | tested on | APR (own-optimal) | APR (GM) | R_c "
        "| rear-ends | mean reward | params | final weights: APR (own) | final weights: R_c |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for row in summary["rows"]:
        final = row.get("final")
        lines.append(
            f"| {row['pair']} | {row['policy']} | {row['trained_on']} | {row['tested_on']} "
            f"| {_fmt(row['apr_own'])} | {_fmt(row['apr_gm'])} "
            f"| {_fmt(row['collision_rate'], percent=True)} "
            f"| {_fmt(row['rear_end_rate'], percent=True)} | {_fmt(row['mean_reward'])} "
            f"| {row['params']:,} | {_fmt(final['apr_own']) if final else ''} "
            f"| {_fmt(final['collision_rate'], percent=True) if final else ''} |"
        )
    lines += [
        "",
        "Crashes by kind (SUMO's collision records; summed over seeds), with the other "
        "vehicle's origin: main = entered on the ego's route, joining = from a ramp or side "
        "road onto it, crossing = never on it.",
        "",
        "| pair | policy | tested on | episodes | collisions | " + " | ".join(KINDS) + " |",
        "|---|---|---|---|---|" + "---|" * len(KINDS),
    ]
    for row in summary.get("taxonomy", []):
        total = sum(sum(v.values()) for v in row["crashes"].values())
        lines.append(
            f"| {row['pair']} | {row['policy']} | {row['tested_on']} | {row['episodes']} "
            f"| {total} | " + " | ".join(_kinds(row["crashes"])) + " |"
        )
    checks = summary.get("checks", [])
    if checks:
        lines += [
            "",
            "Safety checks (per seed; the bar for R_c is the safer scripted policy's rate "
            f"in that region + {100 * SAFETY_MARGIN:.0f} points):",
            "",
            "| pair | policy | tested on | check | values per seed | bar | passed |",
            "|---|---|---|---|---|---|---|",
        ]
        groups: dict[tuple, list[dict]] = {}
        for c in checks:
            groups.setdefault((c["pair"], c["policy"], c["tested_on"], c["check"]), []).append(c)
        for (pair, policy, tested, what), found in groups.items():
            percent = what in ("R_c", "rear-end rate")
            values = ", ".join(
                "n/a" if c["value"] is None or c["value"] != c["value"]
                else (f"{100 * c['value']:.0f}%" if percent else f"{c['value']:.2f}")
                for c in found
            )  # fmt: skip
            bar = found[0]["bar"]
            bar_text = f"{100 * bar:.0f}%" if percent else f"{bar:.2f}"
            bound = "<=" if what != "own-region APR" else ">="
            passed = sum(c["ok"] for c in found)
            lines.append(
                f"| {pair} | {policy} | {tested} | {what} | {values} | {bound} {bar_text} "
                f"| {passed}/{len(found)} |"
            )
    lines += [
        "",
        "Training curves' end (mean evaluation reward over the policy's training regions, "
        "on the validation seeds): the last quarter of the evaluations, and its change from "
        "the quarter before; the step of each seed's best validation evaluation.",
        "",
        "| pair | policy | curve, last quarter | change from the quarter before | best at step |",
        "|---|---|---|---|---|",
    ]
    for row in summary.get("curves", []):
        best = ", ".join(str(b) for b in row.get("best_steps", []))
        lines.append(
            f"| {row['pair']} | {row['policy']} | {_fmt(row['late_mean'])} "
            f"| {_fmt(row['late_change'])} | {best} |"
        )
    return "\n".join(lines) + "\n"


def params_against_regions(max_regions: int = 8) -> dict:
    """Parameter counts of GM and DLE for n_s = 1..max_regions (GM grows, DLE does not)."""
    from dle_sumo.agents.config import AgentConfig
    from dle_sumo.agents.factory import make_agent

    counts = {"n_s": [], "GM": [], "DLE": [], "LM": []}
    for n in range(1, max_regions + 1):
        regions = [f"region_{i}" for i in range(n)]
        counts["n_s"].append(n)
        for name, kind in (("GM", "gm"), ("DLE", "dle"), ("LM", "lm")):
            counts[name].append(make_agent(kind, AgentConfig(), regions).n_params())
    return counts


def _json(data) -> str:
    """Strict JSON: NaN (a one-seed interval has no width) is written as null."""

    def clean(x):
        if isinstance(x, float) and x != x:
            return None
        if isinstance(x, dict):
            return {k: clean(v) for k, v in x.items()}
        if isinstance(x, list | tuple):
            return [clean(v) for v in x]
        return x

    return json.dumps(clean(data), indent=2, allow_nan=False)


def _write(path: Path, text: str) -> None:
    from dle_sumo.agents.checkpoint import write_text_atomic

    write_text_atomic(path, text)


def reproduce(cfg: StudyConfig) -> dict:
    if not cfg.pairs:
        from dle_sumo.regions import shipped_pairs

        cfg = replace(cfg, pairs=tuple(shipped_pairs()))
    out = Path(cfg.out)
    out.mkdir(parents=True, exist_ok=True)
    jobs = jobs_of(cfg)
    _remove_stale_temps(out, jobs)
    _check_settings(out, cfg)
    workers = cfg.jobs or os.cpu_count() or 1
    start = time.perf_counter()
    results = []
    from tqdm import tqdm

    bar = tqdm(total=len(jobs), desc="study runs", unit="run")
    runs = run_jobs(run_job, jobs, cfg.executor, cfg.jobs, cfg.address)
    try:
        for result in runs:
            results.append(result)
            seed = f" seed {result['seed']}" if "seed" in result else ""
            bar.set_postfix_str(f"{result['pair']} {result['policy']}{seed}")
            bar.update()
    finally:  # a failed or interrupted run stops the study, not after the whole queue
        runs.close()
        bar.close()
    summary = summarise(cfg, results)
    summary["wall_s"] = time.perf_counter() - start  # this invocation (reused runs are free)
    summary["workers"] = workers if cfg.executor == "pool" else None  # Ray: the cluster's
    summary["executor"] = cfg.executor
    summary["run_seconds_total"] = sum(r["wall_s"] for r in results)  # what the runs took
    _write(out / "results.json", _json(summary))
    _write(out / "results.md", markdown(summary))
    _write(out / "params.json", _json(params_against_regions()))
    return summary


# what a study writes atomically (older versions' temporaries were NAME.tmp)
STUDY_FILES = (
    "results.json",
    "results.md",
    "params.json",
    "study.json",
    "test.json",
    "scripted.json",
)


def _remove_stale_temps(out: Path, jobs: list[dict]) -> None:
    """The temporaries of writes a killed study cut short, in the folders it writes."""
    from dle_sumo.agents.checkpoint import remove_stale_temps

    for folder in {out, *(Path(job["dir"]) for job in jobs)}:
        remove_stale_temps(folder, STUDY_FILES)


def _check_settings(out: Path, cfg: StudyConfig) -> None:
    """An interrupted study resumes only with the settings it was started with."""
    from dle_sumo.agents.config import AgentConfig
    from dle_sumo.env.config import EnvConfig, differences

    settings = out / "study.json"
    where = ("jobs", "pairs", "out", "executor", "address")  # where runs go, not what they are
    mine = {k: v for k, v in asdict(cfg).items() if k not in where}
    mine["agent_config"] = AgentConfig().to_dict()  # the learners' defaults the runs use
    mine["env_config"] = json.loads(json.dumps(EnvConfig().to_dict()))  # and the env's
    if settings.is_file():
        try:
            theirs = json.loads(settings.read_text())
        except json.JSONDecodeError as exc:
            raise DLEError(
                f"{settings}: malformed ({exc}); delete it or use another --out"
            ) from None
        diff = ", ".join(differences(theirs, mine)) if isinstance(theirs, dict) else "?"
        if diff:
            raise DLEError(
                f"{out}: holds a study made with other settings ({diff}); "
                "use another --out or delete it"
            )
    else:
        _write(settings, json.dumps(mine, indent=2))


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--pair", default="all", help="a pair of shipped regions, or all (default)")
    p.add_argument(
        "--seeds", type=positive_int, help=f"training seeds (default {StudyConfig.seeds})"
    )
    p.add_argument(
        "--steps", type=positive_int, help=f"env steps per run (default {StudyConfig.steps})"
    )
    p.add_argument(
        "--episodes", type=positive_int, help="test episodes per policy, region and seed"
    )
    p.add_argument("--jobs", type=nonneg_int, default=0, help="parallel processes (default: cores)")
    p.add_argument(
        "--out", type=Path, help="results folder (default results/study, or results/quick)"
    )
    p.add_argument("--quick", action="store_true", help="a few-minutes preset (noisy)")
    p.add_argument(
        "--executor", choices=EXECUTORS, default="pool", help="pool (default) or ray (extra)"
    )
    p.add_argument("--address", help="--executor ray: a Ray cluster's address (default: local)")


def main(args: argparse.Namespace) -> int:
    if args.jobs < 0:
        raise DLEError(f"--jobs must be 0 (one per core) or positive, got {args.jobs}")
    cfg = StudyConfig(**(QUICK if args.quick else {}), quick=args.quick, jobs=args.jobs)
    cfg = replace(cfg, executor=args.executor, address=args.address)
    if args.executor == "ray":
        import_ray()  # not installed: one line now, not after the setup
    elif args.address:
        raise DLEError("--address needs --executor ray")
    from dle_sumo.regions import shipped_pairs

    cfg = replace(cfg, pairs=tuple(shipped_pairs()) if args.pair == "all" else (args.pair,))
    for name, field_name in (("seeds", "seeds"), ("steps", "steps"), ("episodes", "test_episodes")):
        value = getattr(args, name)
        if value is not None:
            if value <= 0:
                raise DLEError(f"--{name} must be positive, got {value}")
            cfg = replace(cfg, **{field_name: value})
    cfg = replace(cfg, out=str(args.out or ("results/quick" if args.quick else cfg.out)))
    for pair in cfg.pairs:
        pair_regions(pair)  # unknown pairs fail before any work starts
    writable_dir(cfg.out)  # a file or an unwritable place fails now, not after the runs
    summary = reproduce(cfg)
    print(markdown(summary))
    where = "Ray" if cfg.executor == "ray" else f"{summary['workers']} processes"
    print(f"wall time {summary['wall_s']:.0f} s on {where}; "
          f"results in {cfg.out}")  # fmt: skip
    return 0
