"""The study's metrics (method.md §8): APR and the collision rate over seeds.

APR = sum_i G^i_pi / sum_i G^i_ref over the test regions i, with G^i the mean episode
reward in region i and G^i_ref that of a reference policy: the region's own optimal
policy (the LM trained only in region i) or GM, as the paper normalised. A policy's APR
is computed per training seed against the reference's mean over seeds; the spread over
seeds gives its confidence interval (``mean_ci``).
"""

from __future__ import annotations

import math
from statistics import NormalDist

import numpy as np

CI_LEVEL = 0.9  # the paper's intervals: training curves' shading, the study's ± over seeds


def apr(policy_means: dict[str, float], reference_means: dict[str, float]) -> float:
    """sum_i G^i_pi / sum_i G^i_ref over the regions in ``policy_means``."""
    denominator = sum(reference_means[r] for r in policy_means)
    if denominator == 0:
        return float("nan")
    return sum(policy_means.values()) / denominator


def t_quantile(p: float, dof: int) -> float:
    """Student t quantile: exact for 1 and 2 degrees of freedom (2 or 3 seeds), else the
    Cornish-Fisher expansion around the normal quantile (within 1 % from 3 on); numpy and
    the standard library have no t distribution, and scipy is not a dependency."""
    if dof <= 0:
        return float("nan")
    if dof == 1:
        return math.tan(math.pi * (p - 0.5))
    if dof == 2:
        return (2 * p - 1) * math.sqrt(2 / (4 * p * (1 - p)))
    z = NormalDist().inv_cdf(p)
    g1 = (z**3 + z) / 4
    g2 = (5 * z**5 + 16 * z**3 + 3 * z) / 96
    g3 = (3 * z**7 + 19 * z**5 + 17 * z**3 - 15 * z) / 384
    return z + g1 / dof + g2 / dof**2 + g3 / dof**3


def mean_ci(values, level: float = CI_LEVEL) -> tuple[float, float]:
    """(mean, half-width of the two-sided ``level`` confidence interval)."""
    x = np.asarray(values, dtype=float)
    if x.size < 2:
        return float(x.mean()) if x.size else float("nan"), float("nan")
    half = t_quantile(0.5 + level / 2, x.size - 1) * x.std(ddof=1) / math.sqrt(x.size)
    return float(x.mean()), float(half)
