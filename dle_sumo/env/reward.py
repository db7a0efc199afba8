"""The paper's reward (docs/method.md §2): r = w_c r_c + w_v r_v + w_l r_l + w_p r_p.

The terms are reported unweighted in ``info["rewards"]`` (as highway-env does). By
default the env returns the weighted sum mapped to [0, 1] as the paper's simulator does
(highway-env's merge env: ``lmap(r, [w_c + w_p, w_v], [0, 1])``; this env has no
right-lane term). Under the mapping every step alive earns about 0.85-1 and a crash
forfeits the rest of the episode, so safety dominates the return; ``mode="raw"`` gives
the plain weighted sum instead. Like highway-env, the mapped value is not clipped: a step
that changes lanes while holding several vehicles up can fall slightly below 0.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, fields
from typing import ClassVar

from dle_sumo.errors import Config, DLEError

REWARD_MODES = ("mapped", "raw")


@dataclass(frozen=True)
class RewardConfig(Config):
    collision: float = -1.0  # w_c
    speed: float = 0.2  # w_v
    lane_change: float = -0.05  # w_l
    politeness: float = -0.1  # w_p
    speed_range: tuple[float, float] = (0.0, 1.0)  # r_v's range, as fractions of the limit
    politeness_gap: float = 50.0  # m: vehicles farther than this are not held up by the ego
    mode: str = "mapped"  # "mapped": the paper's [0, 1] scale; "raw": the weighted sum

    RANGES: ClassVar[dict] = {
        # |w| <= 1e3: the mapped range [collision + politeness, speed] stays finite
        **{w: (-1e3, 1e3) for w in ("collision", "speed", "lane_change", "politeness")},
        "speed_range": (0.0, None),
        "politeness_gap": (0.0, None, True),
    }
    CHOICES: ClassVar[dict] = {"mode": REWARD_MODES}
    WHERE: ClassVar[str] = "reward config"

    def __post_init__(self):
        super().__post_init__()  # RANGES and CHOICES
        low, high = self.speed_range
        if not low < high:
            raise DLEError(f"reward config: speed_range must rise, got {self.speed_range}")
        floor, top = self.collision + self.politeness, self.speed
        if self.mode == "mapped" and not floor < top:
            raise DLEError(
                f"reward config: mode 'mapped' maps [collision + politeness, speed] = "
                f"[{floor}, {top}] to [0, 1], so speed must exceed collision + politeness"
            )


@dataclass(frozen=True)
class StepOutcome:
    """What the env measured over one decision: everything a reward term may read."""

    crashed: bool
    speed: float  # m/s, the ego's
    speed_limit: float  # m/s, the region's
    lane_changed: bool
    held_up: tuple[tuple[float, float], ...] = ()  # (speed, desired speed) of each vehicle
    # the ego holds up (its follower, side followers signalling in, junction foes yielding)


def speed_term(speed: float, limit: float, config: RewardConfig) -> float:
    """r_v: the ego's speed scaled over the road's speed range, clipped to [0, 1]."""
    low, high = (f * limit for f in config.speed_range)
    return min(max((speed - low) / (high - low), 0.0), 1.0)


def held_up_loss(speeds_and_desired: list[tuple[float, float]]) -> float:
    """r_p: summed relative speed loss (v_target - v) / v_target of held-up vehicles."""
    return float(sum(max(0.0, (vd - v) / vd) for v, vd in speeds_and_desired if vd > 0))


# Each term's unweighted value for one step, under the name of its weight field in
# RewardConfig: a new term is a weight field there plus one entry here.
TERM_VALUES: dict[str, Callable[[StepOutcome, RewardConfig], float]] = {
    "collision": lambda o, c: float(o.crashed),
    "speed": lambda o, c: speed_term(o.speed, o.speed_limit, c),
    "lane_change": lambda o, c: float(o.lane_changed),
    "politeness": lambda o, c: held_up_loss(list(o.held_up)),
}
TERMS = tuple(TERM_VALUES)
_unweighted = sorted(set(TERMS) - {f.name for f in fields(RewardConfig)})
if _unweighted:
    raise TypeError(f"reward terms without a weight field in RewardConfig: {_unweighted}")


def terms(outcome: StepOutcome, config: RewardConfig) -> dict[str, float]:
    """The step's unweighted terms (``info["rewards"]``)."""
    return {name: value(outcome, config) for name, value in TERM_VALUES.items()}


def weighted(terms: dict[str, float], config: RewardConfig) -> float:
    """The raw weighted sum: each term times the config field of the same name."""
    return float(sum(getattr(config, name) * terms[name] for name in TERMS))


def scalar(terms: dict[str, float], config: RewardConfig) -> float:
    """The reward the env returns, in the config's mode."""
    raw = weighted(terms, config)
    if config.mode == "raw":
        return raw
    # the paper's bounds (highway-env's merge env) name their terms: a new term enters
    # the [0, 1] mapping only if it is added here too
    low, high = config.collision + config.politeness, config.speed
    return (raw - low) / (high - low)
