"""``dle-sumo evaluate RUN_DIR``: a trained policy's greedy episodes on fixed seeds.

Per region: mean episode reward with a 95% confidence interval (Student t), collision
rate, rear-end rate and the crashes by kind with the other vehicle's origin
(``env/crashes.py``), mean speed, lane changes per episode; plus the policy's parameter
count and its decision latency (median and p99 of one greedy decision, observation to
action, on this machine). ``--model best`` (default) tests the best validation
evaluation's weights, ``--model final`` the last ones. Training's periodic evaluation uses
the same ``evaluate_agent``, on the validation seeds.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from dle_sumo.agents.checkpoint import load
from dle_sumo.agents.config import AgentConfig
from dle_sumo.agents.factory import make_agent
from dle_sumo.checks import positive_int, region_list, writable_dir
from dle_sumo.env import crashes, spec
from dle_sumo.env.config import EnvConfig
from dle_sumo.errors import DLEError
from dle_sumo.experiments.runner import run_episode
from dle_sumo.regions import distinct_regions

EVAL_SEED_BASE = 1_000_000  # final evaluations: seeds 1_000_000 + i, the same for all runs
CURVE_SEED_BASE = 2_000_000  # training-curve evaluations: 2_000_000 + i


def t_quantile(p: float, dof: int) -> float:
    """Student t quantile: exact for 1 and 2 degrees of freedom (2 or 3 seeds), else the
    Cornish-Fisher expansion around the normal (within 1 % from 3 on)."""
    if dof <= 0:
        return float("nan")
    if dof == 1:
        return math.tan(math.pi * (p - 0.5))
    if dof == 2:
        return (2 * p - 1) * math.sqrt(2 / (4 * p * (1 - p)))
    z = _normal_quantile(p)
    g1 = (z**3 + z) / 4
    g2 = (5 * z**5 + 16 * z**3 + 3 * z) / 96
    g3 = (3 * z**7 + 19 * z**5 + 17 * z**3 - 15 * z) / 384
    return z + g1 / dof + g2 / dof**2 + g3 / dof**3


def _normal_quantile(p: float) -> float:
    lo, hi = -10.0, 10.0
    for _ in range(80):  # bisection on the normal CDF: exact enough, no scipy needed
        mid = (lo + hi) / 2
        if 0.5 * (1 + math.erf(mid / math.sqrt(2))) < p:
            lo = mid
        else:
            hi = mid
    return (lo + hi) / 2


def mean_ci(values, level: float = 0.95) -> tuple[float, float]:
    """(mean, half-width of the two-sided ``level`` confidence interval)."""
    x = np.asarray(values, dtype=float)
    if x.size < 2:
        return float(x.mean()) if x.size else float("nan"), float("nan")
    half = t_quantile(0.5 + level / 2, x.size - 1) * x.std(ddof=1) / math.sqrt(x.size)
    return float(x.mean()), float(half)


def evaluate_agent(env, agent, regions, episodes, local, seed_base, level=0.95) -> dict:
    """Greedy episodes on seeds seed_base + i in each region; per-region summaries."""
    out, latencies = {}, []

    def policy(obs, info):
        return agent.act(obs, info, 0.0, None)

    for region in regions:
        runs = [
            run_episode(
                env,
                policy,
                seed=seed_base + i,
                options={"region": region, "local_data": bool(local)},
                time_policy=True,
            )
            for i in range(episodes)
        ]
        for r in runs:
            latencies.extend(r.policy_seconds)
        mean, half = mean_ci([r.reward for r in runs], level)
        out[region] = {
            "episodes": episodes,
            "mean_reward": mean,
            "ci_level": level,
            "ci_half_width": half,
            "collision_rate": float(np.mean([r.crashed for r in runs])),
            "crashes": crashes.tally([r.crash for r in runs]),
            "rear_end_rate": crashes.share([r.crash for r in runs], "rear_end"),
            "mean_speed": float(np.mean([r.mean_speed for r in runs])),
            "lane_changes_per_episode": float(np.mean([r.lane_changes for r in runs])),
            "mean_steps": float(np.mean([r.steps for r in runs])),
            "rewards": [r.reward for r in runs],
        }
    ms = np.asarray(latencies) * 1000.0
    latency = {
        "decision_latency_ms_median": float(np.median(ms)) if ms.size else float("nan"),
        "decision_latency_ms_p99": float(np.percentile(ms, 99)) if ms.size else float("nan"),
    }
    return {"regions": out, **latency}


MODELS = {"best": "best.pt", "final": "model.pt"}  # which saved policy of a run


def load_policy(run_dir: Path, device: str = "cpu", which: str = "best"):
    """The agent of a run directory with the chosen saved policy weights: ``best`` (the
    best validation evaluation; the final weights where a run has none) or ``final``."""
    path = Path(run_dir) / MODELS[which]
    if which == "best" and not path.is_file():  # a run of an older version, or a tiny one
        path = Path(run_dir) / MODELS["final"]
        which = "final"
    if not path.is_file():
        raise DLEError(f"{path}: no saved model (is {run_dir} a training run directory?)")
    saved = load(path, device, keys=("agent_config", "agent", "regions", "policy", "step"))
    problem = spec.layout_differences(saved.get("layout"))
    if problem:
        raise DLEError(f"{path}: cannot be run by this code: {problem}; retrain the run")
    if "env_config" not in saved:
        raise DLEError(f"{path}: records no env settings (saved by an older dle-sumo); retrain")
    saved["env_config"] = EnvConfig.from_dict(saved["env_config"], f"{path}: env_config")
    cfg = AgentConfig.from_dict(saved["agent_config"], f"{path}: agent_config")
    agent = make_agent(saved["agent"], cfg, saved["regions"], device)
    agent.load_policy_state_dict(saved["policy"])
    agent.policy.eval()
    saved["model"] = which  # the weights actually loaded
    return agent, saved


def evaluate(
    run_dir: Path,
    regions: list[str],
    episodes: int = 100,
    local: bool | None = None,
    *,
    env=None,
    device: str = "cpu",
    seed_base: int = EVAL_SEED_BASE,
    write: bool = True,
    which: str = "best",
) -> dict:
    """Evaluates a run's policy; ``local=None`` means the agent's own choice (DLE: with
    local data; LM and GM: without); ``which``: the best-validation or the final weights.
    Writes ``evaluation_<which>_<local>_<regions>.json``."""
    from dle_sumo.experiments.train import check_env_config, make_env, set_threads

    set_threads(1)
    run_dir = Path(run_dir)
    agent, saved = load_policy(run_dir, device, which)
    local = agent.use_local if local is None else bool(local)
    own_env = env is None
    env = make_env(regions, saved["env_config"]) if own_env else env
    check_env_config(env, saved["env_config"], f"the model of {run_dir}")
    try:
        result = evaluate_agent(env, agent, regions, episodes, local, seed_base)
    finally:
        if own_env:
            env.close()
    result = {
        "run": str(run_dir),
        "agent": saved["agent"],
        "trained_regions": saved["regions"],
        "trained_steps": saved["step"],
        "model": saved["model"],
        "local_data": local,
        "params": agent.n_params(),
        **result,
    }
    if write:
        tags = "+".join(Path(r).name for r in regions)  # a region may be given as a folder
        name = f"evaluation_{saved['model']}_{'local' if local else 'nolocal'}_{tags}.json"
        (run_dir / name).write_text(json.dumps(result, indent=2))
    return result


def add_arguments(parser) -> None:
    import argparse

    parser.add_argument("run_dir", type=Path, help="a training run directory")
    parser.add_argument("--regions", required=True, help="comma-separated region names")
    parser.add_argument("--episodes", type=positive_int, default=100)
    parser.add_argument(
        "--local",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="give local data (default: DLE yes, LM/GM no)",
    )
    parser.add_argument("--device", default="cpu")
    parser.add_argument(
        "--model",
        choices=sorted(MODELS),
        default="best",
        help="the weights of the best validation evaluation (default) or the final ones",
    )


def main(args) -> int:
    from dle_sumo.experiments.train import check_device

    regions = region_list(args.regions)
    if not args.run_dir.is_dir():
        raise DLEError(f"{args.run_dir}: not a directory (expected a training run directory)")
    distinct_regions(regions)  # unknown or repeated regions fail before the policy loads
    writable_dir(args.run_dir, "run directory")  # the evaluation is written into it
    result = evaluate(
        args.run_dir,
        regions,
        args.episodes,
        args.local,
        device=check_device(args.device),
        which=args.model,
    )
    shown = {
        k: v
        if k != "regions"
        else {r: {q: w for q, w in s.items() if q != "rewards"} for r, s in v.items()}
        for k, v in result.items()
    }
    print(json.dumps(shown, indent=2))
    return 0
