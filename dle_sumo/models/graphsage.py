"""GraphSAGE with mean aggregation over a batch of fixed-size, masked lane-node graphs.

The batch is flattened into one graph of B * N nodes so a layer is a handful of tensor ops
(``index_add_``), never a Python loop over nodes. Links are used in both directions: a
lane node hears its predecessors and its successors (the env stores predecessor ->
successor links), so information flows up and down the lane.
"""

from __future__ import annotations

import torch
from torch import nn


def flat_links(edges: torch.Tensor, edge_mask: torch.Tensor, node_mask: torch.Tensor):
    """Source, target and weight of every usable link in the flattened batch graph.

    A link counts only if it is present and both its ends are present nodes, so masked
    nodes neither send nor receive anything.
    """
    batch, n_nodes = node_mask.shape
    offset = (torch.arange(batch, device=edges.device) * n_nodes).view(batch, 1)
    src = (edges[..., 0] + offset).reshape(-1)
    dst = (edges[..., 1] + offset).reshape(-1)
    flat_mask = node_mask.reshape(-1)
    weight = edge_mask.reshape(-1) * flat_mask[src] * flat_mask[dst]
    return torch.cat([src, dst]), torch.cat([dst, src]), torch.cat([weight, weight])


def mean_neighbours(h: torch.Tensor, src: torch.Tensor, dst: torch.Tensor, weight: torch.Tensor):
    """MEAN over each node's neighbours of ``h`` (flattened nodes x features); 0 if none."""
    total = torch.zeros_like(h).index_add_(0, dst, h[src] * weight.unsqueeze(-1))
    count = torch.zeros(h.shape[0], device=h.device, dtype=h.dtype).index_add_(0, dst, weight)
    return total / count.clamp(min=1.0).unsqueeze(-1)


class SAGELayer(nn.Module):
    """h_N = relu(MEAN(h_u, u in N(n))); h' = relu(W [h, h_N]) (method.md section 5)."""

    def __init__(self, dim_in: int, dim_out: int):
        super().__init__()
        self.linear = nn.Linear(2 * dim_in, dim_out)

    def forward(self, h, src, dst, weight, node_mask_flat):
        h_n = torch.relu(mean_neighbours(h, src, dst, weight))
        out = torch.relu(self.linear(torch.cat([h, h_n], dim=-1)))
        return out * node_mask_flat.unsqueeze(-1)


class GraphSAGE(nn.Module):
    """A stack of SAGE layers over (B, N, F) node features with node and edge masks."""

    def __init__(self, dim: int, layers: int = 2):
        super().__init__()
        self.layers = nn.ModuleList(SAGELayer(dim, dim) for _ in range(layers))

    def forward(self, h, edges, edge_mask, node_mask):
        batch, n_nodes, dim = h.shape
        src, dst, weight = flat_links(edges, edge_mask, node_mask)
        mask_flat = node_mask.reshape(-1)
        h = h.reshape(batch * n_nodes, dim) * mask_flat.unsqueeze(-1)
        for layer in self.layers:
            h = layer(h, src, dst, weight, mask_flat)
        return h.view(batch, n_nodes, -1)
