"""Gymnasium's vector envs drive the env through crashes, arrivals and truncations.

They stack each ``info`` key's values across envs by the type they first saw, so a key
whose type changes (None on one step, a dict on the next) broke ``AsyncVectorEnv`` at
the first crash. Every key now keeps one type; ``crash`` and ``ego_lost`` are present
only on the step they happen, with Gymnasium's ``_key`` masks saying where.
"""

from __future__ import annotations

import re
import shutil
from functools import partial

import gymnasium as gym
import numpy as np
import pytest

from dle_sumo import spec
from dle_sumo.env import ENV_ID, crashes
from dle_sumo.env.config import EnvConfig, SimConfig
from dle_sumo.env.stall import StallConfig

ONE_STATE = EnvConfig(sim=SimConfig(warm_states=1))
# an ego that only slows down reaches the horizon (the stall rule would end it first)
ONE_STATE_NO_STALL = EnvConfig(sim=SimConfig(warm_states=1), stall=StallConfig(decisions=0))


def make(region: str, config: EnvConfig | None = None) -> gym.Env:
    return gym.make(ENV_ID, region=region, config=config or EnvConfig())


def drive(vec, actions, steps: int) -> dict[str, int]:
    """Steps ``vec`` (autoresetting), counting crashes, arrivals and truncations, and
    checks each step's crash records against its terminations."""
    ends = {"crash": 0, "passed": 0, "truncated": 0}
    for _ in range(steps):
        _, _, terminated, truncated, infos = vec.step(actions())
        crashed = infos.get("_crash", np.zeros(vec.num_envs, dtype=bool))
        assert np.array_equal(crashed, infos["crashed"] & infos["_crashed"])
        assert all(terminated[crashed])
        for i in np.flatnonzero(crashed):
            assert infos["crash"]["kind"][i] in crashes.KINDS
        ends["crash"] += int(crashed.sum())
        ends["passed"] += int((infos["passed"] & infos["_passed"]).sum())
        ends["truncated"] += int(truncated.sum())
    return ends


def test_an_async_vector_env_runs_random_actions_through_crashes():
    fns = [partial(make, "merge_1"), partial(make, "tjunction_1")]
    vec = gym.vector.AsyncVectorEnv(fns)
    try:
        vec.reset(seed=0)
        vec.action_space.seed(0)
        ends = drive(vec, vec.action_space.sample, 100)
    finally:
        vec.close()
    assert ends["crash"] >= 2, ends  # random lane changes crash within ~40 decisions


@pytest.mark.parametrize("ending", ["crash", "passed", "truncated"])
def test_a_sync_vector_env_of_one_env_ends_each_way(ending, road_region, blocked_region, tmp_path):
    if ending == "passed":  # no traffic and time enough: the ego reaches its route's end
        region = tmp_path / "empty"
        shutil.copytree(road_region, region)
        routes = region / "routes.rou.xml"
        routes.write_text(re.sub(r"<flow .*?/>", "", routes.read_text(), flags=re.S))
        manifest = region / "region.toml"
        manifest.write_text(manifest.read_text().replace("horizon = 40", "horizon = 150"))
    else:
        region = blocked_region if ending == "crash" else road_region
    action = spec.SLOWER if ending == "truncated" else spec.FASTER
    config = ONE_STATE_NO_STALL if ending == "truncated" else ONE_STATE
    vec = gym.vector.SyncVectorEnv([partial(make, str(region), config)])
    try:
        vec.reset(seed=0)
        ends = drive(vec, lambda: np.array([action]), 200)  # several episodes, autoreset
    finally:
        vec.close()
    assert ends[ending] >= 2 and sum(ends.values()) == ends[ending], ends
