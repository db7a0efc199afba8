"""A probe: how well a small classifier tells two classes apart from single feature
vectors, scored on held-out groups (episodes), with an interval that does not pretend
the vectors of one group are independent.

The classifier is a logistic regression (``hidden`` 0) or an MLP of two hidden layers
(``hidden`` units each), fitted full-batch with L-BFGS on features standardised by the
training split's mean and standard deviation (columns constant there are dropped: they
carry nothing a weight could learn), with an L2 penalty on the weights. Full-batch
L-BFGS from a seeded initialisation, on one thread, is deterministic on one machine.
"""

from __future__ import annotations

import math
from contextlib import contextmanager
from dataclasses import dataclass
from statistics import NormalDist
from typing import ClassVar

import numpy as np
import torch

from dle_sumo.errors import Config, DLEError
from dle_sumo.experiments.common.metrics import CI_LEVEL


@dataclass(frozen=True)
class ProbeConfig(Config):
    WHERE: ClassVar[str] = "probe"
    RANGES: ClassVar[dict] = {
        "hidden": (0, 4096),
        "weight_decay": (0.0, 1e3),
        "steps": (1, 100_000),
    }

    hidden: int = 0  # 0: logistic regression; else an MLP of two hidden layers this wide
    weight_decay: float = 1e-3  # L2 on the weights (not the biases), added to the mean loss
    steps: int = 300  # L-BFGS iterations
    seed: int = 0  # the initialisation


LOGISTIC = ProbeConfig()
MLP = ProbeConfig(hidden=64)


@contextmanager
def one_thread():
    """torch on one thread: one summation order whatever the machine's thread count, and
    on busy shared cores two threads fitted the MLP 100 times slower (586 s against 5 s)."""
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        yield
    finally:
        torch.set_num_threads(threads)


def _network(features: int, hidden: int) -> torch.nn.Module:
    if hidden == 0:
        return torch.nn.Linear(features, 1)
    return torch.nn.Sequential(
        torch.nn.Linear(features, hidden),
        torch.nn.ReLU(),
        torch.nn.Linear(hidden, hidden),
        torch.nn.ReLU(),
        torch.nn.Linear(hidden, 1),
    )


@dataclass
class Probe:
    """A fitted classifier: ``prob(x)`` is P(class 1) for each row of x."""

    keep: np.ndarray  # the columns used
    mean: np.ndarray
    scale: np.ndarray
    net: torch.nn.Module

    def prob(self, x: np.ndarray) -> np.ndarray:
        z = torch.from_numpy(((x[:, self.keep] - self.mean) / self.scale).astype(np.float32))
        with torch.no_grad(), one_thread():
            return torch.sigmoid(self.net(z)[:, 0]).numpy()


def fit(x: np.ndarray, y: np.ndarray, config: ProbeConfig = LOGISTIC) -> Probe:
    """The classifier of ``y`` (0/1) from the rows of ``x``, both classes needed."""
    if len(np.unique(y)) != 2:
        raise DLEError(f"probe: the training split needs both classes, got {np.unique(y)}")
    std = x.std(axis=0)
    keep = np.flatnonzero(std > 0)
    mean, scale = x[:, keep].mean(axis=0), std[keep]
    z = torch.from_numpy(((x[:, keep] - mean) / scale).astype(np.float32))
    target = torch.from_numpy(y.astype(np.float32))
    with torch.random.fork_rng():  # the seed's initialisation, the caller's RNG untouched
        torch.manual_seed(config.seed)
        net = _network(len(keep), config.hidden)
    weights = [p for name, p in net.named_parameters() if name.endswith("weight")]
    optimiser = torch.optim.LBFGS(
        net.parameters(), max_iter=config.steps, line_search_fn="strong_wolfe"
    )
    loss_of = torch.nn.BCEWithLogitsLoss()

    def closure():
        optimiser.zero_grad()
        loss = loss_of(net(z)[:, 0], target)
        loss = loss + 0.5 * config.weight_decay * sum((w * w).sum() for w in weights)
        loss.backward()
        return loss

    with one_thread():
        optimiser.step(closure)
    return Probe(keep, mean, scale, net)


def wilson(p: float, n: int, level: float = CI_LEVEL) -> tuple[float, float]:
    """The Wilson score interval of a share ``p`` of ``n`` trials."""
    if n <= 0:
        return float("nan"), float("nan")
    z = NormalDist().inv_cdf(0.5 + level / 2)
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return max(0.0, centre - half), min(1.0, centre + half)


def score(prob: np.ndarray, y: np.ndarray, group: np.ndarray, level: float = CI_LEVEL) -> dict:
    """Accuracy over the rows, with its Wilson interval counting each group (episode) as
    one trial (as if its rows were fully correlated: conservative); and the groups'
    vote: the share of groups whose mean probability names their class."""
    correct = (prob > 0.5) == (y == 1)
    accuracy = float(correct.mean())
    groups = np.unique(group)
    votes = [(prob[group == g].mean() > 0.5) == (y[group == g][0] == 1) for g in groups]
    low, high = wilson(accuracy, len(groups), level)
    return {
        "accuracy": accuracy,
        "ci": [low, high],
        "episode_vote": float(np.mean(votes)),
        "observations": int(len(y)),
        "episodes": int(len(groups)),
    }
