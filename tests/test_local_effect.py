"""``dle-sumo local-effect``: a DLE policy's Q-values at the same traffic states with its
region's local data, another region's and none (issue 24 item 5)."""

from __future__ import annotations

import numpy as np
import pytest

from dle_sumo import spec
from dle_sumo.cli import main
from dle_sumo.errors import DLEError
from dle_sumo.experiments.local_effect import Trace, action_shares, probe, same_states
from dle_sumo.experiments.train import TrainConfig, train
from dle_sumo.local.schema import STAT_NAMES

PAIR = ["tjunction_hidden_1", "tjunction_hidden_2"]


def _run(tmp_path, agent: str):
    cfg = TrainConfig(
        agent=agent, regions=tuple(PAIR), steps=120, out=str(tmp_path / agent), seed=0,
        eval_every=1000, eval_episodes=1, progress=False,
    )  # fmt: skip
    train(cfg)
    return tmp_path / agent


def _same_states_and_moved(result: dict, name: str, other: str) -> dict:
    """The region's probe: the next region's as donor, both replays on the first run's
    states, and the Q-values moved by each (by little but not by nothing: an untrained
    network reads whatever it is given)."""
    found = result["regions"][name]
    assert found["local_data_from"] == other
    for replay in ("other", "none"):
        s = found[replay]
        assert s["diverged_episodes"] == 0 and s["decisions"] > 0
        assert s["mean_q_change"] > 0
        assert 0 <= s["greedy_changed"] <= 1
    return found


def test_replays_pass_the_same_states_and_the_data_moves_the_q_values(tmp_path):
    result = probe(_run(tmp_path, "dle"), PAIR, episodes=1)
    for name, other in zip(PAIR, reversed(PAIR), strict=True):
        # the encoder reads the lane nodes' statistics: withholding or swapping them
        # changes the Q-values
        found = _same_states_and_moved(result, name, other)
        assert found["mean_action_gap"] >= 0
        seen = found["other"]["seen_stat_change"]
        assert set(seen) == set(STAT_NAMES) and max(seen.values()) > 0  # the pair's data differ


def test_a_policy_without_local_data_is_refused_by_the_api_and_the_command(tmp_path, capsys):
    with pytest.raises(DLEError, match="reads no local data and no region one-hot"):
        probe(_run(tmp_path, "lm"), PAIR, episodes=1)
    assert main(["local-effect", str(tmp_path / "lm"), "--regions", PAIR[0]]) == 2
    assert "reads no local data" in capsys.readouterr().err


def test_a_replay_is_cut_where_its_vehicles_first_differ():
    def trace(*rows):
        return Trace(obs=[{"vehicles": np.full((2, 3), v, dtype=np.float32)} for v in rows])

    assert same_states(trace(0, 1, 2, 3), trace(0, 1, 2, 3)) == 4
    assert same_states(trace(0, 1, 2, 3), trace(0, 1, 9, 3)) == 2
    assert same_states(trace(0, 1, 2, 3), trace(0, 1)) == 2  # the replay ended first


def test_an_oracle_is_probed_on_its_one_hot_at_the_same_states(tmp_path):
    result = probe(_run(tmp_path, "oracle"), PAIR, episodes=1)
    assert result["swapped"] == "region one-hot"
    for name, other in zip(PAIR, reversed(PAIR), strict=True):
        # the one-hot enters the head: telling another region (or none) moves the Q-values
        _same_states_and_moved(result, name, other)


def test_an_oracle_is_refused_a_region_it_did_not_train_on(tmp_path):
    with pytest.raises(DLEError, match="did not train on tjunction_1"):
        probe(_run(tmp_path, "oracle"), [PAIR[0], "tjunction_1"], episodes=1)


def test_action_shares_say_which_way_the_greedy_actions_go():
    q = np.zeros((4, len(spec.ACTIONS)))
    q[:3, spec.ACTIONS.index("faster")] = 1.0  # three of four decisions: faster
    shares = action_shares(q)
    assert shares["faster"] == 0.75 and shares["lane_left"] == 0.25  # ties: the first
    assert action_shares(q[:0]) is None
