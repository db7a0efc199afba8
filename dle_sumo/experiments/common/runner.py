"""The one episode runner shared by training, evaluation and the study.

``run_episode`` plays one episode with a policy callable ``policy(obs, info) -> action``
and returns its ``EpisodeStats``; training hooks in through ``on_reset`` / ``on_step``.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field

import numpy as np

from dle_sumo.env.reward import TERMS as REWARD_TERMS  # the reward's own list
from dle_sumo.spec import Observation, StepInfo


@dataclass
class EpisodeStats:
    region: str = ""
    local_data: bool = False
    seed: int | None = None
    reward: float = 0.0  # the episode's return (undiscounted sum of the env's rewards)
    terms: dict[str, float] = field(default_factory=lambda: dict.fromkeys(REWARD_TERMS, 0.0))
    crashed: bool = False
    crash: dict | None = None  # the env's crash record (kind, other vehicle, origin)
    mean_speed: float = 0.0  # m/s over the episode's decision steps
    route_start: float = 0.0  # m along the ego's route after the reset (info's ego_route_pos)
    route_end: float = 0.0  # ... and after the last step (metrics.driving: distance, pass)
    lane_changes: int = 0
    actions: list[int] = field(default_factory=list)  # each decision's action, in order
    steps: int = 0
    complete: bool = False  # ended by the env (terminated / truncated), not by max_steps
    policy_seconds: list[float] = field(default_factory=list, repr=False)

    def to_dict(self) -> dict:
        d = asdict(self)
        d.pop("policy_seconds")
        return d


def run_episode(
    env,
    policy: Callable[[Observation, StepInfo], int],
    *,
    seed: int | None = None,
    options: dict | None = None,
    on_reset: Callable[[Observation, StepInfo], None] | None = None,
    on_step: Callable[..., None] | None = None,
    max_steps: int | None = None,
    time_policy: bool = False,
) -> EpisodeStats:
    """Plays until the env ends the episode or ``max_steps`` steps are taken.

    ``on_step(obs, action, reward, next_obs, terminated, truncated, info)`` runs after
    every step; ``time_policy`` records each policy call's wall time (decision latency).
    """
    obs, info = env.reset(seed=seed, options=options)
    stats = EpisodeStats(
        region=str(info.get("region", "")), local_data=bool(info.get("local_data", False))
    )
    stats.seed = seed
    stats.route_start = stats.route_end = float(info.get("ego_route_pos", 0.0))
    if on_reset is not None:
        on_reset(obs, info)
    speeds = []
    while max_steps is None or stats.steps < max_steps:
        if time_policy:
            t0 = time.perf_counter()
            action = int(policy(obs, info))
            stats.policy_seconds.append(time.perf_counter() - t0)
        else:
            action = int(policy(obs, info))
        next_obs, reward, terminated, truncated, info = env.step(action)
        stats.actions.append(action)
        stats.steps += 1
        stats.reward += float(reward)
        for key in REWARD_TERMS:
            stats.terms[key] += float(info.get("rewards", {}).get(key, 0.0))
        stats.crashed |= bool(info.get("crashed", False))
        if info.get("crash") is not None:
            stats.crash = info["crash"]
        stats.lane_changes += int(bool(info.get("lane_changed", False)))
        speeds.append(float(info.get("speed", 0.0)))
        stats.route_end = float(info.get("ego_route_pos", stats.route_end))
        if on_step is not None:
            on_step(obs, action, reward, next_obs, terminated, truncated, info)
        obs = next_obs
        if terminated or truncated:
            stats.complete = True
            break
    stats.mean_speed = float(np.mean(speeds)) if speeds else 0.0
    return stats
