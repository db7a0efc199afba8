"""``dle-sumo evaluate RUN_DIR``: a trained policy's greedy episodes on fixed seeds.

Per region: mean episode reward with a 90 % confidence interval (Student t,
``metrics.CI_LEVEL``), collision rate, rear-end rate and the crashes by kind with the
other vehicle's origin (``env/crashes.py``), the driving metrics (``metrics.driving``:
mean speed, distance along the route, the share of episodes that pass the region), lane
changes per episode, each action's share of the decisions and the actions of the two
decisions before each kind of crash (``metrics.choices``); plus the policy's parameter
count and its decision latency (median and p99 of one greedy decision, observation to
action, on this machine). The command also drives the region's scripted rules and a
parked car on the same test seeds (``region_check``), for scale: the driving score D (0
the parked car, 1 the better rule).
``--model best`` (default) tests the best validation evaluation's weights, ``--model
final`` the last ones. The JSON goes to stdout and into the run folder, a short summary
to stderr. Training's periodic evaluation uses the same ``evaluate_agent``, on the
validation seeds.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import sys
from pathlib import Path

import numpy as np
from tqdm import tqdm

from dle_sumo import spec
from dle_sumo.agents.checkpoint import check_finite, load, restore
from dle_sumo.agents.config import AgentConfig
from dle_sumo.agents.factory import AGENTS, make_agent
from dle_sumo.env import crashes
from dle_sumo.env.config import EnvConfig, differences
from dle_sumo.errors import DLEError, positive_int, region_list, writable_dir
from dle_sumo.experiments.common.metrics import (
    CI_LEVEL,
    PRECURSOR_DECISIONS,
    better_rule,
    choices,
    driving,
    driving_scores,
    mean_ci,
    pass_line,
)
from dle_sumo.experiments.common.runner import run_episode
from dle_sumo.experiments.common.setup import check_device, check_env_config, make_env, set_threads
from dle_sumo.experiments.region_check import PARK, compare_policies
from dle_sumo.files.atomic import write_text_atomic
from dle_sumo.files.json_table import read_table
from dle_sumo.files.lock import FolderLock
from dle_sumo.regions import Region, distinct_regions, load_region

EVAL_SEED_BASE = 1_000_000  # final evaluations: seeds 1_000_000 + i, the same for all runs
CURVE_SEED_BASE = 2_000_000  # training-curve evaluations: 2_000_000 + i


def evaluate_agent(
    env,
    agent,
    regions,
    episodes,
    local,
    seed_base,
    level=CI_LEVEL,
    local_from=None,
    progress: bool = False,
) -> dict:
    """Greedy episodes on seeds seed_base + i in each region; per-region summaries.
    ``local_from`` (region -> region) gives a region another region's local data;
    ``progress`` shows a bar (the region and episode it is on) that goes when done."""
    out, latencies = {}, []

    def policy(obs, info):
        return agent.act(obs, info, 0.0, None)

    bar = tqdm(total=episodes * len(regions), unit="episode", disable=not progress, leave=False)
    for region in regions:
        bar.set_description(f"evaluate {Path(region).name}")
        runs = []
        for i in range(episodes):
            bar.set_postfix_str(f"episode {i + 1}/{episodes}")
            runs.append(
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
            )
            bar.update()
        for r in runs:
            latencies.extend(r.policy_seconds)
        out[region] = region_summary(env, runs, level)
    bar.close()
    ms = np.asarray(latencies) * 1000.0
    latency = {
        "decision_latency_ms_median": float(np.median(ms)) if ms.size else float("nan"),
        "decision_latency_ms_p99": float(np.percentile(ms, 99)) if ms.size else float("nan"),
    }
    return {"regions": out, **latency}


def region_summary(env, runs: list, level: float) -> dict:
    """One region's summary of its test episodes (``runner.EpisodeStats``)."""
    mean, half = mean_ci([r.reward for r in runs], level)
    return {
        "region_id": runs[0].region,
        "episodes": len(runs),
        "mean_reward": mean,
        "ci_level": level,
        "ci_half_width": half,
        "collision_rate": float(np.mean([r.crashed for r in runs])),
        "crashes": crashes.tally([r.crash for r in runs]),
        "rear_end_rate": crashes.share([r.crash for r in runs], "rear_end"),
        **driving(runs, conflict_end(env, runs[0].region)),
        "lane_changes_per_episode": float(np.mean([r.lane_changes for r in runs])),
        **choices(runs),
        "mean_steps": float(np.mean([r.steps for r in runs])),
        "rewards": [r.reward for r in runs],
    }


def env_regions(env) -> dict[str, Region]:
    """The env's regions by id; empty for a stand-in env without Region objects (tests)."""
    return {r.id: r for r in getattr(env.unwrapped, "regions", ()) if isinstance(r, Region)}


def conflict_end(env, region_id: str) -> float | None:
    """The end of the env's region's conflict zone, where an episode passes the region
    (None in a stand-in env: no pass rate)."""
    region = env_regions(env).get(region_id)
    return None if region is None else pass_line(region)


def scripted_scale(env, result: dict, regions, episodes, seed_base, progress=False) -> None:
    """The region check's rules and the parked car on the same test seeds, into each
    region's summary as ``scripted`` (their returns, collisions, passes, D), and the
    policy's own driving score ``D`` beside them."""
    if not regions:
        return
    known = env_regions(env)
    keep = ("mean_return", "collision_rate", "pass_rate", "mean_speed", "distance", "D")
    for name in regions:
        summary = result["regions"][name]
        region = known.get(summary["region_id"])
        if region is None:
            raise DLEError(f"{name}: the env has no region of that id to drive scripted in")
        found = compare_policies(region, episodes, seed_base, env=env, progress=progress)
        scripted = {**found["policies"], PARK: found["park"]}
        summary["scripted"] = {p: {k: s[k] for k in keep} for p, s in scripted.items()}
        returns = {p: s["mean_return"] for p, s in scripted.items()}
        rules = list(found["policies"])  # the region's own two
        summary["D"] = driving_scores({**returns, "": summary["mean_reward"]}, rules, PARK)[""]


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
    run = read_table(config, "the run config")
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
    scripted: bool = False,
    progress: bool = False,
) -> dict:
    """Evaluates a run's policy greedily on fixed test seeds; writes
    ``evaluation_<which>_<local>_<region ids>.json`` into the run directory (unless
    ``write`` is False; ``evaluation_path``), holding the run folder's lock throughout, so
    a train still writing the run refuses it; returns the same summary.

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
    :param scripted: also drive the scripted rules and a parked car on the same seeds
        (the driving score D; a real env only); else D is None.
    :param progress: progress bars (the region and episode they are on).
    """
    set_threads(1)
    run_dir = Path(run_dir)
    agent, saved = load_policy(run_dir, device, which)
    lock = FolderLock(run_dir, "run folder")  # a train still writing it (its model.pt)
    if write:
        lock.acquire()
    try:
        return _evaluate(
            run_dir, agent, saved, regions, episodes, local, env, seed_base, write,
            local_from, scripted, progress,
        )  # fmt: skip
    finally:
        lock.release()


def _evaluate(
    run_dir, agent, saved, regions, episodes, local, env, seed_base, write, local_from,
    scripted, progress,
) -> dict:  # fmt: skip
    """``evaluate``'s work, in the locked run folder; the file is named before any episode."""
    local = agent.use_local if local is None else bool(local)
    own_env = env is None
    env = make_env(regions, saved["env_config"]) if own_env else env
    try:
        check_env_config(env, saved["env_config"], f"the model of {run_dir}")
        ids = region_ids(env, regions)
        path = evaluation_path(run_dir, saved["model"], local, local_from, ids)
        result = evaluate_agent(
            env, agent, regions, episodes, local, seed_base, local_from=local_from,
            progress=progress,
        )  # fmt: skip
        for name, region_id in zip(regions, ids, strict=True):
            result["regions"][name].update(region_id=region_id, D=None)  # D: no scale yet
        scripted_scale(env, result, regions if scripted else [], episodes, seed_base, progress)
    finally:
        if own_env:
            env.close()
    seeds = [seed_base, seed_base + episodes - 1]
    result = {**header(run_dir, saved, seeds, local, local_from), "params": agent.n_params(),
              **result}  # fmt: skip
    if write:
        try:
            write_text_atomic(path, json.dumps(result, indent=2))
        except OSError as exc:
            raise DLEError(f"{path}: cannot write the evaluation ({exc.strerror})") from None
    return result


def region_ids(env, regions: list[str]) -> list[str]:
    """The id of each region given (a name or a folder: its manifest's id; a stand-in
    env without Region objects: the name's last part); two regions of one id refused,
    since files and summary lines are named by id."""
    real = bool(env_regions(env))
    ids = [load_region(r).id if real else Path(r).name for r in regions]
    first: dict[str, str] = {}
    for name, region_id in zip(regions, ids, strict=True):
        if region_id in first:
            raise DLEError(
                f"--regions: '{first[region_id]}' and '{name}' are both region id "
                f"'{region_id}'; evaluate each once"
            )
        first[region_id] = name
    return ids


def header(run_dir: Path, saved: dict, seeds: list[int], local: bool, local_from) -> dict:
    """What an evaluation tested: the run, the weights (the step they were kept at, of
    the run's steps), the test seeds and the local data."""
    return {
        "run": str(run_dir),
        "agent": saved["agent"],
        "trained_regions": saved["regions"],
        "trained_steps": saved["step"],
        "run_steps": run_steps(run_dir),
        "model": saved["model"],
        "model_file": MODELS[saved["model"]],
        "seeds": seeds,
        "local_data": local,
        "local_data_from": local_from or {},
    }


MAX_TAGS = 100  # bytes of region ids in a file name (names end at 255 bytes)


def evaluation_path(run_dir, model: str, local: bool, local_from, ids: list[str]) -> Path:
    """Where ``evaluate`` writes a result: named by its model, local data and region ids;
    the ids joined while short, else the first, the count of the others and a hash of
    them all (20 regions, or long ids, would pass the file system's 255 bytes)."""
    tags = "+".join(ids)
    if len(tags.encode()) > MAX_TAGS:
        digest = hashlib.sha256("\n".join(sorted(ids)).encode()).hexdigest()[:10]
        first = ids[0].encode()[: MAX_TAGS // 2].decode(errors="ignore")
        more = f"+{len(ids) - 1}more" if len(ids) > 1 else ""
        tags = f"{first}{more}-{digest}"
    data = ("local" if local else "nolocal") + ("-swapped" if local_from else "")
    return Path(run_dir) / f"evaluation_{model}_{data}_{tags}.json"


def result_path(result: dict) -> Path:
    """The file an evaluation's result was written to (``evaluation_path``)."""
    ids = [s["region_id"] for s in result["regions"].values()]
    return evaluation_path(
        result["run"], result["model"], result["local_data"], result["local_data_from"], ids
    )


def run_steps(run_dir: Path) -> int | None:
    """The training steps of a run (its config.json), for "kept at step S of N"."""
    try:
        steps = json.loads((Path(run_dir) / "config.json").read_text()).get("steps")
    except (OSError, ValueError, AttributeError):
        return None
    return steps if isinstance(steps, int) and not isinstance(steps, bool) else None


def model_label(result: dict) -> str:
    """Which weights were tested: "best.pt, kept at step 2,545 of 5,000"."""
    of = f" of {result['run_steps']:,}" if result.get("run_steps") else ""
    if result["model"] == "best":
        return f"best.pt, kept at step {result['trained_steps']:,}{of}"
    steps, total = result["trained_steps"], result.get("run_steps")
    if total and steps < total:  # a run stopped (killed) before its end
        return f"model.pt, the last saved weights at step {steps:,}{of} (the run is unfinished)"
    return f"model.pt, the final weights at step {steps:,}{of}"


def _interval(s: dict) -> str:
    half, n = s["ci_half_width"], s["episodes"]
    if not math.isfinite(half):
        return f" ({n} episode: no interval)"
    return f" ± {half:.3f} ({int(100 * s['ci_level'])} % interval, {n} episodes)"


def _pct(value) -> str:
    return "n/a" if value is None else f"{value:.0%}"


def summary_lines(result: dict) -> list[str]:
    """The human summary of an evaluation (stderr, beside the JSON on stdout)."""
    first, last = result["seeds"]
    local = "with local data" if result["local_data"] else "without local data"
    lines = [
        f"{result['agent']} run {result['run']}: {model_label(result)}; "
        f"{local}, test seeds {first:,}..{last:,}"
    ]
    for s in result["regions"].values():
        d = "" if s["D"] is None else f", D {s['D']:.2f}"
        lines.append(
            f"  {s['region_id']}: return {s['mean_reward']:.3f}{_interval(s)}, "
            f"collisions {_pct(s['collision_rate'])}, passes {_pct(s['pass_rate'])}, "
            f"{s['mean_speed']:.1f} m/s{d}"
        )
        scripted = s.get("scripted")
        if scripted:
            rule = better_rule(scripted, [p for p in scripted if p != PARK])
            lines.append(
                f"    for scale, same seeds: scripted rule {rule} "
                f"{scripted[rule]['mean_return']:.3f} (D 1), parked car "
                f"{scripted[PARK]['mean_return']:.3f} (D 0)"
            )
        for kind, counts in s.get("actions_before_crash", {}).items():
            n_crashes = sum(s["crashes"].get(kind, {}).values())
            chosen = ", ".join(f"{a} {n}" for a, n in counts.items() if n) or "nothing"
            lines.append(
                f"    {kind}: the last {PRECURSOR_DECISIONS} decisions of its {n_crashes} "
                f"crash(es) chose {chosen}"
            )
    return lines


def add_arguments(parser) -> None:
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
    parser.add_argument(
        "--scripted",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="also drive the region's scripted rules and a parked car on the same test "
        "seeds, for scale (the driving score D; default on, about 3x the episodes)",
    )
    parser.add_argument(
        "--progress",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="progress bars (default on); the summary on stderr is printed either way",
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
        scripted=args.scripted,
        progress=args.progress,
    )
    shown = {
        k: v
        if k != "regions"
        else {r: {q: w for q, w in s.items() if q != "rewards"} for r, s in v.items()}
        for k, v in result.items()
    }
    print(json.dumps(shown, indent=2))
    for line in summary_lines(result):
        print(line, file=sys.stderr)
    print(f"wrote {result_path(result)}", file=sys.stderr)
    if args.model == "best" and result["model"] == "final":
        print(
            f"note: {args.run_dir} has no best.pt (no selection evaluation ran): these are "
            f"its final weights, model.pt",
            file=sys.stderr,
        )
    return 0
