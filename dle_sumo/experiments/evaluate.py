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
import sys
from pathlib import Path

import numpy as np

from dle_sumo import spec
from dle_sumo.agents.checkpoint import check_finite, load, restore
from dle_sumo.agents.config import AgentConfig
from dle_sumo.agents.factory import AGENTS, make_agent
from dle_sumo.env import crashes
from dle_sumo.env.config import EnvConfig, differences
from dle_sumo.errors import DLEError, positive_int, region_list, writable_dir
from dle_sumo.experiments.metrics import CI_LEVEL, mean_ci
from dle_sumo.experiments.runner import run_episode
from dle_sumo.experiments.setup import check_device, check_env_config, make_env, set_threads
from dle_sumo.files.atomic import write_text_atomic
from dle_sumo.regions import distinct_regions

EVAL_SEED_BASE = 1_000_000  # final evaluations: seeds 1_000_000 + i, the same for all runs
CURVE_SEED_BASE = 2_000_000  # training-curve evaluations: 2_000_000 + i


def evaluate_agent(
    env, agent, regions, episodes, local, seed_base, level=CI_LEVEL, local_from=None
) -> dict:
    """Greedy episodes on seeds seed_base + i in each region; per-region summaries.
    ``local_from`` (region -> region) gives a region another region's local data."""
    out, latencies = {}, []

    def policy(obs, info):
        return agent.act(obs, info, 0.0, None)

    for region in regions:
        runs = [
            run_episode(
                env,
                policy,
                seed=seed_base + i,
                options={
                    "region": region,
                    "local_data": bool(local),
                    "local_data_from": (local_from or {}).get(region),
                },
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
    best validation evaluation; the final weights where a run has none) or ``final``.
    The file is checked against this code (layout), the run's config.json (agent,
    regions, settings) and itself (weights that fit the agent and are finite)."""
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
    env_config = EnvConfig.from_dict(saved["env_config"], f"{path}: env_config")
    cfg = AgentConfig.from_dict(saved["agent_config"], f"{path}: agent_config")
    check_against_run(saved, path, Path(run_dir) / "config.json")
    saved["env_config"] = env_config
    if saved["agent"] not in AGENTS or not isinstance(saved["regions"], list):
        raise DLEError(f"{path}: agent {saved['agent']!r} / regions {saved['regions']!r} unknown")
    agent = make_agent(saved["agent"], cfg, saved["regions"], device)
    restore(path, "its policy", agent.load_policy_state_dict, saved["policy"])
    check_finite(agent.policy.state_dict(), path, "policy weight")
    agent.policy.eval()
    saved["model"] = which  # the weights actually loaded
    return agent, saved


# what a saved model records of its run, and must agree with the run's config.json on
RECORDED = ("agent", "regions", "agent_config", "env_config")


def check_against_run(saved: dict, path: Path, config: Path) -> None:
    """A model file that disagrees with its run's config.json (another agent's best.pt
    copied in, edited env settings) is refused; a model file alone is checked by itself."""
    if not config.is_file():
        return
    try:
        run = json.loads(config.read_text())
    except (OSError, ValueError) as exc:
        raise DLEError(f"{config}: not readable as JSON ({exc})") from None
    if not isinstance(run, dict):
        raise DLEError(f"{config}: not a run config (a {type(run).__name__})")
    diff = differences({k: run.get(k) for k in RECORDED}, {k: saved[k] for k in RECORDED})
    if diff:
        shown = "; ".join(d.replace("(now ", f"({path.name}: ") for d in diff)
        raise DLEError(
            f"{path}: disagrees with {config} on {shown}: one was edited or comes from another run"
        )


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
    local_from: dict[str, str] | None = None,
) -> dict:
    """Evaluates a run's policy greedily on fixed test seeds; writes
    ``evaluation_<which>_<local>_<regions>.json`` into the run directory (unless ``write``
    is False) and returns the same summary.

    :param run_dir: a training run directory.
    :param regions: region names or folders to test in.
    :param episodes: test episodes per region, on seeds ``seed_base + i``.
    :param local: give local data; None: the agent's own choice (DLE yes, LM and GM no).
    :param env: an env to reuse; it must have the run's env settings (else it is refused).
    :param device: ``"cpu"`` or ``"cuda[:N]"``.
    :param seed_base: the first test seed (the study's: ``EVAL_SEED_BASE``).
    :param write: write the JSON file.
    :param which: ``"best"`` (the best validation evaluation's weights) or ``"final"``.
    :param local_from: region -> the region whose local data it gets (a control).
    """
    set_threads(1)
    run_dir = Path(run_dir)
    agent, saved = load_policy(run_dir, device, which)
    local = agent.use_local if local is None else bool(local)
    own_env = env is None
    env = make_env(regions, saved["env_config"]) if own_env else env
    check_env_config(env, saved["env_config"], f"the model of {run_dir}")
    try:
        result = evaluate_agent(
            env, agent, regions, episodes, local, seed_base, local_from=local_from
        )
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
        "local_data_from": local_from or {},
        "params": agent.n_params(),
        **result,
    }
    if write:
        tags = "+".join(Path(r).name for r in regions)  # a region may be given as a folder
        data = ("local" if local else "nolocal") + ("-swapped" if local_from else "")
        name = f"evaluation_{saved['model']}_{data}_{tags}.json"
        write_text_atomic(run_dir / name, json.dumps(result, indent=2))
    return result


def add_arguments(parser) -> None:
    import argparse

    parser.add_argument("run_dir", type=Path, help="a training run directory")
    parser.add_argument("--regions", required=True, help="comma-separated region names")
    parser.add_argument(
        "--episodes", type=positive_int, default=100, help="test episodes per region (default 100)"
    )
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
    if args.model == "best" and result["model"] == "final":
        print(
            f"note: {args.run_dir} has no best.pt (no selection evaluation ran): these are "
            f"its final weights, model.pt",
            file=sys.stderr,
        )
    return 0
