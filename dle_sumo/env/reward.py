"""The paper's reward (method.md §2): r = w_c r_c + w_v r_v + w_l r_l + w_p r_p.

The terms are reported unweighted in ``info["rewards"]`` (as highway-env does). By
default the env returns the weighted sum mapped to [0, 1] as the paper's simulator does
(highway-env's merge env: ``lmap(r, [w_c + w_p, w_v], [0, 1])``; this env has no
right-lane term). Under the mapping every step alive earns about 0.85-1 and a crash
forfeits the rest of the episode, so safety dominates the return; ``mode="raw"`` gives
the plain weighted sum instead. Like highway-env, the mapped value is not clipped: a step
that changes lanes while holding several vehicles up can fall slightly below 0.
"""

from __future__ import annotations

from dataclasses import dataclass

REWARD_MODES = ("mapped", "raw")


@dataclass(frozen=True)
class RewardConfig:
    collision: float = -1.0  # w_c
    speed: float = 0.2  # w_v
    lane_change: float = -0.05  # w_l
    politeness: float = -0.1  # w_p
    speed_range: tuple[float, float] = (0.0, 1.0)  # r_v's range, as fractions of the limit
    politeness_gap: float = 50.0  # m: vehicles farther than this are not held up by the ego
    mode: str = "mapped"  # "mapped": the paper's [0, 1] scale; "raw": the weighted sum


TERMS = ("collision", "speed", "lane_change", "politeness")  # the weight field of each term


def speed_term(speed: float, limit: float, config: RewardConfig) -> float:
    """r_v: the ego's speed scaled over the road's speed range, clipped to [0, 1]."""
    low, high = (f * limit for f in config.speed_range)
    return min(max((speed - low) / (high - low), 0.0), 1.0)


def held_up_loss(speeds_and_desired: list[tuple[float, float]]) -> float:
    """r_p: summed relative speed loss (v_target - v) / v_target of held-up vehicles."""
    return float(sum(max(0.0, (vd - v) / vd) for v, vd in speeds_and_desired if vd > 0))


def weighted(terms: dict[str, float], config: RewardConfig) -> float:
    """The raw weighted sum: each term times the config field of the same name."""
    return float(sum(getattr(config, name) * terms[name] for name in TERMS))


def scalar(terms: dict[str, float], config: RewardConfig) -> float:
    """The reward the env returns, in the config's mode."""
    raw = weighted(terms, config)
    if config.mode == "raw":
        return raw
    low, high = config.collision + config.politeness, config.speed
    return (raw - low) / (high - low)
