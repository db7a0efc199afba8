"""GraphSAGE layer: permutation equivariance; masked nodes and links have no effect."""

import numpy as np
import torch

from dle_sumo.models.graphsage import GraphSAGE, mean_adjacency

torch.set_num_threads(1)
N, E, F = 10, 16, 8


def graph(seed=0):
    gen = torch.Generator().manual_seed(seed)
    h = torch.randn(2, N, F, generator=gen)
    edges = torch.randint(0, N, (2, E, 2), generator=gen)
    return h, edges, torch.ones(2, E), torch.ones(2, N)


def test_permuting_nodes_permutes_output():
    torch.manual_seed(0)
    sage = GraphSAGE(F, layers=2)
    h, edges, emask, nmask = graph()
    perm = torch.randperm(N)
    inverse = torch.argsort(perm)  # new index of old node i is inverse[i]
    out = sage(h, edges, emask, nmask)
    out_p = sage(h[:, perm], inverse[edges], emask, nmask[:, perm])
    assert torch.allclose(out_p, out[:, perm], atol=1e-6)


def test_permuting_edges_changes_nothing():
    torch.manual_seed(0)
    sage = GraphSAGE(F)
    h, edges, emask, nmask = graph(1)
    perm = torch.randperm(E)
    assert torch.allclose(sage(h, edges, emask, nmask), sage(h, edges[:, perm], emask, nmask))


def test_masked_nodes_have_no_effect():
    torch.manual_seed(0)
    sage = GraphSAGE(F)
    h, edges, emask, nmask = graph(2)
    nmask[:, 7:] = 0.0  # nodes 7.. are padding
    out = sage(h, edges, emask, nmask)
    h2 = h.clone()
    h2[:, 7:] = torch.randn(2, N - 7, F) * 100  # garbage in the padding
    out2 = sage(h2, edges, emask, nmask)
    assert torch.allclose(out, out2, atol=1e-6)
    assert torch.all(out[:, 7:] == 0)
    # and the same as the graph with the padding removed outright
    keep = (edges < 7).all(-1)
    small = sage(h[:, :7], edges.clamp(max=6), emask * keep, nmask[:, :7])
    assert torch.allclose(out[:, :7], small, atol=1e-6)


def test_masked_links_have_no_effect():
    torch.manual_seed(0)
    sage = GraphSAGE(F)
    h, edges, emask, nmask = graph(3)
    emask[:, 10:] = 0.0
    scrambled = edges.clone()
    scrambled[:, 10:] = torch.randint(0, N, (2, E - 10, 2))
    assert torch.allclose(sage(h, edges, emask, nmask), sage(h, scrambled, emask, nmask))


def test_mean_adjacency_is_the_neighbour_mean():
    edges = torch.tensor([[[0, 1], [1, 2], [0, 1]]])  # a duplicate link counts once
    adj = mean_adjacency(edges, torch.ones(1, 3), torch.ones(1, 4))
    expected = np.array([[0, 1, 0, 0], [0.5, 0, 0.5, 0], [0, 1, 0, 0], [0, 0, 0, 0]])
    assert np.allclose(adj[0].numpy(), expected)
