"""Envs of their own settings or regions: reward mode, collisions, several regions.

Each test closes its env before the next one makes another (libsumo holds one simulation
per process, so a second open env is refused).
"""

import gymnasium as gym
import pytest

from dle_sumo import spec
from dle_sumo.env import ENV_ID


def test_raw_reward_mode_returns_the_weighted_sum(road_region):
    from dle_sumo.env.config import EnvConfig
    from dle_sumo.env.reward import RewardConfig, weighted

    raw_env = gym.make(
        ENV_ID, region=str(road_region), config=EnvConfig(reward=RewardConfig(mode="raw"))
    )
    try:
        raw_env.reset(seed=1)
        for _ in range(5):
            _, reward, terminated, truncated, info = raw_env.step(spec.FASTER)
            assert reward == pytest.approx(weighted(info["rewards"], RewardConfig()))
            if terminated or truncated:
                break
    finally:
        raw_env.close()


def test_driving_into_a_stopped_leader_collides_and_terminates(blocked_region):
    env = gym.make(ENV_ID, region=str(blocked_region))
    try:
        for seed in range(3):
            env.reset(seed=seed)
            for _ in range(60):
                _, reward, terminated, truncated, info = env.step(spec.FASTER)
                if terminated or truncated:
                    break
            assert terminated and info["crashed"] and not truncated
            assert info["rewards"]["collision"] == 1.0 and reward < 0.231  # (w_v - w_p) / 1.3
            assert info["ego_lost"] is None
    finally:
        env.close()


def test_several_regions_in_one_env(road_region, blocked_region):
    env = gym.make(ENV_ID, region=[str(road_region), str(blocked_region)])
    try:
        seen = {env.reset(seed=s)[1]["region"] for s in range(8)}
        assert seen == {"test_road", "blocked"}
        assert env.reset(seed=0, options={"region": "blocked"})[1]["region"] == "blocked"
    finally:
        env.close()
