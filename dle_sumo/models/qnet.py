"""The Q-network: decision-state encoder + an MLP head (optionally dueling) over the flat
decision state.

One network serves the basic policy (x_c) and the enhanced one (x_l); ``use_local``
fixes whether the observation's ``local_mask`` is honoured (DLE) or ignored (LM, GM).
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import nn

from dle_sumo import spec
from dle_sumo.models.encoders import DecisionEncoder, NetSize, mlp

BASIC_KEYS = ("vehicles", "vehicle_mask", "local_mask")  # what x_c and the flags read


class QNetwork(nn.Module):
    def __init__(self, size: NetSize, use_local: bool, n_actions: int = len(spec.ACTIONS)):
        super().__init__()
        self.use_local = use_local
        # the observation keys it reads: the lane-node block only with local data in use
        self.input_keys = tuple(spec.observation_space().spaces) if use_local else BASIC_KEYS
        self.encoder = DecisionEncoder(size)
        dims = [self.encoder.state_dim, size.head, size.head]
        self.head = DuelingHead(dims, n_actions) if size.dueling else mlp([*dims, n_actions], False)

    def encode(self, obs: dict[str, torch.Tensor]):
        """(x, x_c, x_l): x is the state the policy acts on (x_l where local data is on)."""
        local = obs["local_mask"][:, 0] if self.use_local else None
        x_c, x_l = self.encoder(obs, local)
        return x_l, x_c, x_l  # x_l equals x_c on rows without local data

    def forward(self, obs: dict[str, torch.Tensor]) -> torch.Tensor:
        return self.head(self.encode(obs)[0])


class DuelingHead(nn.Module):
    """Q(x, a) = V(x) + A(x, a) - mean_a A(x, a) over a shared MLP (Wang et al. 2016, the
    head rl-agents' DQN gives highway-env's tasks): the state's value and the small
    differences between actions are learned by separate output layers, so the argmax
    no longer rides on a few per cent of a Q-value of about 20."""

    def __init__(self, dims: list[int], n_actions: int):
        super().__init__()
        self.body = mlp(dims)
        self.value = nn.Linear(dims[-1], 1)
        self.advantage = nn.Linear(dims[-1], n_actions)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        h = self.body(x)
        a = F.linear(h, self.advantage.weight, self.advantage.bias)
        return F.linear(h, self.value.weight, self.value.bias) + a - a.mean(dim=1, keepdim=True)


def count_parameters(module: nn.Module) -> int:
    return sum(p.numel() for p in module.parameters())
