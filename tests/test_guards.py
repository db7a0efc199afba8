"""Guards at the edges: an episode's end, an ego SUMO takes away, one env per process,
and the temp folders killed processes leave."""

import contextlib
import functools
import gc
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

import gymnasium as gym
import libsumo
import numpy as np
import pytest

import dle_sumo
from dle_sumo.env import spec
from dle_sumo.env.config import EnvConfig
from dle_sumo.env.dle_env import DLESumoEnv
from dle_sumo.errors import DLEError
from dle_sumo.sim.session import EGO, STATE_DIR_PREFIX, SimConfig, SumoSession, reap_state_dirs

ONE_STATE = EnvConfig(sim=SimConfig(warm_states=1))  # quick resets where traffic is moot


def edit_manifest(folder: Path, old: str, new: str) -> None:
    path = folder / "region.toml"
    text = path.read_text()
    assert old in text
    path.write_text(text.replace(old, new))


@contextlib.contextmanager
def opened(folder: Path, config: EnvConfig | None = None):
    env = gym.make(dle_sumo.ENV_ID, region=str(folder), config=config or EnvConfig())
    try:
        yield env
    finally:
        env.close()


def one_line(err) -> str:
    message = str(err.value)
    assert "\n" not in message
    return message


# -- the episode's end ------------------------------------------------------------------
def test_step_after_the_episode_ended_is_refused_until_reset(blocked_region):
    with opened(blocked_region) as env:
        env.reset(seed=0)
        terminated = truncated = False
        while not (terminated or truncated):
            _, _, terminated, truncated, info = env.step(spec.FASTER)
        assert terminated and info["crashed"]
        with pytest.raises(DLEError, match=r"after the episode ended .* call reset\(\)") as err:
            env.step(spec.IDLE)
        one_line(err)
        env.reset(seed=1)
        assert len(env.step(spec.IDLE)) == 5  # a new episode steps again


def stop_until_lost(env, seeds: int = 4):
    """The ego told to stop, episode after episode, until SUMO takes it away."""
    for seed in range(seeds):
        env.reset(seed=seed)
        for _ in range(40):
            result = env.step(spec.SLOWER)
            if result[2] or result[3]:
                break
        if result[4]["ego_lost"]:
            return result
    pytest.fail("SUMO took the ego away in none of the episodes")


@pytest.mark.parametrize(
    ("options", "lost"),
    [
        ('"--time-to-teleport", "3"', "teleported"),  # SUMO jumps it hundreds of metres
        ('"--time-to-teleport", "3", "--time-to-teleport.remove", "true"', "removed"),
    ],
)
def test_an_ego_sumo_takes_away_truncates_the_episode_with_a_flag(region_copy, options, lost):
    edit_manifest(region_copy, "warmup = 20.0", f"warmup = 20.0\nsumo_options = [{options}]")
    with opened(region_copy) as env:
        obs, _, terminated, truncated, info = stop_until_lost(env)
        assert info["ego_lost"] == lost and truncated and not terminated
        assert not info["passed"] and not info["crashed"]  # a removal is no arrival
        assert env.observation_space.contains(obs)
        assert info["ego_route_pos"] < 100  # where it stood, not where SUMO put it
        with pytest.raises(DLEError, match="after the episode ended"):
            env.step(spec.IDLE)
        env.reset(seed=0)  # the env goes on


def test_an_ego_removed_between_steps_truncates_the_episode(road_region):
    with opened(road_region, ONE_STATE) as env:
        obs, _ = env.reset(seed=0)
        libsumo.vehicle.remove(EGO)
        again, _, terminated, truncated, info = env.step(spec.FASTER)
        assert info["ego_lost"] == "removed" and truncated and not terminated
        assert all(np.array_equal(obs[k], again[k]) for k in obs)  # the last one seen


def test_an_ego_at_its_route_end_still_arrives(region_copy):
    routes = region_copy / "routes.rou.xml"
    routes.write_text(re.sub(r"<flow .*?/>", "", routes.read_text(), flags=re.S))  # no traffic
    edit_manifest(region_copy, "horizon = 40", "horizon = 150")
    with opened(region_copy, ONE_STATE) as env:
        env.reset(seed=0)
        terminated = truncated = False
        while not (terminated or truncated):
            _, _, terminated, truncated, info = env.step(spec.FASTER)
        assert terminated and info["passed"] and info["ego_lost"] is None


# -- one env per process ----------------------------------------------------------------
def test_a_second_env_is_refused_while_the_first_is_open(road_region):
    first = gym.make(dle_sumo.ENV_ID, region=str(road_region), config=ONE_STATE)
    try:
        first.reset(seed=0)
        with pytest.raises(DLEError, match="one simulation per process") as err:
            gym.make(dle_sumo.ENV_ID, region=str(road_region))
        assert "close() it first" in one_line(err) and "AsyncVectorEnv" in str(err.value)
    finally:
        first.close()
    first.close()  # twice is allowed (Gymnasium's close check)
    with pytest.raises(DLEError, match="closed"):
        first.reset(seed=0)
    dropped = gym.make(dle_sumo.ENV_ID, region=str(road_region), config=ONE_STATE)
    dropped.reset(seed=0)
    del dropped  # collected unclosed: frees the process's slot too
    gc.collect()
    with opened(road_region, ONE_STATE) as env:
        env.reset(seed=0)
        env.step(spec.IDLE)


def test_several_envs_run_in_subprocess_vector_envs(road_region):
    """What the refusal's message advises."""
    make = functools.partial(DLESumoEnv, str(road_region), config=ONE_STATE)
    envs = gym.vector.AsyncVectorEnv([make, make], context="spawn")
    try:
        obs, infos = envs.reset(seed=[0, 1])
        assert obs["vehicles"].shape[0] == 2 and list(infos["region"]) == ["test_road"] * 2
        envs.step(np.array([spec.IDLE, spec.FASTER]))
    finally:
        envs.close()


# -- what killed processes leave --------------------------------------------------------
SESSION = """
import os, signal, sys
from dle_sumo.sim.session import SumoSession
session = SumoSession()
print(os.getpid(), session._state_dir, flush=True)
if sys.argv[1] == "kill":
    os.kill(os.getpid(), signal.SIGKILL)
"""


def session_dir(tmp_path: Path, how: str) -> tuple[int, Path]:
    """The warm-state folder of a process that exits (or is killed) without close()."""
    done = subprocess.run(
        [sys.executable, "-c", SESSION, how], capture_output=True, text=True,
        env={**os.environ, "TMPDIR": str(tmp_path)},
    )  # fmt: skip
    pid, folder = done.stdout.split()
    return int(pid), Path(folder)


def test_warm_state_folders_go_at_exit_and_dead_ones_are_reaped(tmp_path, monkeypatch):
    pid, folder = session_dir(tmp_path, "exit")
    assert folder.parent == tmp_path and folder.name.startswith(f"{STATE_DIR_PREFIX}{pid}_")
    assert not folder.exists()  # removed at exit, without close()
    pid, killed = session_dir(tmp_path, "kill")
    assert killed.is_dir()  # a kill runs no cleanup ...
    mine = tmp_path / f"{STATE_DIR_PREFIX}{os.getpid()}_live"  # a live process's
    foreign = tmp_path / "dle_sumo_states_4_oldname"  # not named after a process
    for path in (mine, foreign):
        path.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    session = SumoSession()  # ... the next session reaps it
    assert not killed.exists() and mine.is_dir() and foreign.is_dir()
    assert session._state_dir.is_dir()
    session.close()
    assert not session._state_dir.exists() and reap_state_dirs(tmp_path) == []
