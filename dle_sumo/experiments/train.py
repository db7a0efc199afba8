"""``dle-sumo train``: one DLE, LM or GM run, CleanRL-style, top to bottom.

Per episode: a region drawn from the run's regions, local data with probability
``local_prob`` (DLE only), env seed derived from (seed, episode index). Every env step is
stored; a learner update every ``train_every`` steps after ``learning_starts``.
Evaluation (greedy, fixed seeds, ``eval_episodes`` per region) and checkpoints happen at
the first episode boundary past each multiple of ``eval_every`` / ``checkpoint_every``.

A checkpoint holds everything the rest of the run depends on (weights, optimisers, the
replay buffer, the numpy and torch RNG states, counters, the logs' lengths), so a resumed
run ends with the same weights as an uninterrupted one. The finished run's checkpoint
drops the replay buffer (its bulk); ``model.pt`` holds the policy. The logs are fsynced
before each checkpoint, so they are never shorter than it records: resume cuts them back
to its lengths, and refuses logs that lost lines (as a crash could before this fsync).

Run directory: config.json (the run's, learner's and env's settings), metrics.jsonl (one
line per training episode), evals.jsonl (one line per evaluation, on the validation seeds),
checkpoint.pt, model.pt (the final policy) and best.pt (the policy of the best evaluation
from ``select_after`` of the run on: the one the study tests).
"""

from __future__ import annotations

import json
import math
import os
import time
from collections import deque
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path

import numpy as np
import torch

from dle_sumo import spec
from dle_sumo.agents.checkpoint import load, remove_stale_temps, save_atomic
from dle_sumo.agents.config import AgentConfig
from dle_sumo.agents.factory import AGENTS, make_agent
from dle_sumo.env.config import EnvConfig
from dle_sumo.errors import (
    DLEError,
    cli_number,
    nonneg_int,
    positive_int,
    region_list,
    writable_dir,
)
from dle_sumo.experiments.evaluate import CURVE_SEED_BASE, evaluate_agent
from dle_sumo.experiments.runner import run_episode
from dle_sumo.experiments.scalars import ScalarLogger
from dle_sumo.experiments.setup import (
    check_device,
    check_env_config,
    episode_seed,
    make_env,
    set_threads,
)
from dle_sumo.regions import distinct_regions


@dataclass(frozen=True)
class TrainConfig:
    agent: str  # dle | lm | gm
    regions: tuple[str, ...]
    steps: int  # env steps of training
    out: str  # run directory
    seed: int = 0
    eval_every: int = 2_500  # env steps between evaluations (and one at step 0)
    eval_episodes: int = 10  # per region, as the paper's training curves
    # the test model is the best evaluation's (fewest collisions, then highest reward) from
    # this share of the run on: earlier policies can score well on a few seeds by luck
    select_after: float = 0.5
    checkpoint_every: int = 2_500
    device: str = "cpu"
    threads: int = 1  # torch threads: runs go in parallel, one per core
    progress: bool = True  # tqdm bar
    agent_config: AgentConfig = field(default_factory=AgentConfig)
    env_config: EnvConfig = field(default_factory=EnvConfig)  # the env it trains in

    def to_dict(self) -> dict:
        d = asdict(self)
        d["regions"] = list(self.regions)
        return d

    @classmethod
    def from_dict(cls, data: dict) -> TrainConfig:
        data = dict(data)
        unknown = set(data) - {f.name for f in fields(cls)}
        if unknown:
            raise DLEError(f"config.json: unknown field(s) {', '.join(sorted(unknown))}")
        data["regions"] = tuple(data["regions"])
        if "agent_config" not in data:
            raise DLEError("config.json: records no agent_config (a run of an older dle-sumo)")
        data["agent_config"] = AgentConfig.from_dict(
            data["agent_config"], "config.json: agent_config"
        )
        if "env_config" not in data:
            raise DLEError(
                "config.json: records no env_config (a run of an older dle-sumo); retrain it"
            )
        data["env_config"] = EnvConfig.from_dict(data["env_config"], "config.json: env_config")
        return cls(**data)


CHECKPOINT_KEYS = ("loop", "numpy_rng", "torch_rng", "metrics_bytes", "evals_bytes")
LOOP_KEYS = {"step", "episode", "updates", "collisions", "done", "next_eval", "next_ckpt"}


def validate(cfg: TrainConfig) -> None:
    if cfg.agent not in AGENTS:
        raise DLEError(f"--agent: unknown agent '{cfg.agent}' (choose from {', '.join(AGENTS)})")
    if not cfg.regions:
        raise DLEError("--regions: at least one region is needed")
    twice = sorted({r for r in cfg.regions if cfg.regions.count(r) > 1})
    if twice:
        raise DLEError(f"--regions: {', '.join(twice)} given more than once")
    if not isinstance(cfg.seed, int) or cfg.seed < 0:
        raise DLEError(f"--seed must be an integer >= 0, got {cfg.seed!r}")
    for name in ("steps", "eval_every", "eval_episodes", "checkpoint_every"):
        if getattr(cfg, name) < 1:
            raise DLEError(f"--{name.replace('_', '-')} must be at least 1")
    if not 0.0 <= cfg.select_after <= 1.0:  # NaN fails this too
        raise DLEError(f"--select-after must be in [0, 1], got {cfg.select_after}")
    check_device(cfg.device)


def sync(path: Path) -> None:
    """Puts a log's appended lines on disk (the checkpoint that records its length is)."""
    with open(path, "rb") as f:
        os.fsync(f.fileno())


def restore_log(path: Path, size: int, out: Path) -> None:
    """Cuts a log back to the ``size`` bytes a checkpoint recorded (what the killed run
    logged after it goes). A log that lost some of those bytes, or holds NULs or a cut
    line in them, cannot be rebuilt: refused, never padded."""
    data = path.read_bytes() if path.is_file() else b""
    kept = data[:size]
    if len(data) < size:
        damage = f"holds {len(data)} bytes where its checkpoint records {size}"
    elif b"\0" in kept or (size and not kept.endswith(b"\n")):
        damage = f"has NUL bytes or a cut line in the {size} bytes its checkpoint records"
    else:
        if len(data) > size:
            with open(path, "r+b") as f:
                f.truncate(size)
                os.fsync(f.fileno())
        return
    raise DLEError(
        f"{path}: {damage} (lost in a crash), so the run cannot resume exactly; "
        f"delete {out} and train it again"
    )


def train(
    cfg: TrainConfig,
    *,
    env=None,
    resume: bool = False,
    stop_after_steps: int | None = None,
    tensorboard: Path | None = None,
) -> Path:
    """Trains (or, with ``resume``, continues) a run; returns its directory.

    ``env``: an env instance to use instead of making DLESumo-v0 (tests, the study).
    ``stop_after_steps``: return right after the first checkpoint at or past this step,
    as if the process were killed there (for testing resume).
    ``tensorboard``: a folder to log each metrics line's scalars to as well (``scalars.py``).
    """
    validate(cfg)
    scalars = ScalarLogger(tensorboard) if tensorboard is not None else None
    set_threads(cfg.threads)
    out = Path(cfg.out)
    ckpt_path, model_path = out / "checkpoint.pt", out / "model.pt"
    best_path = out / "best.pt"  # the policy of the best validation evaluation
    metrics_path, evals_path = out / "metrics.jsonl", out / "evals.jsonl"
    if not resume and ckpt_path.exists():
        raise DLEError(f"{out}: already holds a run (use --resume {out} to continue it)")
    out.mkdir(parents=True, exist_ok=True)
    if not resume:
        (out / "config.json").write_text(json.dumps(cfg.to_dict(), indent=2))
        for p in (metrics_path, evals_path):
            p.write_text("")
        best_path.unlink(missing_ok=True)  # left by a run killed before its first checkpoint

    acfg = cfg.agent_config
    regions = list(cfg.regions)
    agent = make_agent(cfg.agent, acfg, regions, cfg.device, cfg.seed)
    rng = np.random.default_rng(cfg.seed)
    loop = {"step": 0, "episode": 0, "updates": 0, "collisions": 0, "done": False}
    loop["next_eval"], loop["next_ckpt"] = 0, cfg.checkpoint_every
    if resume:
        if not ckpt_path.is_file():
            raise DLEError(f"{ckpt_path}: no checkpoint to resume from")
        state = load(ckpt_path, cfg.device, keys=CHECKPOINT_KEYS)
        problem = spec.layout_differences(state.get("layout"))
        if problem:
            raise DLEError(f"{ckpt_path}: cannot be resumed by this code: {problem}")
        remove_stale_temps(out)  # of checkpoint writes a kill cut short
        loop = state["loop"]
        if not isinstance(loop, dict) or not LOOP_KEYS <= set(loop):
            raise DLEError(f"{ckpt_path}: not a dle-sumo checkpoint (its loop state is malformed)")
        if loop["done"]:
            return out
        if "agent" not in state:
            raise DLEError(f"{ckpt_path}: not a dle-sumo checkpoint (missing agent)")
        agent.load_state_dict(state["agent"])
        rng.bit_generator.state = state["numpy_rng"]
        torch.set_rng_state(state["torch_rng"])
        for path, size in (
            (metrics_path, state["metrics_bytes"]),
            (evals_path, state["evals_bytes"]),
        ):
            restore_log(path, size, out)
    recent_crashes, recent_rewards = deque(maxlen=100), deque(maxlen=10)

    own_env = env is None
    env = make_env(regions, cfg.env_config) if own_env else env
    check_env_config(env, cfg.env_config, f"run {out}")
    bar = None
    if cfg.progress:
        from tqdm import tqdm

        bar = tqdm(total=cfg.steps, initial=loop["step"], desc=f"{cfg.agent} {'+'.join(regions)}")

    def model_record() -> dict:
        return {
            "policy": agent.policy_state_dict(),
            "agent": cfg.agent,
            "regions": regions,
            "agent_config": acfg.to_dict(),
            "env_config": cfg.env_config.to_dict(),
            "layout": spec.layout(),
            "step": loop["step"],
        }

    def checkpoint(done: bool) -> None:
        save_atomic(model_record(), model_path)
        for path in (metrics_path, evals_path):
            sync(path)
        state = {
            "layout": spec.layout(),
            "loop": dict(loop, done=done),
            "numpy_rng": rng.bit_generator.state,
            "torch_rng": torch.get_rng_state(),
            "metrics_bytes": metrics_path.stat().st_size,
            "evals_bytes": evals_path.stat().st_size,
        }
        if not done:
            state["agent"] = agent.state_dict()
        save_atomic(state, ckpt_path)

    def evaluate_now() -> None:
        result = evaluate_agent(
            env, agent, regions, cfg.eval_episodes, agent.use_local, CURVE_SEED_BASE, level=0.9
        )
        per_region = result["regions"]
        line = {
            "step": loop["step"],
            "episode": loop["episode"],
            "mean_reward": float(np.mean([r["mean_reward"] for r in per_region.values()])),
            "collision_rate": float(np.mean([r["collision_rate"] for r in per_region.values()])),
            "regions": per_region,
        }
        with open(evals_path, "a") as f:
            f.write(json.dumps(line) + "\n")
        # model selection on the validation seeds (disjoint from the test seeds): a driver
        # first, so the fewest collisions, then the highest reward
        score = [-line["collision_rate"], line["mean_reward"]]
        eligible = loop["step"] >= cfg.select_after * cfg.steps
        if eligible and score > loop.get("best_score", [-math.inf, -math.inf]):
            loop["best_score"], loop["best_step"] = score, loop["step"]
            save_atomic(model_record(), best_path)
        if bar is not None:
            bar.write(
                f"eval @ {loop['step']}: reward {line['mean_reward']:.3f}, "
                f"collisions {line['collision_rate']:.0%}"
            )

    ep: dict = {}  # the current training episode: region, epsilon, beta, logs, timing

    def policy(obs, info):
        return agent.act(obs, info, ep["epsilon"], rng)

    def on_reset(obs, info):
        agent.begin_episode(obs, info, ep["region"])

    def on_step(obs, action, reward, next_obs, terminated, truncated, info):
        agent.store(action, reward, terminated, next_obs)
        loop["step"] += 1
        ep["epsilon"] = acfg.epsilon(loop["step"], cfg.steps)
        ep["beta"] = acfg.beta(loop["step"], cfg.steps)
        if loop["step"] >= acfg.learning_starts and loop["step"] % acfg.train_every == 0:
            t0 = time.perf_counter()
            result = agent.update(rng, ep["beta"])
            ep["learner_time"] += time.perf_counter() - t0
            loop["updates"] += int(bool(result))
            for key, value in result.items():
                ep["logs"].setdefault(key, []).append(value)

    try:
        while True:
            if loop["step"] >= loop["next_eval"]:
                evaluate_now()
                while loop["next_eval"] <= loop["step"]:
                    loop["next_eval"] += cfg.eval_every
            finished = loop["step"] >= cfg.steps
            if finished or loop["step"] >= loop["next_ckpt"]:
                while loop["next_ckpt"] <= loop["step"]:
                    loop["next_ckpt"] += cfg.checkpoint_every
                checkpoint(done=finished)
                if stop_after_steps is not None and loop["step"] >= stop_after_steps:
                    return out
            if finished:
                break

            # one training episode
            region = regions[int(rng.integers(len(regions)))]
            local = agent.use_local and bool(rng.random() < acfg.local_prob)
            ep.update(region=region, logs={}, learner_time=0.0)
            ep["epsilon"] = acfg.epsilon(loop["step"], cfg.steps)
            ep["beta"] = acfg.beta(loop["step"], cfg.steps)
            t_start = time.perf_counter()
            stats = run_episode(
                env,
                policy,
                seed=episode_seed(cfg.seed, loop["episode"]),
                options={"region": region, "local_data": local},
                on_reset=on_reset,
                on_step=on_step,
                max_steps=cfg.steps - loop["step"],
            )
            wall = time.perf_counter() - t_start
            loop["episode"] += 1
            loop["collisions"] += int(stats.crashed)
            recent_crashes.append(stats.crashed)
            recent_rewards.append(stats.reward)
            logs, learner_time = ep["logs"], ep["learner_time"]
            n_updates = len(logs.get("td_loss", []))
            line = {
                "step": loop["step"],
                "episode": loop["episode"],
                "region": region,
                "local_data": local,
                "reward": stats.reward,
                **{f"r_{k}": v for k, v in stats.terms.items()},
                "crashed": stats.crashed,
                "collisions": loop["collisions"],
                "steps": stats.steps,
                "mean_speed": stats.mean_speed,
                "lane_changes": stats.lane_changes,
                **{k: float(np.mean(v)) for k, v in logs.items()},
                "epsilon": ep["epsilon"],
                "beta": ep["beta"],
                "updates": loop["updates"],
                "env_steps_per_s": stats.steps / wall if wall > 0 else None,
                "learner_updates_per_s": n_updates / learner_time if n_updates else None,
            }
            with open(metrics_path, "a") as f:
                f.write(json.dumps(line) + "\n")
            if scalars is not None:
                scalars.log(line)
            if bar is not None:
                bar.update(stats.steps)
                bar.set_postfix(
                    reward=f"{np.mean(recent_rewards):.2f}",
                    collisions=f"{np.mean(recent_crashes):.0%}",
                    eps=f"{ep['epsilon']:.2f}",
                )
    finally:
        if scalars is not None:
            scalars.close()
        if bar is not None:
            bar.close()
        if own_env:
            env.close()
    return out


# options that shape a run: a resumed run takes them from its config.json, so giving one
# with --resume would be silently ignored
RUN_OPTIONS = (
    "agent", "regions", "steps", "seed", "out", "eval_every", "eval_episodes",
    "checkpoint_every", "select_after", "device",
)  # fmt: skip


def add_arguments(parser) -> None:
    d = TrainConfig
    parser.add_argument("--agent", choices=sorted(AGENTS), help="dle, lm or gm")
    parser.add_argument("--regions", help="comma-separated region names, e.g. merge_1,merge_2")
    parser.add_argument("--steps", type=positive_int, help="env steps of training")
    parser.add_argument("--seed", type=nonneg_int, help=f"default {d.seed}")
    parser.add_argument("--out", type=Path, help="run directory (created)")
    parser.add_argument("--resume", type=Path, metavar="DIR", help="continue the run in DIR")
    parser.add_argument("--eval-every", type=positive_int, help=f"default {d.eval_every}")
    parser.add_argument("--eval-episodes", type=positive_int, help=f"default {d.eval_episodes}")
    parser.add_argument(
        "--checkpoint-every", type=positive_int, help=f"default {d.checkpoint_every}"
    )
    parser.add_argument(
        "--select-after",
        type=cli_number(float, 0.0, 1.0),
        help="share of the run from which evaluations may select the test model "
        f"(default {d.select_after})",
    )
    parser.add_argument("--device", help="cpu (default) or cuda[:N]")
    parser.add_argument("--no-progress", action="store_true", help="no tqdm bar")
    parser.add_argument(
        "--tensorboard", type=Path, metavar="DIR", help="also log metrics.jsonl's scalars to DIR"
    )


def _resume(args) -> int:
    given = [f"--{n.replace('_', '-')}" for n in RUN_OPTIONS if getattr(args, n) is not None]
    if given:
        raise DLEError(
            f"{', '.join(given)} cannot be used with --resume: a resumed run keeps the settings "
            f"in {args.resume / 'config.json'} (start a new run to change them)"
        )
    path = args.resume / "config.json"
    if not path.is_file():
        raise DLEError(f"{path}: not found (is {args.resume} a training run directory?)")
    writable_dir(args.resume, "--resume")
    try:
        cfg = TrainConfig.from_dict(json.loads(path.read_text()))
    except (json.JSONDecodeError, TypeError, KeyError) as exc:
        raise DLEError(f"{path}: malformed run config ({exc})") from None
    cfg = TrainConfig(**{**cfg.__dict__, "out": str(args.resume), "progress": not args.no_progress})
    train(cfg, resume=True, tensorboard=args.tensorboard)
    print(args.resume)
    return 0


def main(args) -> int:
    if args.resume is not None:
        return _resume(args)
    for name in ("agent", "regions", "steps", "out"):
        if getattr(args, name) is None:
            raise DLEError(f"--{name} is required (or --resume DIR)")
    names = region_list(args.regions)
    distinct_regions(names)  # unknown, repeated or id-sharing regions fail before any work
    writable_dir(args.out)
    given = {n: getattr(args, n) for n in RUN_OPTIONS if getattr(args, n) is not None}
    given.pop("agent"), given.pop("regions"), given.pop("out")
    cfg = TrainConfig(
        agent=args.agent,
        regions=tuple(names),
        out=str(args.out),
        progress=not args.no_progress,
        **given,
    )
    train(cfg, tensorboard=args.tensorboard)
    print(args.out)
    return 0
