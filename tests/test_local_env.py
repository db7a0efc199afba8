"""The env attaches a region's local statistics to the lane nodes it observes, or zeros."""

from __future__ import annotations

import numpy as np
import pytest
from test_local_support import build_region

from dle_sumo import spec
from dle_sumo.env.dle_env import DLESumoEnv, EnvConfig
from dle_sumo.local.collect import collect_sumo
from dle_sumo.local.container import save_container
from dle_sumo.regions import load_region
from dle_sumo.sim.session import SimConfig

STATS = slice(spec.NODE_GEOMETRY, spec.NODE_FEATURES - 1)


@pytest.fixture(scope="module")
def env(tmp_path_factory):
    region = load_region(build_region(tmp_path_factory.mktemp("env") / "junction"))
    container, _ = collect_sumo(region, runs=1, seconds=120, seed=2, progress=False)
    save_container(container, region.local_data_file)
    env = DLESumoEnv(str(region.folder), config=EnvConfig(sim=SimConfig(warm_states=1)))
    yield env
    env.close()


def _check(env, obs, local: bool):
    assert env.observation_space.contains(obs)
    nodes, mask = obs["nodes"], obs["node_mask"] == 1
    assert obs["local_mask"][0] == float(local)
    stats, valid = nodes[mask][:, STATS], nodes[mask][:, -1]
    if local:
        assert valid.sum() > 0
        assert (np.abs(stats[valid == 1]).sum(axis=1) > 0).all()
        assert (stats[valid == 0] == 0).all()
        assert (np.abs(stats) <= 1.0).all()
    else:
        assert (stats == 0).all() and (valid == 0).all()
    return nodes[mask][:, : spec.NODE_GEOMETRY]


def test_local_data_flag_per_episode(env):
    obs_off, _ = env.reset(seed=7)
    geometry_off = _check(env, obs_off, local=False)
    obs_on, info = env.reset(seed=7, options={"local_data": True})
    geometry_on = _check(env, obs_on, local=True)
    assert info.get("local_data", True)
    np.testing.assert_array_equal(geometry_on, geometry_off)  # same layout and geometry
    obs, *_ = env.step(spec.IDLE)
    _check(env, obs, local=True)
    obs_off, _ = env.reset(seed=8, options={"local_data": False})
    _check(env, obs_off, local=False)


def test_local_data_flag_per_env(env):
    env.local_data = True
    try:
        obs, _ = env.reset(seed=9)
        _check(env, obs, local=True)
    finally:
        env.local_data = False
