"""The contract every learner keeps: what training, evaluation and the study call.

LM (``DQNAgent``), DLE (``DLEAgent``) and GM (``GMAgent``) declare it by subclassing;
a new agent that implements these members runs through ``train``, ``evaluate`` and the
study unchanged once ``agents.factory.AGENTS`` names it.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np
import torch

from dle_sumo.spec import Observation, StepInfo


class Agent(Protocol):
    kind: str  # its name in AGENTS and in saved models
    use_local: bool  # whether it is ever given local data
    regions: list[str]  # the regions it trains on

    @property
    def policy(self) -> torch.nn.Module:
        """The module whose weights are the policy (saved, counted, compared)."""
        ...

    def seed(self, seed: int) -> None:
        """Seeds the agent's own random streams (beyond torch's global one)."""
        ...

    def n_params(self) -> int: ...

    def begin_episode(self, obs: Observation, info: StepInfo, region: str) -> None:
        """A training episode starts in ``region``: store its first observation."""
        ...

    def act(
        self, obs: Observation, info: StepInfo, epsilon: float, rng: np.random.Generator | None
    ) -> int:
        """An action, epsilon-greedy (greedy with epsilon 0, when rng may be None)."""
        ...

    def store(
        self,
        action: int,
        reward: float,
        terminated: bool,
        next_obs: Observation,
        info: StepInfo | None = None,
    ) -> None:
        """The step taken from the last stored observation, and the one it led to, with
        that observation's info (its open actions, for an agent that masks them)."""
        ...

    def update(
        self, rng: np.random.Generator, beta: float, importance: float = 1.0
    ) -> dict[str, float]:
        """One learner update; its losses by name (empty when nothing could be learned).
        ``beta``: DLE's MINE weight; ``importance``: prioritized replay's exponent."""
        ...

    def state_dict(self) -> dict:
        """Everything a resumed run needs (weights, optimisers, buffers), as tensors and
        plain data only: checkpoints are loaded with ``weights_only`` (no numpy, no
        objects), so a stranger's file cannot run code."""
        ...

    def load_state_dict(self, state: dict) -> None:
        """Raises KeyError, ValueError or RuntimeError on a state of another shape (the
        caller names the file: ``checkpoint.restore``)."""
        ...

    def policy_state_dict(self) -> dict:
        """What ``model.pt`` / ``best.pt`` hold: enough to act, nothing to train."""
        ...

    def load_policy_state_dict(self, state: dict) -> None: ...
