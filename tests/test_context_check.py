"""check-context: the split keeps episodes apart, the probe tells separable data apart and
identical data not, the observation without local data is the env's own, and the command
runs on the shipped tjunction pair."""

from __future__ import annotations

import json

import gymnasium
import numpy as np
import pytest
from gymnasium import spaces

from dle_sumo import cli, spec
from dle_sumo.experiments import context_check as cc
from dle_sumo.experiments.common.probe import LOGISTIC, MLP, fit, score, wilson
from dle_sumo.experiments.region_check import keep_lane


def _synthetic(episodes: int, rows: int, shift_at: np.ndarray, shift: float, seed: int = 0):
    """Two regions x one rule x ``episodes`` seeds of ``rows`` noisy observations each;
    region 1's columns ``shift_at`` moved by ``shift``."""
    rng = np.random.default_rng(seed)
    noisy = np.flatnonzero(~cc.LOCAL_COLUMNS)[:10]
    noisy = np.concatenate([noisy, np.flatnonzero(cc.LOCAL_COLUMNS)[:10]])
    chunks, labels, seeds = [], [], []
    for label in (0, 1):
        for k in range(episodes):
            x = np.zeros((rows, len(cc.LOCAL_COLUMNS)), dtype=np.float32)
            x[:, noisy] = rng.normal(size=(rows, len(noisy)))
            x[:, shift_at] += shift * label
            chunks.append(x)
            labels.append(label)
            seeds.append(100 + k)
    episode = np.repeat(np.arange(len(chunks)), rows)
    return cc.Recorded(np.concatenate(chunks), episode, labels, ["A"] * len(chunks), seeds)


def test_the_split_keeps_episodes_and_seeds_apart():
    data = _synthetic(episodes=5, rows=3, shift_at=np.array([], dtype=int), shift=0.0)
    test = cc.held_out(data.seeds, 100)
    assert test.any() and (~test).any()
    seeds = np.asarray(data.seeds)
    assert set(seeds[test]) == {101, 103} and set(seeds[~test]) == {100, 102, 104}
    rows = test[data.episode]  # what probe() splits the observations by
    for e in range(len(data.seeds)):
        assert len(set(rows[data.episode == e])) == 1  # an episode's rows on one side
    assert cc.held_out([7, 8], 7).tolist() == [False, True]  # --episodes 2: both sides


@pytest.mark.parametrize("config", [LOGISTIC, MLP], ids=["logistic", "mlp"])
def test_the_probe_tells_separable_data_apart_and_identical_data_not(config):
    rng = np.random.default_rng(1)
    n, d = 1600, 20
    y = np.tile([0, 1], n // 2)
    group = np.arange(n) // 10
    x = rng.normal(size=(n, d)).astype(np.float32)
    train, test = group % 2 == 0, group % 2 == 1
    same = fit(x[train], y[train], config)
    found = score(same.prob(x[test]), y[test], group[test])
    assert abs(found["accuracy"] - 0.5) < 0.06
    assert found["episodes"] == 80 and found["ci"][0] < 0.5 < found["ci"][1]
    x[:, 3] += 4.0 * y  # one column moved by 4 standard deviations
    apart = fit(x[train], y[train], config)
    found = score(apart.prob(x[test]), y[test], group[test])
    assert found["accuracy"] > 0.97


def test_local_data_alone_tells_the_regions_apart_only_with_it():
    local = np.flatnonzero(cc.LOCAL_COLUMNS)[:3]
    data = _synthetic(episodes=20, rows=20, shift_at=local, shift=3.0)
    found = cc.probe(data, 100, {"logistic": LOGISTIC})["logistic"]
    without, with_local = (found[v] for v in cc.VERSIONS)
    assert abs(without["accuracy"] - 0.5) < 0.1
    assert with_local["accuracy"] > 0.97 and with_local["episode_vote"] == 1.0
    assert with_local["episodes"] == 20 and with_local["observations"] == 400
    assert cc.probe(data, 100, {"logistic": LOGISTIC})["logistic"] == found  # deterministic
    plain = _synthetic(
        episodes=20, rows=20, shift_at=np.flatnonzero(~cc.LOCAL_COLUMNS)[:3], shift=3.0
    )
    assert (
        cc.probe(plain, 100, {"logistic": LOGISTIC})["logistic"][cc.VERSIONS[0]]["accuracy"] > 0.97
    )  # a difference outside the local channels is seen without local data


def test_flatten_is_the_flat_agents_float_part_and_withholding_zeroes_only_local_data():
    space = spec.observation_space()
    space.seed(3)
    obs = space.sample()
    floats = spaces.Dict({k: space[k] for k in cc.FLOAT_KEYS})
    expected = spaces.flatten(floats, {k: obs[k] for k in cc.FLOAT_KEYS})
    x = cc.flatten(obs)
    assert np.array_equal(x, expected.astype(np.float32))
    withheld = cc.withhold_local(x[None])[0]
    local = obs["nodes"].copy()
    local[:, spec.NODE_GEOMETRY :] = 0.0
    obs_without = {**obs, "nodes": local, "local_mask": np.zeros(1, dtype=np.float32)}
    assert np.array_equal(withheld, cc.flatten(obs_without))
    assert cc.LOCAL_COLUMNS.sum() == spec.N_NODES * (spec.NODE_FEATURES - spec.NODE_GEOMETRY) + 1


def test_wilson_interval():
    low, high = wilson(1.0, 20)
    assert high == pytest.approx(1.0) and low == pytest.approx(20 / (20 + 1.6448536**2), abs=1e-6)
    low, high = wilson(0.5, 100)
    assert low < 0.5 < high and high - 0.5 == pytest.approx(0.5 - low)


@pytest.mark.parametrize(
    "argv, says",
    [
        (["nope"], "unknown pair 'nope'"),
        (["tjunction_1"], "or give two regions"),
        (["tjunction_1", "tjunction_2", "merge_1"], "two regions apart, got 3"),
        (["tjunction_1", "tjunction_1"], "same region"),
        (["tjunction", "--rules", "A", "A"], "--rules"),
    ],
)
def test_bad_input_is_refused_in_one_line(argv, says, capsys):
    assert cli.main(["check-context", *argv, "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and says in err


def test_one_episode_is_refused(capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["check-context", "tjunction", "--episodes", "1"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--episodes" in err and ">= 2" in err


def _decisions(local_data: bool, steps: int = 12) -> np.ndarray:
    env = gymnasium.make("DLESumo-v0", region="tjunction_1")
    try:
        obs, info = env.reset(seed=5, options={"local_data": local_data})
        rows = []
        for _ in range(steps):
            rows.append(cc.flatten(obs))
            obs, _, terminated, truncated, info = env.step(keep_lane(obs, info))
            if terminated or truncated:
                break
        return np.stack(rows)
    finally:
        env.close()


def test_withholding_local_data_gives_the_envs_own_observation():
    """The derived version is what the env gives with local data off, to the bit."""
    with_local = _decisions(True)
    assert (with_local[:, cc.LOCAL_COLUMNS] != 0).any()  # the data is there to withhold
    assert np.array_equal(cc.withhold_local(with_local), _decisions(False))


def test_the_command_on_the_shipped_pair(tmp_path, capsys):
    out = tmp_path / "context.json"
    argv = ["check-context", "tjunction", "--episodes", "4", "--no-progress", "--out", str(out)]
    assert cli.main(argv) == 0
    found = json.loads(out.read_text())
    assert found["regions"] == ["tjunction_1", "tjunction_2"]
    assert found["episodes"] == {"train": 8, "held_out": 8}  # 2 regions x 2 rules x 2 seeds
    for model in ("logistic", "mlp"):
        for version in cc.VERSIONS:
            s = found["results"][model][version]
            assert 0.0 <= s["ci"][0] <= s["accuracy"] <= s["ci"][1] <= 1.0
            assert s["episodes"] == 8
    text = capsys.readouterr().out
    assert "| logistic | observation + local data |" in text and "held-out accuracy" in text
