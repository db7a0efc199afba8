"""The decision-state encoder: vehicle MLP, road MLP + GraphSAGE, and the combiner g_phi.

x_i = x^v_i W0 + sum_j relu(x^r_j) W1 for each vehicle i over the lane nodes it is linked
to (docs/method.md section 5). One pass yields both x_c (vehicle term only: the basic state)
and x_l (with the road term): the road term is the only thing local data adds, so
x_l - x_c is exactly what the regional statistics contribute, and MINE gets both at the
cost of one forward pass.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import torch
import torch.nn.functional as F
from torch import nn

from dle_sumo import spec
from dle_sumo.errors import Config
from dle_sumo.models.graphsage import GraphSAGE, mean_adjacency


class MLP(nn.Sequential):
    """Linear and ReLU layers, run as plain ``F.linear`` / ``relu`` calls: the same ops
    and weights (and state-dict keys) as ``nn.Sequential``, without a module call per
    layer, whose Python overhead is a noticeable share of these small layers' cost."""

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        for layer in self:
            x = F.linear(x, layer.weight, layer.bias) if isinstance(layer, nn.Linear) else x.relu()
        return x


def mlp(dims: list[int], last_relu: bool = True) -> MLP:
    layers: list[nn.Module] = []
    for i, (a, b) in enumerate(zip(dims[:-1], dims[1:], strict=True)):
        layers.append(nn.Linear(a, b))
        if last_relu or i < len(dims) - 2:
            layers.append(nn.ReLU())
    return MLP(*layers)


@dataclass(frozen=True)
class NetSize(Config):
    """The network's shape. ``hidden``: the encoders and GraphSAGE; ``state``: the
    per-vehicle decision state (the flat state is N_VEHICLES * state); ``head``: the
    Q-network's two hidden layers; ``dueling``: whether the head ends in value and
    advantage streams (``qnet.DuelingHead``) or in one linear layer."""

    hidden: int = 32  # width of the encoders and GraphSAGE
    state: int = 32  # per-vehicle decision state (the flat state is N_VEHICLES times it)
    head: int = 128  # the Q-network's two hidden layers
    sage_layers: int = 2  # GraphSAGE layers over the lane-node graph
    # end the head in value and advantage streams (dueling DQN); off by default: a
    # 3-seed probe found no net safety gain (docs/learner.md)
    dueling: bool = False

    RANGES: ClassVar[dict] = {
        name: (1, None) for name in ("hidden", "state", "head", "sage_layers")
    }
    WHERE: ClassVar[str] = "network size"
    OLD_VALUES: ClassVar[dict] = {"dueling": False}  # added in 1b666b5: the plain head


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

    def road_term(self, road: dict[str, torch.Tensor]) -> torch.Tensor:
        """sum_j relu(x^r_j) W1 over each vehicle's linked lane nodes: (B, V, state), for
        the rows of ``road`` (``road_inputs``). GraphSAGE's output is already >= 0 (a relu,
        then the node mask), so the relu is the identity, values and gradients alike, and
        is not applied again."""
        x_r = self.sage(
            self.road_mlp(road["nodes"]), None, None, road["node_mask"], road["adjacency"]
        )
        batch = x_r.shape[0]
        rows = torch.arange(batch, device=x_r.device).view(batch, 1, 1)
        linked = x_r[rows, road["vehicle_nodes"]]  # (B, V, L, hidden)
        linked = linked * road["vehicle_node_mask"].unsqueeze(-1)
        return self.w1(linked.sum(dim=2)) * road["vehicle_mask"].unsqueeze(-1)

    def forward(self, obs: dict[str, torch.Tensor], local: torch.Tensor | None):
        """``local`` (B,) in {0, 1}: which rows get the road term (None: no row, as for LM
        and GM). Returns (x_c, x_l), each (B, N_VEHICLES * state); absent vehicles are
        zero. The road branch runs only on the rows that use it, and not at all when none
        does."""
        x_c = self.vehicle_term(obs) * obs["vehicle_mask"].unsqueeze(-1)
        if local is None:
            return x_c.flatten(1), x_c.flatten(1)
        rows = torch.nonzero(local > 0.5).squeeze(1)
        if rows.numel() == 0:
            x_l = x_c
        else:
            road = road_inputs(obs, rows)
            if rows.numel() == local.shape[0]:
                x_l = x_c + self.road_term(road)
            else:
                x_l = x_c.index_add(0, rows, self.road_term(road))
        return x_c.flatten(1), x_l.flatten(1)


ROAD_KEYS = ("nodes", "node_mask", "vehicle_nodes", "vehicle_node_mask", "vehicle_mask")


def road_inputs(obs: dict[str, Any], rows: torch.Tensor, adj=None) -> dict[str, Any]:
    """What the road branch reads, for the batch rows ``rows``, with their adjacency
    (``adj``, if built already): taken from the batch's ``"road"`` entry when
    ``with_road_inputs`` built it for these rows (the online and target networks then
    share one selection and one adjacency)."""
    road = obs.get("road")
    if road is not None and torch.equal(road["rows"], rows):
        return road
    if rows.numel() == obs["local_mask"].shape[0]:
        sub = obs  # every row: no copy
    else:
        keys = ROAD_KEYS if adj is not None else (*ROAD_KEYS, "edges", "edge_mask")
        sub = {k: obs[k].index_select(0, rows) for k in keys}
    if adj is None:
        adj = mean_adjacency(sub["edges"], sub["edge_mask"], sub["node_mask"])
    return {"rows": rows, "adjacency": adj, **{k: sub[k] for k in ROAD_KEYS}}


def with_road_inputs(*batches: dict[str, Any]) -> list[dict[str, Any]]:
    """The batches with the road branch's inputs prepared once under ``"road"``, for the
    rows with local data (the ones DLE's networks run the branch on); one adjacency
    scatter serves all the batches (obs and next_obs)."""
    rows = [torch.nonzero(b["local_mask"][:, 0] > 0.5).squeeze(1) for b in batches]
    todo = [i for i, b in enumerate(batches) if rows[i].numel() and "road" not in b]
    if not todo:
        return list(batches)
    graph = {
        k: torch.cat([batches[i][k].index_select(0, rows[i]) for i in todo])
        for k in ("edges", "edge_mask", "node_mask")
    }
    adj = mean_adjacency(graph["edges"], graph["edge_mask"], graph["node_mask"])
    out, start = list(batches), 0
    for i in todo:
        n = rows[i].numel()
        road = road_inputs(batches[i], rows[i], adj[start : start + n])
        out[i], start = {**batches[i], "road": road}, start + n
    return out
