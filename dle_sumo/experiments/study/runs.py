"""One study job: train (or resume) a run, test it on the pair's regions, record its
case-study episode; or the scripted policies of a pair. Each writes ``test.json`` /
``scripted.json`` when done, so a rerun study reuses it."""

from __future__ import annotations

import json
import shutil
import time
from pathlib import Path

import numpy as np

from dle_sumo.experiments.common.runner import run_episode
from dle_sumo.experiments.common.setup import make_env
from dle_sumo.experiments.evaluate import EVAL_SEED_BASE, evaluate, load_policy
from dle_sumo.experiments.region_check import compare_policies
from dle_sumo.experiments.study.jobs import Job
from dle_sumo.experiments.study.plan import CASE_SEED, to_json, write
from dle_sumo.experiments.train import TrainConfig, train


def run_job(job: Job) -> dict:
    """Trains (or resumes) one run, tests it, records the case-study episode."""
    run_dir = Path(job.dir)
    done = finished(run_dir / "test.json")
    if done is not None:
        return done
    if job.kind == "scripted":
        return run_scripted(job)
    start = time.perf_counter()
    env = job_env(job)
    try:
        train_run(job, run_dir, env)
        tests = _test(job, run_dir, env)
        if job.case_study:
            case = case_study(run_dir, job.regions[-1], env)
            write(run_dir / "case_study.json", json.dumps(case))
    finally:
        env.close()
    result = {
        "pair": job.pair,
        "policy": job.policy,
        "agent": job.agent,
        "train_regions": list(job.train_regions),
        "seed": job.seed,
        "steps": job.steps,
        "params": tests["default"]["params"],
        "best_step": tests["default"]["trained_steps"],
        "wall_s": time.perf_counter() - start,
        "tests": {
            name: {r: summary(v) for r, v in t["regions"].items()} for name, t in tests.items()
        },
        "decision_latency_ms_median": tests["default"]["decision_latency_ms_median"],
        "curve": curve_end(run_dir / "evals.jsonl"),
    }
    write(run_dir / "test.json", to_json(result))
    return result


def job_env(job: Job):
    """The env a job trains and tests in: all the regions it is tested on."""
    return make_env(list(job.regions), _train_config(job, Path(job.dir)).env_config)


def train_run(job: Job, run_dir: Path, env) -> None:
    """Trains a job's run, or resumes it from its checkpoint."""
    cfg = _train_config(job, run_dir)
    resume = (run_dir / "checkpoint.pt").is_file()
    if run_dir.exists() and not resume:
        shutil.rmtree(run_dir)  # killed before its first checkpoint: nothing to keep
    train(cfg, env=env, resume=resume)


def finished(done_file: Path) -> dict | None:
    """The result of a run a previous invocation finished, if any."""
    if not done_file.is_file():
        return None
    try:
        result = json.loads(done_file.read_text())
    except json.JSONDecodeError:
        done_file.unlink()  # written atomically, so only a hand-edited file is broken
        return None
    if "curve" not in result:  # written before the curves' end was recorded
        result["curve"] = curve_end(done_file.parent / "evals.jsonl")
        write(done_file, to_json(result))
    return result


def _train_config(job: Job, run_dir: Path) -> TrainConfig:
    return TrainConfig(
        agent=job.agent,
        regions=job.train_regions,
        steps=job.steps,
        out=str(run_dir),
        seed=job.seed,
        eval_every=job.eval_every,
        eval_episodes=job.eval_episodes,
        select_episodes=job.select_episodes,
        checkpoint_every=job.eval_every,
        progress=False,
    )


def _test(job: Job, run_dir: Path, env) -> dict[str, dict]:
    """The run's tested policy (``job.test_weights``) on the test seeds; with the best
    validation evaluation's weights, the final ones beside them (so the selection can be
    judged); a policy that uses local data also without (its ``nolocal`` variant) and with
    each region given the pair's other region's data (``swapped``: what the right region's
    data add over any region's)."""
    which = job.test_weights

    def test(weights: str, local: bool | None = None, local_from=None) -> dict:
        return evaluate(
            run_dir, list(job.regions), job.test_episodes, local, env=env, which=weights,
            local_from=local_from,
        )  # fmt: skip

    tests = {"default": test(which)}
    if which == "best":
        selected_final = tests["default"]["trained_steps"] == job.steps
        tests["final"] = tests["default"] if selected_final else test("final")
    if "nolocal" in job.variants:
        tests["nolocal"] = test(which, local=False)
    if "swapped" in job.variants:
        tests["swapped"] = test(which, local=True, local_from=swapped(list(job.regions)))
    return tests


def swapped(regions: list[str]) -> dict[str, str]:
    """Each region given the next one's local data (the wrong region's; in a pair, the
    other one's); none with a single region."""
    if len(regions) < 2:
        return {}
    return {r: regions[(i + 1) % len(regions)] for i, r in enumerate(regions)}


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


def summary(region_result: dict) -> dict:
    keys = (
        "mean_reward",
        "collision_rate",
        "rear_end_rate",
        "crashes",
        "mean_speed",
        "distance",
        "pass_rate",
        "lane_changes_per_episode",
    )
    return {k: region_result[k] for k in keys}


def run_scripted(job: Job) -> dict:
    """The region check's scripted policies on the study's test seeds: the safety bar
    the learned drivers are held to."""
    path = Path(job.dir) / "scripted.json"
    if path.is_file():
        return json.loads(path.read_text())
    start = time.perf_counter()
    env = make_env(list(job.regions))
    try:
        found = [
            compare_policies(r, job.test_episodes, EVAL_SEED_BASE, env=env) for r in job.regions
        ]
    finally:
        env.close()
    result = {
        "pair": job.pair,
        "policy": "scripted",
        "regions": {r["region"]: r for r in found},
        "wall_s": time.perf_counter() - start,
    }
    path.parent.mkdir(parents=True, exist_ok=True)
    write(path, to_json(result))
    return result


def case_study(run_dir: Path, region: str, env) -> dict:
    """One greedy episode on a fixed seed, step by step: the ego's path and decisions."""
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
