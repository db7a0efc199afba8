"""The study's metrics (method.md §8): APR and the collision rate over seeds.

APR = sum_i G^i_pi / sum_i G^i_ref over the test regions i, with G^i the mean episode
reward in region i and G^i_ref that of a reference policy: the region's own optimal
policy (the LM trained only in region i) or GM, as the paper normalised. A policy's APR
is computed per training seed against the reference's mean over seeds; the spread over
seeds gives its confidence interval (``evaluate.mean_ci``).
"""

from __future__ import annotations


def apr(policy_means: dict[str, float], reference_means: dict[str, float]) -> float:
    """sum_i G^i_pi / sum_i G^i_ref over the regions in ``policy_means``."""
    denominator = sum(reference_means[r] for r in policy_means)
    if denominator == 0:
        return float("nan")
    return sum(policy_means.values()) / denominator
