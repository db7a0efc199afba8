"""DQN learns: on a corridor with a known optimum, a short training reaches it."""

import numpy as np
import torch
from fakes import ChainEnv

from dle_sumo.agents.config import AgentConfig
from dle_sumo.agents.factory import make_agent
from dle_sumo.experiments.common.runner import run_episode

torch.set_num_threads(1)


def test_dqn_reaches_the_chain_optimum():
    cfg = AgentConfig(
        lr=1e-3,
        buffer_size=5000,
        learning_starts=300,
        train_every=1,
        target_every=100,
        eps_fraction=0.5,
        batch_size=32,
    )
    agent = make_agent("lm", cfg, ["chain"], seed=0)
    env = ChainEnv()
    rng = np.random.default_rng(0)
    steps, total = 0, 2500

    def on_step(obs, a, r, nxt, term, trunc, info):
        nonlocal steps
        agent.store(a, r, term, nxt)
        steps += 1
        if steps >= cfg.learning_starts:
            agent.update(rng, 0.0)

    episode = 0
    while steps < total:
        eps = cfg.epsilon(steps, total)
        run_episode(
            env,
            lambda o, i, eps=eps: agent.act(o, i, eps, rng),
            seed=episode,
            on_reset=lambda o, i: agent.begin_episode(o, i, "chain"),
            on_step=on_step,
            max_steps=total - steps,
        )
        episode += 1
    greedy = lambda o, i: agent.act(o, i, 0.0, None)  # noqa: E731
    for start in range(3):
        stats = run_episode(env, greedy, seed=0, options={"start": start})
        assert abs(stats.reward - env.optimum(start)) < 1e-6, (start, stats.reward)
    # a random policy is far from it
    rand = np.random.default_rng(1)
    mean_random = np.mean(
        [run_episode(env, lambda o, i: int(rand.integers(5)), seed=k).reward for k in range(50)]
    )
    assert mean_random < 0.5
