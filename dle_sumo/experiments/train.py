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
A checkpoint also records the settings it was trained with: a resume whose config.json
differs is refused, naming the field. One train at a time writes a run folder
(``files.lock``: a flock on ``.dle-sumo.lock`` in it).

Run directory: config.json (the run's, learner's and env's settings), metrics.jsonl (one
line per training episode), evals.jsonl (one line per evaluation, on the validation seeds),
checkpoint.pt, model.pt (the final policy) and best.pt (the policy of the best evaluation
from ``select_after`` of the run on: the one the study tests).
"""

from __future__ import annotations

import json
import math
import os
import sys
import time
from collections import deque
from dataclasses import asdict, dataclass, field, fields, replace
from pathlib import Path
from typing import ClassVar

import numpy as np
import torch
from tqdm import tqdm

from dle_sumo import spec
from dle_sumo.agents.averaging import PolicyAverage
from dle_sumo.agents.base import Agent
from dle_sumo.agents.checkpoint import check_finite, load, restore, save_atomic
from dle_sumo.agents.config import AgentConfig
from dle_sumo.agents.factory import AGENTS, make_agent
from dle_sumo.env.config import EnvConfig, differences
from dle_sumo.errors import (
    Config,
    DLEError,
    from_plain,
    region_list,
    writable_dir,
)
from dle_sumo.experiments.common.flags import add_config_flags, config_from_args, given_flags
from dle_sumo.experiments.common.metrics import CI_LEVEL
from dle_sumo.experiments.common.runner import run_episode
from dle_sumo.experiments.common.scalars import ScalarLogger
from dle_sumo.experiments.common.setup import (
    check_device,
    check_env_config,
    episode_seed,
    make_env,
    set_threads,
)
from dle_sumo.experiments.evaluate import CURVE_SEED_BASE, evaluate_agent
from dle_sumo.files.atomic import remove_stale_temps, write_text_atomic
from dle_sumo.files.lock import FolderLock
from dle_sumo.files.paths import outside_regions
from dle_sumo.regions import distinct_regions

SELECT_BY = ("collisions", "reward")  # TrainConfig.select_by: what ranks best.pt first


@dataclass(frozen=True)
class TrainConfig(Config):
    agent: str  # dle | lm | gm
    regions: tuple[str, ...]  # comma-separated region names or folders, e.g. merge_1,merge_2
    steps: int  # env steps of training
    out: str  # run directory (created)
    seed: int = 0  # seeds the agent, the loop's RNG and the episodes
    eval_every: int = 2_500  # env steps between evaluations (and one at step 0)
    eval_episodes: int = 10  # per region, as the paper's training curves
    # the test model is the best evaluation's (fewest collisions, then highest reward) from
    # this share of the run on: earlier policies can score well on a few seeds by luck
    select_after: float = 0.5
    # episodes per region of the evaluations that select it (from select_after on): a few
    # crashes decide, so these need more than the curve's; 0: eval_episodes
    select_episodes: int = 0
    # what makes an evaluation the best: "collisions" (the fewest, then the highest
    # reward: a driver first) or "reward" (the highest mean reward, then the fewest
    # collisions: the return already charges a crash the rest of its episode)
    select_by: str = "collisions"
    checkpoint_every: int = 2_500  # env steps between checkpoints (resume points)
    device: str = "cpu"  # cpu or cuda[:N]
    threads: int = 1  # torch threads: runs go in parallel, one per core
    progress: bool = True  # tqdm bar
    agent_config: AgentConfig = field(default_factory=AgentConfig)
    env_config: EnvConfig = field(default_factory=EnvConfig)  # the env it trains in

    FLAT: ClassVar[tuple] = ("agent_config",)  # --lr, not --agent-config-lr (common/flags.py)
    RANGES: ClassVar[dict] = {
        "steps": (1, None),
        "seed": (0, None),
        "eval_every": (1, None),
        "eval_episodes": (1, None),
        "select_after": (0.0, 1.0),
        "select_episodes": (0, None),
        "checkpoint_every": (1, None),
        "threads": (1, None),
    }
    # the agent registry itself: a new entry is a choice
    CHOICES: ClassVar[dict] = {"agent": AGENTS, "select_by": SELECT_BY}
    WHERE: ClassVar[str] = "train config"
    # added in 6e841ff; 0: the selecting evaluations run eval_episodes, as before it;
    # select_by: the one rule before it
    OLD_VALUES: ClassVar[dict] = {"select_episodes": 0, "select_by": "collisions"}

    def __post_init__(self):
        if not isinstance(self.regions, tuple) or not all(isinstance(r, str) for r in self.regions):
            raise DLEError(f"{self.WHERE}: regions must be a list of names, got {self.regions!r}")
        super().__post_init__()  # RANGES and CHOICES

    def to_dict(self) -> dict:
        d = asdict(self)
        d["regions"] = list(self.regions)
        return d

    @classmethod
    def from_dict(cls, data: dict, where: str | None = None) -> TrainConfig:
        """A run's config.json: fields added since it was written take their old values
        (one line on stderr names them); unknown or other missing fields are refused."""
        return from_plain(cls, data, where or "config.json")


CHECKPOINT_KEYS = ("loop", "numpy_rng", "torch_rng", "metrics_bytes", "evals_bytes")


@dataclass
class LoopState:
    """The loop's counters: what a checkpoint saves and a resumed run continues from."""

    step: int = 0  # env steps taken
    episode: int = 0  # training episodes finished
    updates: int = 0  # learner updates done
    collisions: int = 0  # training episodes that ended in a crash
    done: bool = False  # the run finished
    next_eval: int = 0  # the env step of the next evaluation ...
    next_ckpt: int = 0  # ... and of the next checkpoint
    best_score: list[float] | None = None  # best.pt's selection_score
    best_step: int | None = None


@dataclass
class EpisodeLog:
    """One training episode's schedule values and learner results, for its metrics line."""

    epsilon: float
    beta: float
    losses: dict[str, list[float]] = field(default_factory=dict)
    learner_seconds: float = 0.0


@dataclass(frozen=True)
class RunFiles:
    """The files of a run directory (see the module docstring)."""

    out: Path

    config = property(lambda self: self.out / "config.json")
    metrics = property(lambda self: self.out / "metrics.jsonl")
    evals = property(lambda self: self.out / "evals.jsonl")
    checkpoint = property(lambda self: self.out / "checkpoint.pt")
    model = property(lambda self: self.out / "model.pt")  # the final policy
    best = property(lambda self: self.out / "best.pt")  # the best validation evaluation's


def validate(cfg: TrainConfig) -> None:
    """What TrainConfig's own checks (its ranges, on construction) leave: the regions."""
    if not cfg.regions:
        raise DLEError("--regions: at least one region is needed")
    twice = sorted({r for r in cfg.regions if cfg.regions.count(r) > 1})
    if twice:
        raise DLEError(f"--regions: {', '.join(twice)} given more than once")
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


def append_line(path: Path, line: dict) -> None:
    with open(path, "a") as f:
        f.write(json.dumps(line) + "\n")


def refuse_existing_run(files: RunFiles) -> None:
    if files.checkpoint.exists():
        raise DLEError(
            f"{files.out}: already holds a run (use --resume {files.out} to continue it)"
        )


def start_run(cfg: TrainConfig, files: RunFiles, lock: FolderLock) -> None:
    """A new run directory, locked: its config and empty logs (what a run killed before
    its first checkpoint left goes)."""
    refuse_existing_run(files)
    files.out.mkdir(parents=True, exist_ok=True)
    lock.acquire()
    refuse_existing_run(files)  # again, now that no other train can write one
    remove_stale_temps(files.out)
    write_text_atomic(files.config, json.dumps(cfg.to_dict(), indent=2))
    for path in (files.metrics, files.evals):
        path.write_text("")
    files.best.unlink(missing_ok=True)  # left by a run killed before its first checkpoint


def open_run(
    env, agent: Agent, cfg: TrainConfig, files: RunFiles, resume: bool, lock: FolderLock
) -> None:
    """Checks the env and loads the regions' local data, then starts a new run's folder:
    a refused region leaves no half-made run folder behind."""
    check_env_config(env, cfg.env_config, f"run {files.out}")
    if agent.use_local:
        env.unwrapped.load_local_data()
    if not resume:
        start_run(cfg, files, lock)


# what a resumed run may change in config.json: where the run is, how it shows progress,
# which device runs it, how often it saves (a checkpoint draws nothing: a run saved every
# 2,500 steps has a study job's weights, saved every eval_every); everything else must be
# what its checkpoint was trained with
WHERE_IT_RUNS = ("out", "progress", "device", "checkpoint_every")


def resume_run(
    files: RunFiles,
    agent: Agent,
    average: PolicyAverage,
    rng: np.random.Generator,
    cfg: TrainConfig,
    lock: FolderLock,
) -> LoopState:
    """The loop state, agent, policy average, RNGs and logs as the last checkpoint left
    them, in the locked run folder; a checkpoint trained with other settings than ``cfg``
    is refused."""
    if not files.checkpoint.is_file():
        raise DLEError(f"{files.checkpoint}: no checkpoint to resume from")
    lock.acquire()
    remove_stale_temps(files.out)  # of writes a kill cut short
    state = load(files.checkpoint, "cpu", keys=CHECKPOINT_KEYS)  # moved to the device below
    problem = spec.layout_differences(state.get("layout"))
    if problem:
        raise DLEError(f"{files.checkpoint}: cannot be resumed by this code: {problem}")
    loop = loop_state(state["loop"], files.checkpoint)
    check_trained_with(state.get("config"), cfg, files)  # a finished run's too (steps: 400)
    if loop.done:
        return loop
    if "agent" not in state:
        raise DLEError(f"{files.checkpoint}: not a dle-sumo checkpoint (missing agent)")
    restore(files.checkpoint, "its agent state", agent.load_state_dict, state["agent"])
    check_finite(agent.policy.state_dict(), files.checkpoint, "policy weight")
    # a checkpoint written before the average existed holds none, as a run without one
    restore(files.checkpoint, "its policy average", average.load_state_dict, state.get("average"))
    check_finite(average.weights(), files.checkpoint, "averaged policy weight")

    def set_numpy_rng(saved) -> None:
        rng.bit_generator.state = saved

    restore(files.checkpoint, "numpy_rng", set_numpy_rng, state["numpy_rng"])
    restore(
        files.checkpoint, "torch_rng", lambda t: torch.set_rng_state(t.cpu()), state["torch_rng"]
    )
    for name in ("metrics", "evals"):
        size = state[f"{name}_bytes"]
        if not isinstance(size, int) or isinstance(size, bool) or size < 0:
            raise DLEError(f"{files.checkpoint}: {name}_bytes is {size!r}, not a byte count")
        restore_log(getattr(files, name), size, files.out)
    return loop


def loop_state(saved, path: Path) -> LoopState:
    """A checkpoint's loop counters, each of its type (a hand-made file's are not)."""
    known = {f.name for f in fields(LoopState)}
    if not isinstance(saved, dict) or not known - {"best_score", "best_step"} <= set(saved):
        raise DLEError(f"{path}: not a dle-sumo checkpoint (its loop state is malformed)")
    loop = LoopState(**{k: v for k, v in saved.items() if k in known})
    counts = [getattr(loop, f.name) for f in fields(LoopState) if f.type == "int"]
    score = loop.best_score
    counts += [] if loop.best_step is None else [loop.best_step]
    bad = [c for c in counts if not isinstance(c, int) or isinstance(c, bool) or c < 0]
    bad += [] if isinstance(loop.done, bool) else [loop.done]
    bad += [] if score is None or _score(score) else [score]
    if bad:
        raise DLEError(f"{path}: its loop state holds {bad[0]!r} where a count belongs")
    return loop


def _score(score) -> bool:
    return (
        isinstance(score, list)
        and len(score) == 2
        and all(isinstance(v, float | int) and not math.isnan(v) for v in score)
    )


def check_trained_with(saved, cfg: TrainConfig, files: RunFiles) -> None:
    """The settings a checkpoint was trained with against the run's config.json: an
    edited reward, learning rate, region list or agent would resume as another run."""
    if not isinstance(saved, dict):
        raise DLEError(
            f"{files.checkpoint}: records no training settings (written by an older "
            "dle-sumo); it cannot be checked against config.json, so it is not resumed"
        )
    current = {k: v for k, v in cfg.to_dict().items() if k not in WHERE_IT_RUNS}
    theirs = {k: v for k, v in saved.items() if k not in WHERE_IT_RUNS}
    diff = differences(theirs, current)
    if diff:
        raise DLEError(
            f"{files.config}: differs from the settings {files.checkpoint.name} was trained "
            f"with: {'; '.join(diff)}; put them back, or start a new run to change them"
        )


def model_record(agent: Agent, cfg: TrainConfig, step: int) -> dict:
    """What model.pt and best.pt hold: the policy and what it needs to be rebuilt."""
    return {
        "policy": agent.policy_state_dict(),
        "agent": cfg.agent,
        "regions": list(cfg.regions),
        "agent_config": cfg.agent_config.to_dict(),
        "env_config": cfg.env_config.to_dict(),
        "layout": spec.layout(),
        "step": step,
    }


def save_checkpoint(
    files: RunFiles,
    agent: Agent,
    average: PolicyAverage,
    cfg: TrainConfig,
    loop: LoopState,
    rng,
    done: bool,
) -> None:
    """model.pt (the policy, averaged where the run averages it) and checkpoint.pt; the
    logs are fsynced first, so they are never shorter than the checkpoint records. A
    finished run's checkpoint drops the agent (its buffer is the bulk)."""
    with average.in_use():
        save_atomic(model_record(agent, cfg, loop.step), files.model)
    for path in (files.metrics, files.evals):
        sync(path)
    state = {
        "layout": spec.layout(),
        "config": cfg.to_dict(),  # what resume checks config.json against
        "loop": asdict(replace(loop, done=done)),
        "numpy_rng": rng.bit_generator.state,
        "torch_rng": torch.get_rng_state(),
        "metrics_bytes": files.metrics.stat().st_size,
        "evals_bytes": files.evals.stat().st_size,
    }
    if not done:
        state["agent"] = agent.state_dict()
        state["average"] = average.state_dict()
    save_atomic(state, files.checkpoint)


def evaluate_and_select(
    env, agent: Agent, average: PolicyAverage, cfg: TrainConfig, loop: LoopState, files: RunFiles
) -> tuple[dict, bool]:
    """A validation evaluation of the policy (averaged where the run averages it; its
    evals.jsonl line) and whether best.pt now holds it: best.pt follows the best one from
    ``select_after`` of the run on, by ``select_by``, on the validation seeds (disjoint
    from the test seeds)."""
    eligible = loop.step >= cfg.select_after * cfg.steps
    episodes = cfg.select_episodes if eligible and cfg.select_episodes else cfg.eval_episodes
    with average.in_use():
        result = evaluate_agent(
            env, agent, cfg.regions, episodes, agent.use_local, CURVE_SEED_BASE,
            level=CI_LEVEL, progress=cfg.progress,
        )  # fmt: skip
    per_region = result["regions"]
    line = {
        "step": loop.step,
        "episode": loop.episode,
        "mean_reward": float(np.mean([r["mean_reward"] for r in per_region.values()])),
        "collision_rate": float(np.mean([r["collision_rate"] for r in per_region.values()])),
        "regions": per_region,
    }
    append_line(files.evals, line)
    score = selection_score(line, cfg.select_by)
    kept = eligible and score > (loop.best_score or [-math.inf, -math.inf])
    if kept:
        loop.best_score, loop.best_step = score, loop.step
        with average.in_use():
            save_atomic(model_record(agent, cfg, loop.step), files.best)
    return line, kept


def selection_score(line: dict, select_by: str) -> list[float]:
    """An evaluation's rank for best.pt, compared as a list (higher is better), so that
    the checkpoint keeps one comparable score whichever rule (``TrainConfig.select_by``)
    the run uses."""
    fewer, reward = -line["collision_rate"], line["mean_reward"]
    if select_by == "collisions":
        return [fewer, reward]
    if select_by == "reward":
        return [reward, fewer]
    raise DLEError(f"train config: select_by must be one of {SELECT_BY}, got {select_by!r}")


def learning_step(
    agent: Agent,
    cfg: AgentConfig,
    step: int,
    beta: float,
    rng: np.random.Generator,
    importance: float = 1.0,
) -> tuple[dict[str, float], float] | None:
    """The learner's share of env step ``step`` (counted from 1): an update every
    ``train_every`` steps from ``learning_starts`` on; its losses and its wall time.
    Training and ``bench train`` both learn through this."""
    if step < cfg.learning_starts or step % cfg.train_every:
        return None
    t0 = time.perf_counter()
    losses = agent.update(rng, beta, importance)
    bad = {key: value for key, value in losses.items() if not math.isfinite(value)}
    if bad:  # the weights are lost from here on: stop before a checkpoint saves them
        shown = ", ".join(f"{key} = {value}" for key, value in bad.items())
        raise DLEError(
            f"training stopped at env step {step}: {shown} (the learner diverged: a lower "
            f"--lr or smaller reward weights?); the last checkpoint is left as it was"
        )
    return losses, time.perf_counter() - t0


def train_episode(
    env, agent: Agent, average: PolicyAverage, cfg: TrainConfig, loop: LoopState, rng
) -> dict:
    """One training episode, learning as it goes; returns its metrics.jsonl line."""
    acfg = cfg.agent_config
    region = cfg.regions[int(rng.integers(len(cfg.regions)))]
    local = agent.use_local and bool(rng.random() < acfg.local_prob)
    log = EpisodeLog(acfg.epsilon(loop.step, cfg.steps), acfg.beta(loop.step, cfg.steps))

    def on_step(obs, action, reward, next_obs, terminated, truncated, info):
        agent.store(action, reward, terminated, next_obs, info)
        loop.step += 1
        log.epsilon = acfg.epsilon(loop.step, cfg.steps)
        log.beta = acfg.beta(loop.step, cfg.steps)
        importance = acfg.importance_exponent(loop.step, cfg.steps)
        learned = learning_step(agent, acfg, loop.step, log.beta, rng, importance)
        if learned is not None:
            losses, seconds = learned
            log.learner_seconds += seconds
            loop.updates += int(bool(losses))
            if losses:
                average.update()
            for key, value in losses.items():
                log.losses.setdefault(key, []).append(value)

    t_start = time.perf_counter()
    stats = run_episode(
        env,
        lambda obs, info: agent.act(obs, info, log.epsilon, rng),
        seed=episode_seed(cfg.seed, loop.episode),
        options={"region": region, "local_data": local},
        on_reset=lambda obs, info: agent.begin_episode(obs, info, region),
        on_step=on_step,
        max_steps=cfg.steps - loop.step,
    )
    wall = time.perf_counter() - t_start
    loop.episode += 1
    loop.collisions += int(stats.crashed)
    n_updates = len(log.losses.get("td_loss", []))
    return {
        "step": loop.step,
        "episode": loop.episode,
        "region": region,
        "local_data": local,
        "reward": stats.reward,
        **{f"r_{k}": v for k, v in stats.terms.items()},
        "crashed": stats.crashed,
        "collisions": loop.collisions,
        "steps": stats.steps,
        "mean_speed": stats.mean_speed,
        "lane_changes": stats.lane_changes,
        **{k: float(np.mean(v)) for k, v in log.losses.items()},
        "epsilon": log.epsilon,
        "beta": log.beta,
        "updates": loop.updates,
        "env_steps_per_s": stats.steps / wall if wall > 0 else None,
        "learner_updates_per_s": n_updates / log.learner_seconds if n_updates else None,
    }


def past(step: int, due: int, every: int) -> int:
    """The first multiple of ``every`` after ``step``, counting on from ``due``."""
    while due <= step:
        due += every
    return due


def train(
    cfg: TrainConfig,
    *,
    env=None,
    resume: bool = False,
    stop_after_steps: int | None = None,
    tensorboard: Path | None = None,
) -> Path:
    """Trains (or continues) a run; returns its directory.

    :param cfg: the run's settings (written to its config.json).
    :param env: an env to use instead of making DLESumo-v0 (tests, the study); it must
        have ``cfg.env_config``'s settings.
    :param resume: continue the run in ``cfg.out`` from its last checkpoint.
    :param stop_after_steps: return right after the first checkpoint at or past this
        step, as if the process were killed there (for testing resume).
    :param tensorboard: a folder to log each metrics line's scalars to as well (the
        optional ``tensorboard`` extra; ``experiments/common/scalars.py``).
    """
    validate(cfg)
    outside_regions(cfg.out)  # a run never lands among a region's files
    monitor = Monitor(cfg, tensorboard)  # a missing tensorboard extra fails before any work
    set_threads(cfg.threads)
    files = RunFiles(Path(cfg.out))
    if not resume:
        refuse_existing_run(files)
    agent = make_agent(cfg.agent, cfg.agent_config, list(cfg.regions), cfg.device, cfg.seed)
    average = PolicyAverage(agent, cfg.agent_config.average_horizon)
    rng = np.random.default_rng(cfg.seed)
    lock = FolderLock(files.out, "run folder")  # taken once the folder exists
    try:
        loop = LoopState(next_ckpt=cfg.checkpoint_every)
        if resume:
            loop = resume_run(files, agent, average, rng, cfg, lock)
            if loop.done:
                monitor.finished_already(files, loop)
                return files.out
        own_env = env is None
        env = make_env(cfg.regions, cfg.env_config) if own_env else env
        try:
            open_run(env, agent, cfg, files, resume, lock)
            run_loop(env, agent, average, cfg, files, loop, rng, monitor, stop_after_steps)
        finally:
            monitor.close()
            if own_env:
                env.close()
    finally:
        lock.release()
    return files.out


def run_loop(
    env,
    agent: Agent,
    average: PolicyAverage,
    cfg: TrainConfig,
    files: RunFiles,
    loop: LoopState,
    rng: np.random.Generator,
    monitor: Monitor,
    stop_after_steps: int | None,
) -> None:
    """Evaluations, checkpoints and training episodes until the run's steps are done
    (or, in tests, the first checkpoint past ``stop_after_steps``)."""
    monitor.start(loop.step)
    while True:
        finished = loop.step >= cfg.steps
        # a run that ends with no evaluation from select_after on (one shorter than
        # eval_every) is evaluated at its end, so that best.pt comes from an evaluation
        if loop.step >= loop.next_eval or (finished and loop.best_step is None):
            line, kept = evaluate_and_select(env, agent, average, cfg, loop, files)
            loop.next_eval = past(loop.step, loop.next_eval, cfg.eval_every)
            monitor.evaluated(line, kept)
        if finished or loop.step >= loop.next_ckpt:
            loop.next_ckpt = past(loop.step, loop.next_ckpt, cfg.checkpoint_every)
            save_checkpoint(files, agent, average, cfg, loop, rng, done=finished)
            if stop_after_steps is not None and loop.step >= stop_after_steps:
                return
        if finished:
            return
        line = train_episode(env, agent, average, cfg, loop, rng)
        append_line(files.metrics, line)
        monitor.trained(line)


class Monitor:
    """What a person watching the run sees: the tqdm bar (steps, the mean reward of the
    last 10 episodes, the collision rate of the last 100, epsilon), hidden by
    ``progress`` False; evaluations and each change of the kept model (best.pt) as lines
    on stderr either way; optionally TensorBoard scalars of every metrics line."""

    def __init__(self, cfg: TrainConfig, tensorboard: Path | None):
        self.cfg, self.bar = cfg, None
        self.scalars = ScalarLogger(tensorboard) if tensorboard is not None else None
        self.crashes: deque[bool] = deque(maxlen=100)
        self.rewards: deque[float] = deque(maxlen=10)

    def start(self, step: int) -> None:
        if self.cfg.progress:
            desc = f"{self.cfg.agent} {'+'.join(self.cfg.regions)}"
            self.bar = tqdm(total=self.cfg.steps, initial=step, desc=desc)

    def trained(self, line: dict) -> None:
        if self.scalars:
            self.scalars.log(line)
        self.crashes.append(line["crashed"])
        self.rewards.append(line["reward"])
        if self.bar:
            self.bar.update(line["steps"])
            self.bar.set_postfix(
                reward=f"{np.mean(self.rewards):.2f}",
                collisions=f"{np.mean(self.crashes):.0%}",
                eps=f"{line['epsilon']:.2f}",
            )

    def say(self, text: str) -> None:
        """A line on stderr, above the bar where there is one."""

        tqdm.write(text, file=sys.stderr)

    def evaluated(self, line: dict, kept: bool) -> None:
        score = f"reward {line['mean_reward']:.3f}, collisions {line['collision_rate']:.0%}"
        self.say(f"eval @ {line['step']:,}: {score}")
        if kept:
            self.say(f"kept best.pt: the evaluation at step {line['step']:,} ({score})")

    def finished_already(self, files: RunFiles, loop: LoopState) -> None:
        best = (
            f"{files.best} (kept at step {loop.best_step:,})"
            if loop.best_step is not None and files.best.is_file()
            else "no best.pt (no evaluation selected one)"
        )
        self.say(
            f"{files.out}: this run is finished ({loop.step:,} of {self.cfg.steps:,} steps), "
            f"nothing to resume; its models: {best} and {files.model} (the final weights)"
        )

    def close(self) -> None:
        if self.scalars:
            self.scalars.close()
        if self.bar:
            self.bar.close()


# with --resume only these may be given: a resumed run keeps the rest from its config.json,
# its thread count included (torch's sums split by thread: another count, other floats)
RESUME_OPTIONS = ("progress",)


def add_arguments(parser) -> None:
    parser.add_argument("--resume", type=Path, metavar="DIR", help="continue the run in DIR")
    parser.add_argument(
        "--tensorboard", type=Path, metavar="DIR", help="also log metrics.jsonl's scalars to DIR"
    )
    add_config_flags(parser, TrainConfig)


def _resume(args) -> int:
    given = [f.option for f in given_flags(args, TrainConfig) if f.dest not in RESUME_OPTIONS]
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
        cfg = TrainConfig.from_dict(json.loads(path.read_text()), str(path))
    except (ValueError, TypeError, KeyError) as exc:  # JSONDecodeError is a ValueError
        raise DLEError(f"{path}: malformed run config ({exc})") from None
    cfg = replace(cfg, out=str(args.resume))
    cfg = config_from_args(args, cfg)  # progress
    train(cfg, resume=True, tensorboard=args.tensorboard)
    print(args.resume)
    return 0


def main(args) -> int:
    if args.resume is not None:
        return _resume(args)
    for name in ("agent", "regions", "steps", "out"):
        if getattr(args, name) is None:
            raise DLEError(f"--{name} is required (or --resume DIR)")
    names = region_list(",".join(args.regions))
    distinct_regions(names)  # unknown, repeated or id-sharing regions fail before any work
    writable_dir(args.out)
    base = TrainConfig(agent=args.agent, regions=tuple(names), steps=args.steps, out=args.out)
    cfg = config_from_args(args, base)
    cfg = replace(cfg, regions=tuple(names))
    train(cfg, tensorboard=args.tensorboard)
    print(args.out)
    return 0
