"""The paper's reward (method.md §2): r = w_c r_c + w_v r_v + w_l r_l + w_p r_p.

The terms are reported unweighted in ``info["rewards"]`` (as highway-env does) and the
env returns their raw weighted sum; the paper gives no mapping to [0, 1], so none is made.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class RewardConfig:
    collision: float = -1.0  # w_c
    speed: float = 0.2  # w_v
    lane_change: float = -0.05  # w_l
    politeness: float = -0.1  # w_p
    speed_range: tuple[float, float] = (0.0, 1.0)  # r_v's range, as fractions of the limit
    politeness_gap: float = 50.0  # m: vehicles farther than this are not held up by the ego


def speed_term(speed: float, limit: float, config: RewardConfig) -> float:
    """r_v: the ego's speed scaled over the road's speed range, clipped to [0, 1]."""
    low, high = (f * limit for f in config.speed_range)
    return min(max((speed - low) / (high - low), 0.0), 1.0)


def held_up_loss(speeds_and_desired: list[tuple[float, float]]) -> float:
    """r_p: summed relative speed loss (v_target - v) / v_target of held-up vehicles."""
    return float(sum(max(0.0, (vd - v) / vd) for v, vd in speeds_and_desired if vd > 0))


def weighted(terms: dict[str, float], config: RewardConfig) -> float:
    return (
        config.collision * terms["collision"]
        + config.speed * terms["speed"]
        + config.lane_change * terms["lane_change"]
        + config.politeness * terms["politeness"]
    )
