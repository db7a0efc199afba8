"""The Gymnasium env over libsumo: API, spaces, determinism, reward terms.

One env serves the module (libsumo holds one simulation per process, so a second env
is refused while it is open); envs of other settings or regions are in test_env_own.py.
"""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from gymnasium.utils.passive_env_checker import env_render_passive_checker

from dle_sumo import spec
from dle_sumo.env import ENV_ID
from dle_sumo.env.config import EnvConfig
from dle_sumo.env.dle_env import nearest_others
from dle_sumo.env.reward import TERMS
from dle_sumo.env.stall import StallConfig


@pytest.fixture(scope="module")
def env(road_region):
    # an ego told "slower" must reach the horizon here: the stall rule, which would end
    # such an episode first, has its own tests (test_stall.py)
    config = EnvConfig(stall=StallConfig(decisions=0))
    env = gym.make(ENV_ID, region=str(road_region), render_mode="rgb_array", config=config)
    yield env
    env.close()


def rollout(env, seed, actions):
    obs, info = env.reset(seed=seed)
    frames, rewards = [obs], []
    for a in actions:
        obs, r, terminated, truncated, info = env.step(a)
        frames.append(obs)
        rewards.append(r)
        if terminated or truncated:
            break
    return frames, rewards, info


def test_check_env(env):
    # the render and close checks make second envs of the spec: refused while this one is
    # open, so the render check runs on this env and the close check in test_guards.py
    check_env(env.unwrapped, skip_render_check=True, skip_close_check=True)
    env_render_passive_checker(env.unwrapped)


def test_made_by_name_and_registered():
    assert ENV_ID in gym.registry


def test_same_seed_same_trajectory_to_the_bit(env):
    actions = np.random.default_rng(0).integers(0, 5, size=40).tolist()
    a = rollout(env, 7, actions)
    b = rollout(env, 7, actions)
    c = rollout(env, 8, actions)
    assert a[1] == b[1]
    for x, y in zip(a[0], b[0], strict=True):
        for key in x:
            assert np.array_equal(x[key], y[key]), key
    assert a[1] != c[1] or not all(
        np.array_equal(x["vehicles"], y["vehicles"]) for x, y in zip(a[0], c[0], strict=False)
    )


def test_observations_stay_in_space_and_info_names_reward_terms(env):
    obs, info = env.reset(seed=1)
    assert info["region"] == "test_road" and info["global_position"] == (0.0, 0.0)
    cfg = env.unwrapped.config.reward
    for _ in range(40):
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        assert env.observation_space.contains(obs)
        terms = info["rewards"]
        assert set(terms) == set(TERMS)
        raw = sum(getattr(cfg, name) * value for name, value in terms.items())  # weight fields
        # the paper's mapping: lmap(raw, [w_c + w_p, w_v], [0, 1])
        low, high = cfg.collision + cfg.politeness, cfg.speed
        assert cfg.mode == "mapped" and reward == pytest.approx((raw - low) / (high - low))
        assert 0.0 <= terms["speed"] <= 1.0
        if terminated or truncated:
            break


def test_actions_change_speed_and_lane(env):
    env.reset(seed=3)  # an episode whose lane change collides with no one
    speeds = []
    for _ in range(4):
        _, _, _, _, info = env.step(spec.FASTER)
        speeds.append(info["target_speed"])
    assert speeds == sorted(speeds) and speeds[-1] > speeds[0]
    start_lane = info["ego_lane"]
    action = spec.LANE_LEFT if start_lane == 0 else spec.LANE_RIGHT
    _, _, _, _, info = env.step(action)
    assert info["lane_changed"] and info["rewards"]["lane_change"] == 1.0
    assert info["ego_lane"] == 1 - start_lane
    _, _, _, _, info = env.step(action)  # no lane beyond: a no-op, no lane-change term
    assert not info["lane_changed"] and info["ego_lane"] == 1 - start_lane


def test_the_others_are_the_nearest_vehicles_nearest_first(env):
    env.reset(seed=2)
    for _ in range(8):
        obs, _, terminated, truncated, _ = env.step(spec.IDLE)
        assert not (terminated or truncated)
    inner = env.unwrapped
    vehicle = inner.sumo.vehicle
    ego = np.array(vehicle.getPosition("ego"))
    squared = sorted(
        float(np.sum((np.array(vehicle.getPosition(v)) - ego) ** 2))
        for v in vehicle.getIDList()
        if v != "ego"
    )
    assert len(squared) > spec.N_VEHICLES - 1  # there is a choice to make
    nearest = nearest_others(vehicle, tuple(ego))
    chosen = [float(np.sum((np.array(xy) - ego) ** 2)) for _, xy in nearest]
    assert chosen == squared[: spec.N_VEHICLES - 1]
    assert obs["vehicle_mask"].sum() == spec.N_VEHICLES


def test_episode_truncates_at_the_horizon(env):
    env.reset(seed=3)
    horizon = env.unwrapped.regions[0].horizon
    steps = 0
    truncated = False
    while not truncated and steps <= horizon:
        _, _, terminated, truncated, info = env.step(spec.SLOWER)  # slow: never reaches the end
        steps += 1
        assert not terminated
    assert steps == horizon and truncated


def test_render_draws_a_frame(env):
    env.reset(seed=4)
    frame = env.render()
    assert frame.ndim == 3 and frame.shape[2] == 3 and frame.dtype == np.uint8
    assert frame.std() > 0  # not a blank image


ROLLOUT = """
import sys, numpy as np, gymnasium as gym
from dle_sumo.env import ENV_ID
env = gym.make(ENV_ID, region=sys.argv[1])
env.reset(seed=11)
rng = np.random.default_rng(5)
for _ in range(40):
    obs, r, term, trunc, info = env.step(int(rng.integers(5)))
    print(repr(r), obs["vehicles"].tobytes().hex()[:64])
    if term or trunc:
        break
"""


def test_same_seed_same_episode_across_processes(road_region):
    """Bit-equal across processes too (hash seeds differ: no set or dict order leaks in)."""
    import os
    import subprocess
    import sys

    outputs = []
    for hash_seed in ("1", "2"):
        done = subprocess.run(
            [sys.executable, "-c", ROLLOUT, str(road_region)], capture_output=True, text=True,
            env={**os.environ, "PYTHONHASHSEED": hash_seed}, check=True,
        )  # fmt: skip
        outputs.append(done.stdout)
    assert outputs[0] == outputs[1] and len(outputs[0].splitlines()) > 5


def test_the_action_mask_opens_exactly_the_actions_that_change_anything(env):
    """info["action_mask"]: a masked lane change is a no-op, an open one changes lanes;
    faster is masked at the top speed level only, slower at the lowest, idle never."""
    _, info = env.reset(seed=3)
    seen = set()
    for action in [spec.FASTER] * 4 + [spec.LANE_LEFT] * 2 + [spec.SLOWER] * 8:
        mask = info["action_mask"]
        assert mask.dtype == bool and mask.shape == (len(spec.ACTIONS),) and mask[spec.IDLE]
        level_before = info["target_speed"]
        _, _, terminated, truncated, info = env.step(action)
        if action in (spec.LANE_LEFT, spec.LANE_RIGHT):
            assert info["lane_changed"] == bool(mask[action])
        else:  # a closed speed action keeps the level, an open one moves it
            assert (info["target_speed"] != level_before) == bool(mask[action])
        seen.add((action, bool(mask[action])))
        if terminated or truncated:
            break
    # the sequence met both states of every action it took
    assert {(a, m) for a in (spec.FASTER, spec.LANE_LEFT, spec.SLOWER) for m in (0, 1)} <= seen
