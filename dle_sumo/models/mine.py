"""MINE (Belghazi et al. 2018): a Donsker-Varadhan lower bound on I(A; B).

I >= E_P(A,B)[T(a, b)] - log E_P(A)P(B)[exp T(a, b)], marginal samples made by shuffling
the B side of the batch. The gradient of the log term is biased on minibatches; MINE's
correction replaces its denominator by a moving average of E[exp T] (rate ``ema_rate``).
"""

from __future__ import annotations

import math

import torch
from torch import nn

from dle_sumo.models.encoders import mlp


class StatisticsNetwork(nn.Module):
    """T_w(a, b): a scalar score of a pair, an MLP over their concatenation, softly
    bounded to (-bound, bound).

    The first layer is split, W [a; b] = W_a a + W_b b, so the joint and the shuffled
    pairs share one pass over each side (``pairs``). The bound matters: an encoding is a
    deterministic function of the state, so I(S; X_c) is not finite and, unbounded, T
    learns ever larger scores until exp(T) overflows (seen within 1-2 k updates).
    Bounded, the DV bound saturates instead.
    """

    def __init__(self, dim_a: int, dim_b: int, hidden: int = 64, bound: float = 10.0):
        super().__init__()
        self.in_a = nn.Linear(dim_a, hidden)
        self.in_b = nn.Linear(dim_b, hidden, bias=False)
        self.rest = mlp([hidden, hidden, 1], last_relu=False)
        self.bound = bound

    def score(self, pre: torch.Tensor) -> torch.Tensor:
        raw = self.rest(torch.relu(pre)).squeeze(-1)
        return self.bound * torch.tanh(raw / self.bound)

    def forward(self, a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
        return self.score(self.in_a(a) + self.in_b(b))

    def pairs(self, a: torch.Tensor, b: torch.Tensor, perm: torch.Tensor):
        """(T(a_i, b_i), T(a_i, b_perm(i))) for all i."""
        pa, pb = self.in_a(a), self.in_b(b)
        return self.score(pa + pb), self.score(pa + pb[perm])


class MINE(nn.Module):
    """A statistics network plus the moving average of E[exp T] on the marginal."""

    def __init__(self, dim_a: int, dim_b: int, hidden: int = 64, ema_rate: float = 0.01):
        super().__init__()
        self.t = StatisticsNetwork(dim_a, dim_b, hidden)
        self.ema_rate = ema_rate
        self.ema: torch.Tensor  # E[e^T]'s moving average, a buffer (saved with the weights)
        self.register_buffer("ema", torch.tensor(float("nan")))

    def forward(self, a: torch.Tensor, b: torch.Tensor, generator=None):
        """(loss, estimate): minimising ``loss`` maximises the bound with the corrected
        gradient; ``estimate`` is the DV bound on this batch, in nats."""
        n = a.shape[0]
        perm = torch.randperm(n, generator=generator, device="cpu").to(b.device)
        t_joint, t_marg = self.t.pairs(a, b, perm)
        t_joint = t_joint.mean()
        log_mean_exp = torch.logsumexp(t_marg, 0) - math.log(n)
        estimate = t_joint - log_mean_exp
        mean_exp = log_mean_exp.exp()
        with torch.no_grad():
            if torch.isnan(self.ema):
                self.ema.copy_(mean_exp)
            else:
                self.ema.mul_(1 - self.ema_rate).add_(self.ema_rate * mean_exp)
        # d/dw log E[e^T] ~ d/dw E[e^T] / ema: the bias-corrected gradient of the log term
        loss = -(t_joint - mean_exp / self.ema.clamp(min=1e-8))
        return loss, estimate.detach()


def gaussian_mi(rho: float, dim: int) -> float:
    """I(X; Y) of ``dim`` independent pairs of unit Gaussians with correlation ``rho``."""
    return -0.5 * dim * math.log(1 - rho * rho)
