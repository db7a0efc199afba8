"""Double DQN over the decision-state Q-network: replay with n-step returns, a soft-updated
target network, MSE (or Huber) TD loss.

``DQNLearner`` owns one network's training (its buffer, target copy and optimiser);
``DQNAgent`` is LM: one learner, acting epsilon-greedily, never using local data.
"""

from __future__ import annotations

import copy
from typing import Any

import numpy as np
import torch
import torch.nn.functional as F
from gymnasium import spaces

from dle_sumo import spec
from dle_sumo.agents.base import Agent
from dle_sumo.agents.config import AgentConfig
from dle_sumo.agents.obs import MASK_KEY, buffered, open_actions, to_torch
from dle_sumo.agents.replay import ReplayBuffer
from dle_sumo.models.encoders import with_road_inputs
from dle_sumo.models.qnet import QNetwork, count_parameters
from dle_sumo.spec import Observation, StepInfo


class DQNLearner:
    def __init__(
        self,
        net: QNetwork,
        cfg: AgentConfig,
        capacity: int,
        device: torch.device,
        space: spaces.Dict | None = None,
    ):
        """``space``: what the buffer stores per slot (default: the env's observation
        space; LM_oracle adds its region one-hot)."""
        self.net, self.cfg, self.device = net, cfg, device
        self.target = copy.deepcopy(net).requires_grad_(False)
        self._online_params: list[torch.Tensor] = list(net.parameters())
        self._target_params: list[torch.Tensor] = list(self.target.parameters())
        space = spec.observation_space() if space is None else space
        if cfg.mask_actions:  # each slot keeps its open actions, for the targets' argmax
            box = spaces.Box(0.0, 1.0, shape=(len(spec.ACTIONS),), dtype=np.float32)
            space = spaces.Dict({**space.spaces, MASK_KEY: box})
        self.buffer = ReplayBuffer(capacity, space, cfg.priority_alpha)
        if net.frames > 1:  # a stacked state reads its slot's frames - 1 predecessors
            self.window = max(self.window or 0, net.frames - 1)
        self.updates = 0
        # fused: one kernel for all parameters (several times faster than the per-tensor
        # loop for these many small tensors)
        self.optimizer = torch.optim.Adam(self.trainable(), lr=cfg.lr, fused=True)

    def clip_groups(self) -> list[list[torch.nn.Parameter]]:
        """Parameter groups whose gradient norms are clipped separately, so that an
        auxiliary loss (DLE's MINE) cannot shrink the Q-network's TD step."""
        return [list(self.net.parameters())]

    def trainable(self) -> list[torch.nn.Parameter]:
        """Everything the optimiser steps: the clip groups together."""
        return [p for group in self.clip_groups() for p in group]

    window: int | None = None  # DLE: batches need intact trajectory windows of this length

    def sample(self, rng: np.random.Generator, importance: float = 1.0):
        """A batch: uniform, or by priority with importance-sampling weights
        (``batch["weight"]``, exponent ``importance``) when ``priority_alpha`` > 0."""
        weights = None
        if self.cfg.priority_alpha > 0:
            idx, weights = self.buffer.sample_prioritized(
                self.cfg.batch_size, rng, importance, self.window
            )
        else:
            idx = self.buffer.sample_indices(self.cfg.batch_size, rng, self.window)
        keys, frames = self.net.input_keys, self.net.frames
        if self.cfg.mask_actions:
            keys = (*keys, MASK_KEY)
        raw = self.buffer.batch(idx, self.cfg.n_step, self.cfg.gamma, keys, frames)
        raw["obs"].pop(MASK_KEY, None)
        open_next = raw["next_obs"].pop(MASK_KEY, None)
        pair = [to_torch(raw[k], self.device) for k in ("obs", "next_obs")]
        if self.net.use_local:
            pair = with_road_inputs(*pair)
        batch: dict[str, Any] = dict(zip(("obs", "next_obs"), pair, strict=True))
        for key in ("action", "reward", "discount"):
            batch[key] = torch.as_tensor(raw[key], device=self.device)
        if weights is not None:
            batch["weight"] = torch.as_tensor(weights, device=self.device)
        if open_next is not None:  # a stacked state's (LM_hist) mask: its newest frame's
            open_next = open_next[:, -1] if open_next.ndim == 3 else open_next
            batch["next_open"] = torch.as_tensor(open_next > 0.5, device=self.device)
        return idx, batch

    def td_loss(self, batch, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor | None]:
        """TD loss against the n-step target R + gamma^n Q_target(s', argmax_a Q(s', a))
        (double DQN); under prioritized replay weighted per sample, with the TD errors
        for the new priorities (else None). ``x``: the encoded state of ``batch["obs"]``."""
        q = self.net.head(x).gather(1, batch["action"].view(-1, 1)).squeeze(1)
        with torch.no_grad():
            q_online = self.net(batch["next_obs"])
            if "next_open" in batch:  # bootstrap from the actions open in s' only
                q_online = q_online.masked_fill(~batch["next_open"], -torch.inf)
            best = q_online.argmax(dim=1, keepdim=True)
            q_next = self.target(batch["next_obs"]).gather(1, best).squeeze(1)
            target = batch["reward"] + batch["discount"] * q_next
        loss = F.mse_loss if self.cfg.loss == "mse" else F.smooth_l1_loss
        if "weight" not in batch:  # uniform replay: the plain mean
            return loss(q, target), None
        weighted = (batch["weight"] * loss(q, target, reduction="none")).mean()
        return weighted, (q - target).detach()

    def extra_loss(self, idx, batch, encoded, beta: float) -> tuple[torch.Tensor | None, dict]:
        """A loss added to the TD loss (DLE's L_enb); ``encoded`` = (x, x_c, x_l)."""
        return None, {}

    def update(
        self, rng: np.random.Generator, beta: float = 0.0, importance: float = 1.0
    ) -> dict[str, float]:
        """One update; ``beta``: DLE's MINE weight; ``importance``: prioritized replay's
        importance-sampling exponent (``AgentConfig.importance_exponent``)."""
        idx, batch = self.sample(rng, importance)
        encoded = self.net.encode(batch["obs"])
        td, error = self.td_loss(batch, encoded[0])
        extra, logs = self.extra_loss(idx, batch, encoded, beta)
        loss = td if extra is None else td + extra
        self.optimizer.zero_grad(set_to_none=True)
        loss.backward()
        for group in self.clip_groups():
            torch.nn.utils.clip_grad_norm_(group, self.cfg.max_grad_norm)
        self.optimizer.step()
        if error is not None:
            self.buffer.update_priorities(idx, error.cpu().numpy())
        self.updates += 1
        if self.cfg.tau > 0:  # soft (Polyak) target updates
            with torch.no_grad():
                torch._foreach_lerp_(self._target_params, self._online_params, self.cfg.tau)
        elif self.updates % self.cfg.target_every == 0:
            self.target.load_state_dict(self.net.state_dict())
        return {"td_loss": float(td.detach()), **logs}

    def state_dict(self) -> dict:
        return {
            "net": self.net.state_dict(),
            "target": self.target.state_dict(),
            "optimizer": self.optimizer.state_dict(),
            "buffer": self.buffer.state_dict(),
            "updates": self.updates,
        }

    def load_state_dict(self, state: dict) -> None:
        self.net.load_state_dict(state["net"])
        self.target.load_state_dict(state["target"])
        self.optimizer.load_state_dict(state["optimizer"])
        self.buffer.load_state_dict(state["buffer"])
        if not isinstance(state["updates"], int) or state["updates"] < 0:
            raise ValueError(f"updates is {state['updates']!r}, not a count")
        self.updates = state["updates"]


def q_values(net: QNetwork, obs: dict, device: torch.device, single: bool = True):
    """The network's Q-values of an observation (``single``) or a batch of them."""
    with torch.inference_mode():  # no autograd bookkeeping at all: the decision latency
        inputs = {key: obs[key] for key in net.input_keys}  # LM and GM skip the lane nodes
        return net(to_torch(inputs, device, single=single))


def greedy(net: QNetwork, obs: dict, device: torch.device, mask: np.ndarray | None = None) -> int:
    """The best action; with ``mask``, the best of the open ones."""
    q = q_values(net, obs, device)
    if mask is not None:
        q = q.masked_fill(~torch.as_tensor(mask, device=q.device), -torch.inf)
    return int(q.argmax(dim=1)[0])


def epsilon_greedy(
    net, obs, epsilon: float, rng: np.random.Generator | None, device, mask=None
) -> int:
    """Greedy when ``rng`` is None (evaluation); ``mask``: only its open actions."""
    if rng is None:
        return greedy(net, obs, device, mask)
    # the random draw comes first and always happens, so the rng stream does not depend
    # on the network's outputs
    explore = rng.random() < epsilon
    if mask is None:
        random_action = int(rng.integers(len(spec.ACTIONS)))
    else:
        open_actions = np.flatnonzero(mask)
        random_action = int(open_actions[rng.integers(len(open_actions))])
    return random_action if explore else greedy(net, obs, device, mask)


class DQNAgent(Agent):
    """LM: one Q-network trained by DQN, without local data."""

    kind = "lm"
    use_local = False

    def __init__(self, cfg: AgentConfig, regions: list[str], device: torch.device):
        self.cfg, self.regions, self.device = cfg, list(regions), device
        self.learner = self.make_learner(self.make_net().to(device))

    def make_net(self) -> QNetwork:
        return QNetwork(self.cfg.size, self.use_local)

    def make_learner(self, net: QNetwork) -> DQNLearner:
        return DQNLearner(net, self.cfg, self.cfg.buffer_size, self.device)

    def seed(self, seed: int) -> None:
        """LM draws from torch's global RNG and the loop's numpy one only."""

    @property
    def policy(self) -> torch.nn.Module:
        """The module whose weights are the policy (saved, counted, compared)."""
        return self.learner.net

    def n_params(self) -> int:
        return count_parameters(self.policy)

    def begin_episode(self, obs: Observation, info: StepInfo, region: str) -> None:
        self.learner.buffer.start_episode(buffered(obs, info, self.cfg.mask_actions))

    def act(
        self, obs: Observation, info: StepInfo, epsilon: float, rng: np.random.Generator | None
    ) -> int:
        mask = open_actions(info, self.cfg.mask_actions)
        return epsilon_greedy(self.learner.net, obs, epsilon, rng, self.device, mask)

    def store(
        self,
        action: int,
        reward: float,
        terminated: bool,
        next_obs: Observation,
        info: StepInfo | None = None,
    ) -> None:
        stored = buffered(next_obs, info, self.cfg.mask_actions)
        self.learner.buffer.add(action, reward, terminated, stored)

    def update(
        self, rng: np.random.Generator, beta: float, importance: float = 1.0
    ) -> dict[str, float]:
        return self.learner.update(rng, beta, importance)

    def state_dict(self) -> dict:
        return {"learner": self.learner.state_dict()}

    def load_state_dict(self, state: dict) -> None:
        self.learner.load_state_dict(state["learner"])

    def policy_state_dict(self) -> dict:
        return {"policy": self.policy.state_dict()}

    def load_policy_state_dict(self, state: dict) -> None:
        self.policy.load_state_dict(state["policy"])
