"""The decision-state encoder: vehicle MLP, road MLP + GraphSAGE, and the combiner g_phi.

x_i = x^v_i W0 + sum_j relu(x^r_j) W1 for each vehicle i over the lane nodes it is linked
to (method.md section 5). One pass yields both x_c (vehicle term only: the basic state)
and x_l (with the road term): the road term is the only thing local data adds, so
x_l - x_c is exactly what the regional statistics contribute, and MINE gets both at the
cost of one forward pass.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import torch
from torch import nn

from dle_sumo import spec
from dle_sumo.errors import check_fields
from dle_sumo.models.graphsage import GraphSAGE


def mlp(dims: list[int], last_relu: bool = True) -> nn.Sequential:
    layers: list[nn.Module] = []
    for i, (a, b) in enumerate(zip(dims[:-1], dims[1:], strict=True)):
        layers.append(nn.Linear(a, b))
        if last_relu or i < len(dims) - 2:
            layers.append(nn.ReLU())
    return nn.Sequential(*layers)


@dataclass(frozen=True)
class NetSize:
    """Widths of the network. ``hidden``: the encoders and GraphSAGE; ``state``: the
    per-vehicle decision state (the flat state is N_VEHICLES * state); ``head``: the
    Q-network's two hidden layers."""

    hidden: int = 32  # width of the encoders and GraphSAGE
    state: int = 32  # per-vehicle decision state (the flat state is N_VEHICLES times it)
    head: int = 128  # the Q-network's two hidden layers
    sage_layers: int = 2  # GraphSAGE layers over the lane-node graph

    RANGES: ClassVar[dict] = {
        name: (1, None) for name in ("hidden", "state", "head", "sage_layers")
    }

    def __post_init__(self):
        check_fields(self, "network size")


class DecisionEncoder(nn.Module):
    """Observation dict (batched tensors) -> flat decision states (x_c, x_l)."""

    def __init__(self, size: NetSize):
        super().__init__()
        h = size.hidden
        self.vehicle_mlp = mlp([spec.VEHICLE_FEATURES, h, h])  # MLP_theta_v
        self.road_mlp = mlp([spec.NODE_FEATURES, h, h])  # MLP_theta_r
        self.sage = GraphSAGE(h, size.sage_layers)
        self.w0 = nn.Linear(h, size.state)
        self.w1 = nn.Linear(h, size.state, bias=False)
        self.state_dim = spec.N_VEHICLES * size.state

    def vehicle_term(self, obs: dict[str, torch.Tensor]) -> torch.Tensor:
        return self.w0(self.vehicle_mlp(obs["vehicles"]))  # (B, V, state)

    def road_term(self, obs: dict[str, torch.Tensor]) -> torch.Tensor:
        """sum_j relu(x^r_j) W1 over each vehicle's linked lane nodes: (B, V, state)."""
        x_r = self.sage(
            self.road_mlp(obs["nodes"]),
            obs["edges"],
            obs["edge_mask"],
            obs["node_mask"],
            obs.get("adjacency"),
        )
        batch = x_r.shape[0]
        rows = torch.arange(batch, device=x_r.device).view(batch, 1, 1)
        linked = torch.relu(x_r[rows, obs["vehicle_nodes"]])  # (B, V, L, hidden)
        linked = linked * obs["vehicle_node_mask"].unsqueeze(-1)
        return self.w1(linked.sum(dim=2))

    def forward(self, obs: dict[str, torch.Tensor], local: torch.Tensor):
        """``local`` (B,) in {0, 1}: which rows get the road term. Returns (x_c, x_l), each
        (B, N_VEHICLES * state); absent vehicles are zero. The road branch is skipped
        when no row uses it (the basic policy, LM and GM)."""
        vmask = obs["vehicle_mask"].unsqueeze(-1)
        x_c = self.vehicle_term(obs) * vmask
        rows = torch.nonzero(local > 0.5).squeeze(1)
        if rows.numel() == 0:
            x_l = x_c
        elif rows.numel() == local.shape[0]:
            x_l = x_c + self.road_term(obs) * vmask
        else:  # the road branch runs only on the rows that use it
            sub = {k: v.index_select(0, rows) for k, v in obs.items()}
            road = torch.zeros_like(x_c).index_add(0, rows, self.road_term(sub) * vmask[rows])
            x_l = x_c + road
        return x_c.flatten(1), x_l.flatten(1)
