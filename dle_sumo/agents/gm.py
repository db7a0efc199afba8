"""GM: a mixture of experts, one LM-sized Q-network per training region.

Acting routes by the vehicle's global position (``info["global_position"]``) to the
nearest region's expert. Each expert has its own buffer (the total buffer size split
evenly), target network and optimiser, and is updated only on its region's transitions,
in the episodes spent there: the sparse updates the paper blames for GM's slow learning.
"""

from __future__ import annotations

import math
from typing import cast

import numpy as np
import torch

from dle_sumo.agents.base import Agent
from dle_sumo.agents.config import AgentConfig
from dle_sumo.agents.dqn import DQNLearner, epsilon_greedy
from dle_sumo.agents.obs import buffered, open_actions
from dle_sumo.models.moe import MixtureOfExperts
from dle_sumo.models.qnet import QNetwork, count_parameters
from dle_sumo.spec import Observation, StepInfo


class GMAgent(Agent):
    kind = "gm"
    use_local = False

    def __init__(self, cfg: AgentConfig, regions: list[str], device: torch.device):
        self.cfg, self.regions, self.device = cfg, list(regions), device
        self.moe = MixtureOfExperts(cfg.size, self.regions).to(device)
        capacity = max(cfg.batch_size, cfg.buffer_size // len(self.regions))
        experts = [cast(QNetwork, e) for e in self.moe.experts]
        self.learners = [DQNLearner(e, cfg, capacity, device) for e in experts]
        self.current = 0  # expert of the current training episode

    @property
    def policy(self) -> torch.nn.Module:
        return self.moe

    def seed(self, seed: int) -> None:
        """GM draws from torch's global RNG and the loop's numpy one only."""

    def n_params(self) -> int:
        return count_parameters(self.moe)

    def begin_episode(self, obs: Observation, info: StepInfo, region: str) -> None:
        self.moe.set_position(region, info["global_position"])
        self.current = self.regions.index(region)
        stored = buffered(obs, info, self.cfg.mask_actions)
        self.learners[self.current].buffer.start_episode(stored)

    def act(
        self, obs: Observation, info: StepInfo, epsilon: float, rng: np.random.Generator | None
    ) -> int:
        expert = self.moe.experts[self.moe.route(info["global_position"])]
        mask = open_actions(info, self.cfg.mask_actions)
        return epsilon_greedy(expert, obs, epsilon, rng, self.device, mask)

    def store(
        self,
        action: int,
        reward: float,
        terminated: bool,
        next_obs: Observation,
        info: StepInfo | None = None,
    ) -> None:
        stored = buffered(next_obs, info, self.cfg.mask_actions)
        self.learners[self.current].buffer.add(action, reward, terminated, stored)

    def update(
        self, rng: np.random.Generator, beta: float, importance: float = 1.0
    ) -> dict[str, float]:
        learner = self.learners[self.current]
        if len(learner.buffer) < self.cfg.batch_size:
            return {}
        return learner.update(rng, beta, importance)

    def state_dict(self) -> dict:
        return {
            "learners": [learner.state_dict() for learner in self.learners],
            "positions": dict(self.moe.positions),
            "current": self.current,
        }

    def load_state_dict(self, state: dict) -> None:
        for learner, s in zip(self.learners, state["learners"], strict=True):
            learner.load_state_dict(s)
        self.moe.positions = self._positions(state["positions"])
        current = state["current"]
        if not isinstance(current, int) or not 0 <= current < len(self.regions):
            raise ValueError(f"current expert {current!r} is not one of {len(self.regions)}")
        self.current = current

    def policy_state_dict(self) -> dict:
        return {"policy": self.moe.state_dict(), "positions": dict(self.moe.positions)}

    def load_policy_state_dict(self, state: dict) -> None:
        self.moe.load_state_dict(state["policy"])
        self.moe.positions = self._positions(state["positions"])

    def _positions(self, saved) -> dict[str, tuple[float, float]]:
        """Saved expert anchors: regions of this agent, each at two finite coordinates."""
        if not isinstance(saved, dict):
            raise ValueError(f"positions is a {type(saved).__name__}, not a table")
        out = {}
        for region, at in saved.items():
            ok = isinstance(at, list | tuple) and len(at) == 2
            ok = ok and all(isinstance(v, int | float) and math.isfinite(v) for v in at)
            if region not in self.regions or not ok:
                raise ValueError(f"positions: {region!r} at {at!r} is no region's anchor")
            out[region] = (float(at[0]), float(at[1]))
        return out
