"""Does parallel experience speed one training run up? N env worker processes
(gymnasium's ``AsyncVectorEnv``) feeding one learner, against the training loop as it
runs today (one env in the learner's process).

``python -m dle_sumo.experiments.bench.vector --agent dle --envs 1,2,4`` prints one JSON
line per setting: env steps per second during learning (one update of 64 samples every
``train_every`` env steps, as in training), with the in-process loop measured in the same
run as the baseline. With N workers the learner's updates run while the workers step
(``step_async`` ... ``step_wait``), so even one worker overlaps env and learner; more
workers pay only where there are cores for them beside the learner's.

What it is not: the training loop. Each worker's transitions go to a buffer of its own
(the learner samples env 0's; the replay ring stores one episode stream), the update
sees the transitions up to the previous vector step, and rewards are not looked at. It
measures the throughput a loop of this shape would reach; for a given N the run is
deterministic (actions from one rng, episodes seeded per worker and episode, updates at
fixed points of the sequence), but it is not the same run as the in-process loop's.
"""

from __future__ import annotations

import argparse
import json
import os
import time

import gymnasium
import numpy as np
from gymnasium.vector import AsyncVectorEnv, AutoresetMode

from dle_sumo import spec
from dle_sumo.agents.config import AgentConfig
from dle_sumo.agents.factory import make_agent
from dle_sumo.agents.replay import ReplayBuffer
from dle_sumo.experiments.bench.train import benchmark
from dle_sumo.experiments.common.setup import episode_seed, make_env, set_threads
from dle_sumo.experiments.train import learning_step


def _make(region: str):
    """A worker's env. Its infos stay in the worker: gymnasium's batching of infos
    cannot stack the env's nested ones (crash records, reward terms), and the learner
    does not read them."""

    class NoInfo(gymnasium.Wrapper):
        def reset(self, **kwargs):
            return self.env.reset(**kwargs)[0], {}

        def step(self, action):
            return *self.env.step(action)[:4], {}

    return NoInfo(make_env([region]))


def inline(kind: str, cfg, region: str, steps: int, seed: int) -> float:
    """Today's training loop in one process (``bench train``'s measurement): env steps per
    second once learning has started."""
    return benchmark(kind, region, cfg.learning_starts + steps, seed=seed, cfg=cfg)[
        "env_steps_per_s"
    ]


def _learning_steps(total, cfg, wall, steps):
    # the episode that crosses learning_starts is not timed: count only whole timed ones
    return float("nan") if wall <= 0 else min(steps, total - cfg.learning_starts) / wall


def vector(agent, cfg, region: str, steps: int, seed: int, n_envs: int) -> float:
    """N workers in an AsyncVectorEnv (autoreset off: each worker is reset alone, with
    its episode's own seed and local-data draw); the learner updates while they step."""
    rng = np.random.default_rng(seed)
    venv = AsyncVectorEnv(
        [lambda: _make(region)] * n_envs, context="spawn", autoreset_mode=AutoresetMode.DISABLED
    )
    buffers = [agent.learner.buffer] + [
        ReplayBuffer(cfg.buffer_size, spec.observation_space()) for _ in range(n_envs - 1)
    ]
    episodes = [0] * n_envs
    obs: list[dict] = [{} for _ in range(n_envs)]

    def reset(i: int) -> None:
        local = agent.use_local and bool(rng.random() < cfg.local_prob)
        mask = np.zeros(n_envs, dtype=bool)
        mask[i] = True
        seeds = [episode_seed(seed, n_envs * episodes[i] + i) if k == i else None
                 for k in range(n_envs)]  # fmt: skip
        batch, _ = venv.reset(
            seed=seeds, options={"region": region, "local_data": local, "reset_mask": mask}
        )
        obs[i] = {k: v[i] for k, v in batch.items()}
        buffers[i].start_episode(obs[i])
        episodes[i] += 1

    try:
        # a masked reset needs every worker reset once (its no-op answers with the last
        # observation): one plain reset of all first, thrown away
        venv.reset(seed=[episode_seed(seed, 10**6 + i) for i in range(n_envs)])
        for i in range(n_envs):
            reset(i)
        total, start_total, wall = 0, 0, 0.0
        t0: float | None = None
        while total < cfg.learning_starts + steps:
            if t0 is None and total >= cfg.learning_starts:
                t0, start_total = time.perf_counter(), total
            actions = np.array([agent.act(o, {}, 0.1, rng) for o in obs])
            venv.step_async(actions)
            for n in range(total + 1, total + n_envs + 1):  # overlapped with the workers' steps
                learning_step(agent, cfg, n, cfg.beta(n, cfg.learning_starts + steps), rng)
            nxt, reward, term, trunc, _ = venv.step_wait()
            total += n_envs
            for i in range(n_envs):
                obs[i] = {k: v[i] for k, v in nxt.items()}
                buffers[i].add(int(actions[i]), float(reward[i]), bool(term[i]), obs[i])
            for done in np.flatnonzero(term | trunc):
                reset(int(done))
        assert t0 is not None, "no step after learning_starts"
        wall = time.perf_counter() - t0
    finally:
        venv.close()
    return (total - start_total) / wall


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--agent", default="dle", choices=["lm", "dle"])
    p.add_argument("--region", default="merge_1")
    p.add_argument("--steps", type=int, default=2000, help="env steps timed, after the warm-up")
    p.add_argument("--envs", default="1,2", help="worker counts to time, e.g. 1,2,4")
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args(argv)
    set_threads(1)
    cfg = AgentConfig(learning_starts=500)
    settings = [("inline", 1)] + [("vector", int(n)) for n in args.envs.split(",")]
    base = 1.0  # the in-process rate, measured first
    for mode, n in settings:
        agent = make_agent(args.agent, cfg, [args.region], "cpu", args.seed)
        if mode == "inline":
            rate = inline(args.agent, cfg, args.region, args.steps, args.seed)
            base = rate
        else:
            rate = vector(agent, cfg, args.region, args.steps, args.seed, n)
        row = {"agent": args.agent, "mode": mode, "envs": n, "env_steps_per_s": round(rate, 1),
               "ratio_to_inline": round(rate / base, 3), "cores": os.cpu_count()}  # fmt: skip
        print(json.dumps(row), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
