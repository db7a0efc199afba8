"""The Q-network: decision-state encoder + an MLP head (optionally dueling) over the flat
decision state.

One network serves the basic policy (x_c) and the enhanced one (x_l); ``use_local``
fixes whether the observation's ``local_mask`` is honoured (DLE) or ignored (LM, GM).
Two widenings serve the context baselines (``agents/context.py``), both off by default:
``frames`` stacked observations, each encoded by the one shared encoder and their states
concatenated (LM_hist), and a ``context`` vector appended to the state (LM_oracle's
region one-hot, under ``CONTEXT_KEY``).
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import nn

from dle_sumo import spec
from dle_sumo.errors import DLEError
from dle_sumo.models.encoders import DecisionEncoder, NetSize, mlp

BASIC_KEYS = ("vehicles", "vehicle_mask", "local_mask")  # what x_c and the flags read
CONTEXT_KEY = "context"  # the observation key of a ``context`` vector (B, context)


class QNetwork(nn.Module):
    def __init__(
        self,
        size: NetSize,
        use_local: bool,
        n_actions: int = len(spec.ACTIONS),
        frames: int = 1,
        context: int = 0,
    ):
        """``frames``: observations per input, each key (B, frames, ...), oldest first;
        ``context``: the width of the vector under ``CONTEXT_KEY`` appended to the state."""
        super().__init__()
        if frames > 1 and use_local:
            raise DLEError("history: stacked frames read the vehicles only, not local data")
        self.use_local, self.frames, self.context = use_local, frames, context
        # the observation keys it reads: the lane-node block only with local data in use
        self.input_keys = tuple(spec.observation_space().spaces) if use_local else BASIC_KEYS
        if context:
            self.input_keys = (*self.input_keys, CONTEXT_KEY)
        self.encoder = DecisionEncoder(size)
        dims = [frames * self.encoder.state_dim + context, size.head, size.head]
        self.head = DuelingHead(dims, n_actions) if size.dueling else mlp([*dims, n_actions], False)

    def encode(self, obs: dict[str, torch.Tensor]):
        """(x, x_c, x_l): x is the state the policy acts on (x_l where local data is on;
        with ``frames``, every frame's state; with ``context``, the vector appended)."""
        if self.frames > 1:
            return self._encode_frames(obs)
        local = obs["local_mask"][:, 0] if self.use_local else None
        x_c, x_l = self.encoder(obs, local)
        if self.context:
            return torch.cat([x_l, obs[CONTEXT_KEY]], dim=1), x_c, x_l
        return x_l, x_c, x_l  # x_l equals x_c on rows without local data

    def _encode_frames(self, obs: dict[str, torch.Tensor]):
        """Each of the B * frames observations through the one encoder, then each row's
        frames side by side: (B, frames * state_dim), oldest frame first."""
        rows = obs["vehicles"].shape[0]
        flat = {key: obs[key].flatten(0, 1) for key in BASIC_KEYS}
        x_c, _ = self.encoder(flat, None)
        x_c = x_c.reshape(rows, -1)
        x = torch.cat([x_c, obs[CONTEXT_KEY]], dim=1) if self.context else x_c
        return x, x_c, x_c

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
