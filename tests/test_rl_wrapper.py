"""The observation in the shapes RL libraries take (dle_sumo.env.wrappers): SB3's checker
finds nothing to warn about, the integer keys stay integers, and the bytes the docs
state are the bytes SB3's replay buffer takes."""

from __future__ import annotations

import subprocess
import sys
import warnings
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces

from dle_sumo import spec
from dle_sumo.env import ENV_ID
from dle_sumo.env.config import EnvConfig
from dle_sumo.env.wrappers import FEATURES, INDICES, IndexedFeatures, flat, observation_bytes
from dle_sumo.sim.session import SimConfig

sb3 = pytest.importorskip("stable_baselines3")
from stable_baselines3.common.buffers import DictReplayBuffer  # noqa: E402
from stable_baselines3.common.env_checker import check_env  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
ONE_STATE = EnvConfig(sim=SimConfig(warm_states=1))
EIGHT_GB = 8e9
DOCS_BUFFER = 500_000  # docs/rl_libraries.md and examples/sb3_dqn.py: fits 8 GB


class Layout(gym.Env):
    """Only the env's spaces: the buffer's sizes need no simulation."""

    observation_space = spec.observation_space()
    action_space = spaces.Discrete(len(spec.ACTIONS))


def sb3_warnings(env) -> list[warnings.WarningMessage]:
    """What SB3's env checker warns about ``env`` (closed afterwards)."""
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            check_env(env)
    finally:
        env.close()
    return caught


@pytest.mark.parametrize("wrap", [IndexedFeatures, flat], ids=["dict", "flat"])
def test_sb3s_checker_finds_nothing_to_warn_about(road_region, wrap):
    caught = sb3_warnings(wrap(gym.make(ENV_ID, region=str(road_region), config=ONE_STATE)))
    assert [str(w.message) for w in caught] == []


def test_the_raw_observation_is_what_sb3_warns_about(road_region):
    caught = sb3_warnings(gym.make(ENV_ID, region=str(road_region), config=ONE_STATE))
    unconventional = sorted(
        key
        for key in spec.observation_space().spaces
        if any(f"observation {key} has an unconventional" in str(w.message) for w in caught)
    )
    assert unconventional == ["edges", "nodes", "vehicle_node_mask", "vehicle_nodes", "vehicles"]


def test_the_indices_stay_integers_and_the_features_are_the_float_keys(road_region):
    raw = gym.make(ENV_ID, region=str(road_region), config=ONE_STATE)
    env = IndexedFeatures(raw)
    try:
        obs, _ = raw.reset(seed=3)
        wrapped = env.observation(obs)
    finally:
        env.close()
    assert wrapped[INDICES].dtype.kind == "i"
    edges = obs["edges"].size
    assert np.array_equal(wrapped[INDICES][:edges], obs["edges"].ravel())  # sorted keys
    assert np.array_equal(wrapped[INDICES][edges:], obs["vehicle_nodes"].ravel())
    assert obs["edge_mask"].sum() > 0 and wrapped[INDICES].max() > 0  # a real window
    floats = [k for k in sorted(obs) if k not in spec.INDEX_KEYS]
    assert np.array_equal(wrapped[FEATURES], np.concatenate([obs[k].ravel() for k in floats]))
    assert env.observation_space.contains(wrapped)
    one_hot = flat(Layout()).observation(wrapped)
    assert one_hot.dtype == np.float32 and one_hot.shape == (wrapped[FEATURES].size + 64 * 272,)
    assert one_hot[wrapped[FEATURES].size :].sum() == wrapped[INDICES].size  # one 1 each


def test_the_stated_bytes_are_sb3s_and_its_buffer_fits_8_gb():
    raw, wrapped = Layout().observation_space, IndexedFeatures(Layout()).observation_space
    assert observation_bytes(raw) == 8_356 and observation_bytes(wrapped) == 7_268
    buffer = DictReplayBuffer(100, wrapped, Layout.action_space, device="cpu")
    held = [*buffer.observations.values(), *buffer.next_observations.values()]
    held += [buffer.actions, buffer.rewards, buffer.dones, buffer.timeouts]
    per_transition = sum(a.nbytes for a in held) / buffer.buffer_size
    assert per_transition == 2 * 7_268 + 20 == 14_556  # obs and next_obs, then the rest
    assert DOCS_BUFFER * per_transition < EIGHT_GB < 1_000_000 * per_transition
    assert observation_bytes(flat(Layout()).observation_space) == 75_812


@pytest.mark.slow
def test_the_sb3_example_trains_and_its_model_acts(tmp_path):
    out = tmp_path / "dqn.zip"
    command = [sys.executable, str(ROOT / "examples" / "sb3_dqn.py"), "--steps", "1000"]
    done = subprocess.run(
        [*command, "--out", str(out)], capture_output=True, text=True, timeout=600
    )
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.strip().endswith(f"saved {out} (1000 steps on merge_1)")
    model = sb3.DQN.load(out)
    obs = IndexedFeatures(Layout()).observation_space.sample()
    action, _ = model.predict(obs, deterministic=True)
    assert int(action) in range(len(spec.ACTIONS))
    assert model.num_timesteps == 1000
