"""GraphSAGE with mean aggregation over a batch of fixed-size, masked lane-node graphs.

Each graph's links become a row-normalised (N x N) adjacency built with one scatter
(``index_put_``), so a layer's MEAN over neighbours is one batched matrix product: no
Python loop over nodes, and on CPU several times faster (forward and backward) than
gathering and scattering per link. Links are used in both directions: a lane node hears
its predecessors and its successors (the env stores predecessor -> successor links), so
information flows up and down the lane.
"""

from __future__ import annotations

import torch
from torch import nn


def mean_adjacency(edges: torch.Tensor, edge_mask: torch.Tensor, node_mask: torch.Tensor):
    """(B, N, N) matrix A with A[b, i, j] = 1 / deg(i) for each usable link i - j.

    A link counts only if present and both ends are present nodes, so masked nodes
    neither send nor receive anything; duplicate links count once. Both directions go in
    with one scatter (the counts are small integers, so the sums are exact).
    """
    batch, n_nodes = node_mask.shape
    src, dst = edges[..., 0], edges[..., 1]
    rows = torch.arange(batch, device=edges.device).view(batch, 1).expand_as(src)
    weight = edge_mask * node_mask.gather(1, src) * node_mask.gather(1, dst)
    adj = torch.zeros(batch, n_nodes, n_nodes, device=edges.device, dtype=node_mask.dtype)
    # cat, not repeat: the same tensors, at a fraction of repeat's cost on these sizes
    index = (torch.cat([rows, rows], 1), torch.cat([dst, src], 1), torch.cat([src, dst], 1))
    adj.index_put_(index, torch.cat([weight, weight], 1), accumulate=True)
    adj = adj.clamp_(max=1.0)
    adj.diagonal(dim1=1, dim2=2).zero_()  # a self-link is not a neighbour
    return adj / adj.sum(dim=2, keepdim=True).clamp(min=1.0)


class SAGELayer(nn.Module):
    """h_N = relu(MEAN(h_u, u in N(n))); h' = relu(W [h, h_N]) (docs/method.md section 5).

    Masked nodes are not zeroed here: their columns of ``adj`` are 0, so they reach no
    neighbour, and ``GraphSAGE`` zeroes them once after the last layer.
    """

    def __init__(self, dim_in: int, dim_out: int):
        super().__init__()
        self.linear = nn.Linear(2 * dim_in, dim_out)

    def forward(self, h, adj):
        h_n = torch.relu(torch.bmm(adj, h))
        return torch.relu(self.linear(torch.cat([h, h_n], dim=-1)))


class GraphSAGE(nn.Module):
    """A stack of SAGE layers over (B, N, F) node features with node and edge masks."""

    def __init__(self, dim: int, layers: int = 2):
        super().__init__()
        self.layers = nn.ModuleList(SAGELayer(dim, dim) for _ in range(layers))

    def forward(self, h, edges, edge_mask, node_mask, adj=None):
        """``adj``: the batch's ``mean_adjacency``, if already built (then ``edges`` and
        ``edge_mask`` are not read)."""
        if adj is None:
            adj = mean_adjacency(edges, edge_mask, node_mask)
        for layer in self.layers:
            h = layer(h, adj)
        return h * node_mask.unsqueeze(-1)
