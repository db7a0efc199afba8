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
            assert "ego_lost" not in info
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


def test_a_folder_with_a_loaded_id_but_another_path_is_refused(region_copy, tmp_path):
    import shutil

    from dle_sumo.errors import DLEError

    twin = tmp_path / "twin"
    shutil.copytree(region_copy, twin)  # the same id, another folder
    env = gym.make(ENV_ID, region=str(region_copy))
    try:
        env.reset(seed=0, options={"region": str(region_copy)})  # the loaded folder: fine
        with pytest.raises(DLEError, match="which this env loaded from another folder"):
            env.reset(seed=0, options={"region": str(twin)})
    finally:
        env.close()


def test_a_mapped_reward_needs_a_rising_range():
    from dle_sumo.env.reward import RewardConfig
    from dle_sumo.errors import DLEError

    with pytest.raises(DLEError, match=r"\[-1.1, -1.1\] to \[0, 1\]"):
        RewardConfig(speed=-1.1)  # w_v = w_c + w_p: the mapping would divide by zero
    RewardConfig(speed=-1.1, mode="raw")  # the raw sum has no range to map
