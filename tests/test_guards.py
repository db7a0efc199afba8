"""Guards at the edges: an episode's end, an ego SUMO takes away, one env per process,
logs a resume cannot corrupt, and what killed processes leave (temp files and folders,
study workers)."""

import contextlib
import functools
import gc
import json
import os
import re
import stat
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import gymnasium as gym
import libsumo
import numpy as np
import pytest
import torch
from fakes import FakeDLEEnv

from dle_sumo import spec
from dle_sumo.agents.config import AgentConfig
from dle_sumo.env import ENV_ID
from dle_sumo.env.config import EnvConfig
from dle_sumo.env.dle_env import DLESumoEnv
from dle_sumo.env.stall import StallConfig
from dle_sumo.errors import DLEError
from dle_sumo.experiments.train import TrainConfig, train
from dle_sumo.files.atomic import write_text_atomic
from dle_sumo.sim.session import EGO, STATE_DIR_PREFIX, SimConfig, SumoSession, reap_state_dirs

torch.set_num_threads(1)
REGIONS = ("fake_1", "fake_2")
ONE_STATE = EnvConfig(sim=SimConfig(warm_states=1))  # quick resets where traffic is moot
NO_STALL = EnvConfig(stall=StallConfig(decisions=0))  # an ego may stand for as long as it likes


def edit_manifest(folder: Path, old: str, new: str) -> None:
    path = folder / "region.toml"
    text = path.read_text()
    assert old in text
    path.write_text(text.replace(old, new))


@contextlib.contextmanager
def opened(folder: Path, config: EnvConfig | None = None):
    env = gym.make(ENV_ID, region=str(folder), config=config or EnvConfig())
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
        if result[4].get("ego_lost"):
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
    with opened(region_copy, NO_STALL) as env:  # the stall rule would end it first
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
        assert terminated and info["passed"] and "ego_lost" not in info


# -- one env per process ----------------------------------------------------------------
def test_a_second_env_is_refused_while_the_first_is_open(road_region):
    first = gym.make(ENV_ID, region=str(road_region), config=ONE_STATE)
    try:
        first.reset(seed=0)
        with pytest.raises(DLEError, match="one simulation per process") as err:
            gym.make(ENV_ID, region=str(road_region))
        assert "close() it first" in one_line(err) and "AsyncVectorEnv" in str(err.value)
    finally:
        first.close()
    first.close()  # twice is allowed (Gymnasium's close check)
    for call in (lambda: first.step(spec.IDLE), lambda: first.reset(seed=0)):
        with pytest.raises(DLEError, match="env is closed"):
            call()
    dropped = gym.make(ENV_ID, region=str(road_region), config=ONE_STATE)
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


# -- logs a resume cannot corrupt -------------------------------------------------------
def cut_run(tmp_path: Path) -> TrainConfig:
    """A fake-env run "killed" right after its checkpoint at step 200 of 400."""
    cfg = TrainConfig(
        agent="lm", regions=REGIONS, steps=400, out=str(tmp_path / "run"), seed=3,
        eval_every=150, eval_episodes=2, checkpoint_every=100, progress=False,
        agent_config=AgentConfig(learning_starts=100, buffer_size=1000, batch_size=16),
    )  # fmt: skip
    train(cfg, env=FakeDLEEnv(list(REGIONS)), stop_after_steps=200)
    return cfg


@pytest.mark.parametrize("damage", ["shortened", "nul", "missing"])
def test_resume_refuses_a_log_that_lost_lines(tmp_path, damage):
    cfg = cut_run(tmp_path)
    log = Path(cfg.out) / "metrics.jsonl"
    data = log.read_bytes()
    if damage == "shortened":  # its tail was never on disk
        log.write_bytes(data[: len(data) // 2])
    elif damage == "nul":  # as the old resume padded a short log
        log.write_bytes(data[:-20] + b"\0" * 20)
    else:
        log.unlink()
    before = log.read_bytes() if log.exists() else None
    with pytest.raises(DLEError, match=r"metrics.jsonl: .* cannot resume exactly; delete") as err:
        train(cfg, env=FakeDLEEnv(list(REGIONS)), resume=True)
    assert str(cfg.out) in one_line(err)
    assert (log.read_bytes() if log.exists() else None) == before  # untouched: no NULs


def test_resume_cuts_back_what_was_logged_after_the_checkpoint_and_clears_temps(tmp_path):
    cfg = cut_run(tmp_path)
    out = Path(cfg.out)
    with open(out / "metrics.jsonl", "ab") as f:
        f.write(b'{"step": 2')  # the killed run's last, cut line
    stale = [out / ".checkpoint.pt.dle-0a1b2c3d4e5f.tmp", out / ".model.pt.dle-9f8e7d6c5b4a.tmp"]
    mine = out / ".notes.0a1b2c3d.tmp"  # a user's file: not ours to delete
    for path in [*stale, mine]:
        path.write_bytes(b"half a file")
    train(cfg, env=FakeDLEEnv(list(REGIONS)), resume=True)
    rows = [json.loads(line) for line in (out / "metrics.jsonl").read_text().splitlines()]
    assert rows[-1]["step"] == 400 and not any(path.exists() for path in stale)
    assert mine.exists()


def test_logs_are_on_disk_before_each_checkpoint(tmp_path, monkeypatch):
    if not Path("/proc/self/fd").is_dir():
        pytest.skip("needs /proc to name fsynced files")
    events: list[tuple[str, str]] = []
    real_fsync, real_replace = os.fsync, os.replace

    def fsync(fd):
        events.append(("fsync", Path(os.readlink(f"/proc/self/fd/{fd}")).name))
        real_fsync(fd)

    def replace(src, dst):
        events.append(("replace", Path(dst).name))
        real_replace(src, dst)

    monkeypatch.setattr(os, "fsync", fsync)
    monkeypatch.setattr(os, "replace", replace)
    cut_run(tmp_path)
    synced: set[str] = set()
    checkpoints = 0
    for kind, name in events:
        if kind == "fsync":
            synced.add(name)
        elif name == "checkpoint.pt":
            assert {"metrics.jsonl", "evals.jsonl"} <= synced
            synced, checkpoints = set(), checkpoints + 1
    assert checkpoints == 2  # past steps 100 and 200


def test_atomic_text_writes_leave_no_temp_and_follow_the_umask(tmp_path):
    path = tmp_path / "results.json"
    write_text_atomic(path, '{"a": 1}')
    write_text_atomic(path, '{"a": 2}')
    assert json.loads(path.read_text()) == {"a": 2} and os.listdir(tmp_path) == ["results.json"]
    mask = os.umask(0)
    os.umask(mask)
    assert stat.S_IMODE(path.stat().st_mode) == 0o666 & ~mask


def test_a_study_clears_the_stale_temps_of_its_own_files_only(tmp_path):
    from dle_sumo.experiments.study.execute import clear_stale_temps
    from dle_sumo.experiments.study.plan import StudyConfig, jobs_of

    cfg = StudyConfig(pairs=("merge",), seeds=1, out=str(tmp_path))
    run = tmp_path / "merge" / "DLE" / "seed_0"
    run.mkdir(parents=True)
    stale = [
        tmp_path / ".results.json.dle-0a1b2c3d4e5f.tmp",
        tmp_path / "results.json.tmp",  # as older versions named them
        run / ".checkpoint.pt.dle-0123456789ab.tmp",
        run / "test.json.tmp",
    ]
    kept = [run / "checkpoint.pt", tmp_path / "notes.tmp", tmp_path / "merge" / "x" / "a.tmp"]
    kept += [tmp_path / ".results.json.0a1b2c3d.tmp"]  # not our name: a user's file
    for path in stale + kept:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(b"x")
    clear_stale_temps(tmp_path, jobs_of(cfg))
    assert not any(path.exists() for path in stale) and all(path.exists() for path in kept)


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


@pytest.mark.skipif(not hasattr(os, "fork"), reason="needs os.fork")
def test_a_forked_child_starts_free_and_leaves_its_parents_folder(tmp_path, monkeypatch):
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    session = SumoSession()
    try:
        pid = os.fork()
        if pid == 0:  # the child: a process (and libsumo) of its own
            code = 1
            try:
                session.close()
                SumoSession().close()
                code = 0 if session._state_dir.is_dir() else 2
            finally:
                os._exit(code)
        assert os.waitstatus_to_exitcode(os.waitpid(pid, 0)[1]) == 0
        assert session._state_dir.is_dir()  # the child's close() left it alone
        with pytest.raises(DLEError, match="one simulation per process"):
            SumoSession()  # this process's session is still open
    finally:
        session.close()


POOL = """
import os, time
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from dle_sumo.experiments.study.executors import exit_with_parent

pool = ProcessPoolExecutor(
    1, mp_context=get_context("spawn"), initializer=exit_with_parent,
    initargs=(os.getpid(), 0.2),
)
print(pool.submit(os.getpid).result(), flush=True)
time.sleep(600)
"""


def running(pid: int) -> bool:
    """Alive and not a zombie waiting for its (new) parent to reap it."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rpartition(")")[2].split()
    except FileNotFoundError:
        return False
    except OSError:  # no /proc
        with contextlib.suppress(ProcessLookupError):
            os.kill(pid, 0)
            return True
        return False
    return fields[0] not in ("Z", "X")


def test_a_study_worker_exits_when_its_parent_is_killed(tmp_path):
    with open(tmp_path / "stderr", "w") as errors:  # the killed pool's complaints
        parent = subprocess.Popen(
            [sys.executable, "-c", POOL], stdout=subprocess.PIPE, stderr=errors, text=True
        )
    worker = 0
    try:
        line = parent.stdout.readline()
        assert line.strip().isdigit(), (tmp_path / "stderr").read_text()
        worker = int(line)
        assert running(worker)
        parent.kill()  # SIGKILL: no shutdown of the pool
        parent.wait()
        deadline = time.monotonic() + 10
        while running(worker) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert not running(worker)
    finally:
        parent.kill()
        parent.stdout.close()
        if worker and running(worker):
            os.kill(worker, 9)  # the test's own worker, left by a failure
