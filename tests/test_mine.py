"""MINE recovers a known mutual information: correlated Gaussians."""

import torch

from dle_sumo.models.mine import MINE, gaussian_mi

torch.set_num_threads(1)  # tiny nets: extra threads only contend on the 2-core machine


def correlated(n, dim, rho, gen):
    x = torch.randn(n, dim, generator=gen)
    noise = torch.randn(n, dim, generator=gen)
    return x, rho * x + (1 - rho**2) ** 0.5 * noise


def test_mine_estimates_gaussian_mi():
    torch.manual_seed(0)
    gen = torch.Generator().manual_seed(1)
    dim, rho = 2, 0.8
    truth = gaussian_mi(rho, dim)  # 1.02 nats
    mine = MINE(dim, dim, hidden=64, ema_rate=0.01)
    opt = torch.optim.Adam(mine.parameters(), lr=3e-3)
    for _ in range(500):
        x, y = correlated(256, dim, rho, gen)
        loss, _ = mine(x, y, gen)
        opt.zero_grad()
        loss.backward()
        opt.step()
    with torch.no_grad():
        x, y = correlated(20_000, dim, rho, gen)
        _, estimate = mine(x, y, gen)
    assert abs(float(estimate) - truth) < 0.15, (float(estimate), truth)


def test_mine_near_zero_for_independent():
    torch.manual_seed(0)
    gen = torch.Generator().manual_seed(2)
    mine = MINE(2, 2, hidden=32)
    opt = torch.optim.Adam(mine.parameters(), lr=1e-3)
    for _ in range(300):
        x, y = torch.randn(256, 2, generator=gen), torch.randn(256, 2, generator=gen)
        loss, _ = mine(x, y, gen)
        opt.zero_grad()
        loss.backward()
        opt.step()
    x, y = torch.randn(20_000, 2, generator=gen), torch.randn(20_000, 2, generator=gen)
    with torch.no_grad():
        _, estimate = mine(x, y, gen)
    assert abs(float(estimate)) < 0.1
