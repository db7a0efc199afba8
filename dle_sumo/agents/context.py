"""The context baselines that bracket every context method: LM told the region
(LM_oracle) and LM with in-episode memory (LM_hist). Both are LM (``DQNAgent``: one
network, DQN, no local data) on a wider input, nothing else changed.

LM_oracle reads a one-hot over its training regions (the ``regions`` it was made with,
in that order) appended to the decision state (``QNetwork(context=...)``). A region it
did not train on (a held-out one) gets all zeros: the network is then told nothing, as
LM is. The region comes from ``info["region"]`` (its id) when acting, so evaluation
needs no episode hook, and from ``begin_episode`` when training; the one-hot is stored
with each replay slot (n_regions floats, a few bytes against a slot's ~3 KB).

LM_oracle of a continuum (``latent_oracle``, the scaling study on a family with a latent
field) is the same agent told instead the region's true parameter: the probability the
region declares for each kind of ``LATENT_KINDS`` (0 where it declares none), from
``info["latent"]``. Unlike the one-hot it means something on a
region it never trained on, so it is the oracle of the held-out regions too.

LM_hist reads the last ``AgentConfig.history`` = k observations (oldest first), each
through the one shared encoder (``QNetwork(frames=k)``). At an episode's first decision
(``info["step"]`` 0) the stack is k copies of the first observation; each decision
the oldest drops. The replay buffer stores nothing more: a slot's stack is read off the
ring through its step within the episode (``ReplayBuffer.observations(frames=k)``), so
the memory cost is nil and each sampled state costs k encoder passes.
"""

from __future__ import annotations

from collections import deque
from typing import Any, cast

import numpy as np
import torch
from gymnasium import spaces

from dle_sumo import spec
from dle_sumo.agents.config import AgentConfig
from dle_sumo.agents.dqn import DQNAgent, DQNLearner
from dle_sumo.errors import DLEError
from dle_sumo.models.qnet import BASIC_KEYS, CONTEXT_KEY, QNetwork
from dle_sumo.spec import Observation, StepInfo

# the behaviour kinds a latent oracle is told, in order: its input width, so fixed (a
# kind added to regions/behaviours.BEHAVIOURS later, as tailgate was, would otherwise
# make every saved latent_oracle model unloadable); the continuum varies pull_out only
LATENT_KINDS = ("pull_out", "cut_in")


def with_context(obs: Observation, one_hot: np.ndarray) -> Observation:
    """``obs`` with the region's one-hot under ``CONTEXT_KEY`` (a copy of the dict)."""
    told: dict[str, Any] = dict(obs)
    told[CONTEXT_KEY] = one_hot
    return cast(Observation, told)


class OracleAgent(DQNAgent):
    """LM_oracle: LM with its training region's one-hot in the observation."""

    kind = "oracle"

    def __init__(self, cfg: AgentConfig, regions: list[str], device: torch.device):
        super().__init__(cfg, regions, device)
        # region id (info["region"]) or name -> one-hot index; a region given as a
        # folder adds its id at its first episode
        self.ids = {region: i for i, region in enumerate(self.regions)}
        self.current = np.zeros(self.width, dtype=np.float32)  # the training episode's

    @property
    def width(self) -> int:
        """The context vector's length: one entry per training region."""
        return len(self.regions)

    def make_net(self) -> QNetwork:
        return QNetwork(self.cfg.size, self.use_local, context=self.width)

    def make_learner(self, net: QNetwork) -> DQNLearner:
        box = spaces.Box(0.0, 1.0, shape=(self.width,), dtype=np.float32)
        space = spaces.Dict({**spec.observation_space().spaces, CONTEXT_KEY: box})
        return DQNLearner(net, self.cfg, self.cfg.buffer_size, self.device, space)

    def one_hot(self, region: str | None) -> np.ndarray:
        """The region's one-hot over the training regions; all zeros for any other."""
        out = np.zeros(len(self.regions), dtype=np.float32)
        if region in self.ids:
            out[self.ids[region]] = 1.0
        return out

    def context(self, info: StepInfo) -> np.ndarray:
        """What the network is told of the region at this decision: its one-hot."""
        return self.one_hot(info["region"])

    def begin_episode(self, obs: Observation, info: StepInfo, region: str) -> None:
        self.ids[info["region"]] = self.regions.index(region)
        self.current = self.context(info)
        super().begin_episode(with_context(obs, self.current), info, region)

    def act(
        self, obs: Observation, info: StepInfo, epsilon: float, rng: np.random.Generator | None
    ) -> int:
        return super().act(with_context(obs, self.context(info)), info, epsilon, rng)

    def store(
        self,
        action: int,
        reward: float,
        terminated: bool,
        next_obs: Observation,
        info: StepInfo | None = None,
    ) -> None:
        super().store(action, reward, terminated, with_context(next_obs, self.current), info)

    def state_dict(self) -> dict:
        return {**super().state_dict(), "region_ids": dict(self.ids)}

    def load_state_dict(self, state: dict) -> None:
        self.ids = self._region_ids(state["region_ids"])
        super().load_state_dict(state)

    def policy_state_dict(self) -> dict:
        return {**super().policy_state_dict(), "region_ids": dict(self.ids)}

    def load_policy_state_dict(self, state: dict) -> None:
        self.ids = self._region_ids(state["region_ids"])
        super().load_policy_state_dict(state)

    def _region_ids(self, saved) -> dict[str, int]:
        """A saved region table: names to indices of this agent's one-hot."""
        ok = isinstance(saved, dict) and all(
            isinstance(k, str) and type(v) is int and 0 <= v < len(self.regions)
            for k, v in saved.items()
        )
        if not ok:
            raise ValueError(f"region_ids {saved!r} is no table of {len(self.regions)} regions")
        return dict(saved)


class LatentOracleAgent(OracleAgent):
    """LM_oracle of a continuum: LM told the region's behaviour probabilities, any region."""

    kind = "latent_oracle"

    @property
    def width(self) -> int:
        return len(LATENT_KINDS)

    def context(self, info: StepInfo) -> np.ndarray:
        """The region's declared probability of each kind of ``LATENT_KINDS``, in order."""
        if "latent" not in info:
            raise DLEError(
                "latent_oracle: the env's info has no 'latent', the region's parameter it is told"
            )
        unread = sorted(k for k, p in info["latent"].items() if k not in LATENT_KINDS and p)
        if unread:  # told nothing of what sets its region apart, it would learn nothing
            raise DLEError(
                f"latent_oracle reads {', '.join(LATENT_KINDS)} only; the region declares {unread}"
            )
        return np.array([info["latent"][kind] for kind in LATENT_KINDS], dtype=np.float32)


class HistoryAgent(DQNAgent):
    """LM_hist: LM on the last ``AgentConfig.history`` observations of the episode."""

    kind = "hist"

    def __init__(self, cfg: AgentConfig, regions: list[str], device: torch.device):
        super().__init__(cfg, regions, device)
        self.frames: deque[dict[str, np.ndarray]] = deque(maxlen=cfg.history)

    def make_net(self) -> QNetwork:
        return QNetwork(self.cfg.size, self.use_local, frames=self.cfg.history)

    def stacked(self, obs: Observation, info: StepInfo) -> dict[str, np.ndarray]:
        """The network's input at this decision: the stack after taking in ``obs``."""
        if "step" not in info:
            raise DLEError("hist: the env's info has no 'step', which LM_hist's memory resets on")
        frame = {key: np.array(obs[key]) for key in BASIC_KEYS}  # type: ignore[literal-required]
        if info["step"] == 0 or not self.frames:
            self.frames.extend([frame] * self.cfg.history)
        else:
            self.frames.append(frame)
        if self.cfg.history == 1:
            return frame  # one frame: LM's input, no frame axis
        return {key: np.stack([f[key] for f in self.frames]) for key in BASIC_KEYS}

    def act(
        self, obs: Observation, info: StepInfo, epsilon: float, rng: np.random.Generator | None
    ) -> int:
        return super().act(self.stacked(obs, info), info, epsilon, rng)  # type: ignore[arg-type]
