"""Masked actions (``--mask-actions``): the agent acts and bootstraps over the env's
open actions only (info["action_mask"]), whichever agent it is."""

import numpy as np
import pytest
import torch
from fakes import random_obs
from test_context_baselines import SteppedEnv
from test_train import REGIONS, config

from dle_sumo import spec
from dle_sumo.agents.config import AgentConfig
from dle_sumo.agents.factory import make_agent
from dle_sumo.errors import DLEError
from dle_sumo.experiments import train as train_module
from dle_sumo.experiments.train import train

torch.set_num_threads(1)
LANE_RIGHT_CLOSED = np.array([True, True, False, True, True])  # the fake env's mask


def masked_agent(kind="lm"):
    cfg = AgentConfig(buffer_size=200, batch_size=8, learning_starts=0, mask_actions=True)
    return make_agent(kind, cfg, ["fake_1"], seed=0)


def favour(agent, action: int) -> None:
    """Makes the head's bias prefer ``action`` by far."""
    with torch.no_grad():
        bias = list(agent.learner.net.head.parameters())[-1]
        bias.zero_()
        bias[action] = 100.0


def test_a_closed_action_is_never_chosen_greedily_or_at_random():
    agent = masked_agent()
    favour(agent, spec.LANE_RIGHT)
    obs, info = random_obs(np.random.default_rng(0), False), {"action_mask": LANE_RIGHT_CLOSED}
    rng = np.random.default_rng(1)
    assert agent.act(obs, info, 0.0, None) != spec.LANE_RIGHT
    explored = {agent.act(obs, info, 1.0, rng) for _ in range(200)}
    assert explored == {0, 1, 3, 4}  # every open action, never the closed one
    open_all = {"action_mask": np.ones(5, dtype=bool)}
    assert agent.act(obs, open_all, 0.0, None) == spec.LANE_RIGHT  # open: it is the best


def test_the_target_bootstraps_from_the_best_open_action():
    agent = masked_agent()
    learner = agent.learner
    rng = np.random.default_rng(0)
    info = {"action_mask": LANE_RIGHT_CLOSED}
    agent.begin_episode(random_obs(rng, False), info, "fake_1")
    for _ in range(20):
        agent.store(spec.IDLE, 0.0, False, random_obs(rng, False), info)
    favour(agent, spec.LANE_RIGHT)
    learner.target.load_state_dict(learner.net.state_dict())
    _, batch = learner.sample(rng)
    assert not batch["next_open"][:, spec.LANE_RIGHT].any()
    x = learner.net.encode(batch["obs"])[0]
    loss = learner.td_loss(batch, x)[0].detach()
    # Q(s', lane_right) is ~100 above the rest: a target that took it would be far off
    with torch.no_grad():
        q_next = learner.target(batch["next_obs"])
        open_best = q_next.masked_fill(~batch["next_open"], -torch.inf).max(dim=1).values
        q = learner.net.head(x).gather(1, batch["action"].view(-1, 1)).squeeze(1)
        expected = torch.mean((q - (batch["reward"] + batch["discount"] * open_best)) ** 2)
    assert float(loss) == pytest.approx(float(expected), rel=1e-5)


def test_an_env_without_a_mask_is_refused_in_one_line():
    agent = masked_agent()
    obs = random_obs(np.random.default_rng(0), False)
    with pytest.raises(DLEError, match=r"^mask_actions: the env's info has no 'action_mask'"):
        agent.act(obs, {}, 0.0, None)
    with pytest.raises(DLEError, match="idle open"):
        agent.act(obs, {"action_mask": np.zeros(5, dtype=bool)}, 0.0, None)


@pytest.mark.parametrize("kind", ["lm", "dle", "gm", "oracle", "hist"])
def test_every_agent_trains_without_taking_a_closed_action(tmp_path, monkeypatch, kind):
    made = []

    def keep(*args, **kwargs):
        made.append(make_agent(*args, **kwargs))
        return made[-1]

    monkeypatch.setattr(train_module, "make_agent", keep)
    train(config(tmp_path, kind, kind, steps=250, mask_actions=True), env=SteppedEnv(REGIONS))
    agent = made[0]
    learners = agent.learners if kind == "gm" else [agent.learner]
    taken = np.concatenate([lr.buffer.action[lr.buffer.has_step] for lr in learners])
    assert taken.size > 200 and spec.LANE_RIGHT not in taken
    assert {spec.LANE_LEFT, spec.FASTER, spec.SLOWER} <= set(taken.tolist())  # explored
