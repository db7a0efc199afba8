"""Training speed of one agent on one region: env steps/s, learner updates/s, latency.

The loop is the training loop's (epsilon-greedy acting, storing, and its
``learning_step`` with the beta schedule of a run of ``steps``), timed in parts:
``env_steps_per_s`` is the training throughput (everything included),
``env_only_steps_per_s`` the env alone, ``learner_updates_per_s`` the learner alone.
Decision latency is one greedy decision (observation to action) during a few evaluation
episodes. ``dle-sumo bench train`` prints the result; with several agents (``compare``)
they are timed in alternating rounds on one env, so that other load on the machine hits
them alike, and each is given as a ratio to the first.
"""

from __future__ import annotations

import time

import numpy as np

from dle_sumo.agents.config import AgentConfig
from dle_sumo.agents.factory import make_agent
from dle_sumo.experiments.common.runner import run_episode
from dle_sumo.experiments.common.setup import episode_seed, make_env, set_threads
from dle_sumo.experiments.evaluate import evaluate_agent
from dle_sumo.experiments.train import learning_step


def benchmark(
    agent: str, region: str, steps: int, *, seed: int = 0, env=None, cfg: AgentConfig | None = None
) -> dict:
    """``cfg``: the learner's settings (default: the defaults, learning from a quarter of
    ``steps`` on at the latest)."""
    set_threads(1)
    if cfg is None:
        cfg = AgentConfig(learning_starts=min(AgentConfig.learning_starts, max(1, steps // 4)))
    learner = make_agent(agent, cfg, [region], "cpu", seed)
    rng = np.random.default_rng(seed)
    own_env = env is None
    env = make_env([region]) if own_env else env
    count = {"steps": 0, "updates": 0, "update_s": 0.0, "learn_steps": 0}
    try:

        def on_step(obs, action, reward, next_obs, terminated, truncated, info):
            learner.store(action, reward, terminated, next_obs, info)
            count["steps"] += 1
            count["learn_steps"] += int(count["steps"] >= cfg.learning_starts)
            beta = cfg.beta(count["steps"], steps)
            learned = learning_step(learner, cfg, count["steps"], beta, rng)
            if learned is not None:
                count["update_s"] += learned[1]
                count["updates"] += 1

        wall_learning, episode = 0.0, 0
        while count["steps"] < steps:
            local = learner.use_local and bool(rng.random() < cfg.local_prob)
            before, t0 = count["learn_steps"], time.perf_counter()
            run_episode(
                env,
                lambda o, i: learner.act(o, i, 0.1, rng),
                seed=episode_seed(seed, episode),
                options={"region": region, "local_data": local},
                on_reset=lambda o, i: learner.begin_episode(o, i, region),
                on_step=on_step,
                max_steps=steps - int(count["steps"]),
            )
            if count["learn_steps"] > before:  # episode (partly) in the learning phase
                wall_learning += time.perf_counter() - t0
            episode += 1
        env_only = _env_only(env, region, min(steps, 2000), seed)
        latency = evaluate_agent(env, learner, [region], 3, learner.use_local, 3_000_000)
    finally:
        if own_env:
            env.close()
    return {
        "agent": agent,
        "region": region,
        "steps": steps,
        "env_steps_per_s": count["learn_steps"] / wall_learning if wall_learning else float("nan"),
        "env_only_steps_per_s": env_only,
        "learner_updates_per_s": count["updates"] / count["update_s"]
        if count["update_s"]
        else float("nan"),
        "decision_latency_ms_median": latency["decision_latency_ms_median"],
        "decision_latency_ms_p99": latency["decision_latency_ms_p99"],
        "params": learner.n_params(),
    }


def _env_only(env, region: str, steps: int, seed: int) -> float:
    """Env steps per second with random actions and nothing else."""
    rng = np.random.default_rng(seed)
    done, n, t0 = True, 0, time.perf_counter()
    while n < steps:
        if done:
            env.reset(seed=seed + n, options={"region": region})
        _, _, term, trunc, _ = env.step(int(rng.integers(env.action_space.n)))
        done, n = term or trunc, n + 1
    return n / (time.perf_counter() - t0)


def compare(agents: list[str], region: str, steps: int, rounds: int = 1, seed: int = 0):
    """One row per agent: the median of each figure over ``rounds`` and the median of the
    per-round ratios of its env steps/s and learner updates/s to the first agent's."""
    env = make_env([region])
    runs: dict[str, list[dict]] = {agent: [] for agent in agents}
    try:
        for _ in range(rounds):
            for agent in agents:
                runs[agent].append(benchmark(agent, region, steps, seed=seed, env=env))
    finally:
        env.close()
    base = runs[agents[0]]
    rows = []
    for agent, own in runs.items():
        row = {k: v for k, v in own[0].items() if not isinstance(v, float)}
        row.update(
            {k: float(np.median([r[k] for r in own])) for k, v in own[0].items()
             if isinstance(v, float)}
        )  # fmt: skip
        row["rounds"] = rounds
        if agent != agents[0]:
            for key in ("env_steps_per_s", "learner_updates_per_s"):
                ratios = [r[key] / b[key] for r, b in zip(own, base, strict=True)]
                row[f"{key}_ratio_to_{agents[0]}"] = float(np.median(ratios))
        rows.append(row)
    return rows
