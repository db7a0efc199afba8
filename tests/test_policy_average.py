"""The averaged policy (``--average-horizon``): an EMA of the trained weights that is
evaluated and saved, while training itself is the plain run's."""

import dataclasses
import json

import pytest
import torch
from fakes import FakeDLEEnv
from test_train import REGIONS, assert_same_weights, config, weights

from dle_sumo.agents import checkpoint as ckpt
from dle_sumo.agents.averaging import PolicyAverage
from dle_sumo.errors import DLEError
from dle_sumo.experiments.train import train


class OneLayer:
    """An agent as PolicyAverage sees it: a policy module."""

    def __init__(self):
        self.policy = torch.nn.Linear(2, 1, bias=False)

    def set(self, value: float) -> None:
        with torch.no_grad():
            self.policy.weight.fill_(value)


def test_the_average_is_an_ema_put_in_place_only_while_in_use():
    agent = OneLayer()
    average = PolicyAverage(agent, horizon=4)  # decay 0.75
    expected = None
    for value in (1.0, 2.0, 6.0):
        agent.set(value)
        average.update()
        expected = value if expected is None else 0.75 * expected + 0.25 * value
    assert torch.allclose(average.weights()["weight"], torch.full((1, 2), expected))
    with average.in_use():
        assert torch.allclose(agent.policy.weight, torch.full((1, 2), expected))
    assert torch.equal(agent.policy.weight, torch.full((1, 2), 6.0))  # the trained ones
    with pytest.raises(RuntimeError), average.in_use():
        raise RuntimeError("an evaluation fails")
    assert torch.equal(agent.policy.weight, torch.full((1, 2), 6.0))  # put back all the same


def test_without_a_horizon_nothing_is_averaged():
    agent = OneLayer()
    average = PolicyAverage(agent, horizon=0)
    agent.set(3.0)
    average.update()
    with average.in_use():
        assert torch.equal(agent.policy.weight, torch.full((1, 2), 3.0))
    assert average.state_dict() is None


def rows(run, name):
    drop = ("env_steps_per_s", "learner_updates_per_s")
    lines = (run / name).read_text().splitlines()
    return [{k: v for k, v in json.loads(x).items() if k not in drop} for x in lines]


def test_an_averaged_run_trains_as_the_plain_run_and_saves_the_average(tmp_path):
    plain = train(config(tmp_path, "lm", "plain", average_horizon=0), env=FakeDLEEnv(list(REGIONS)))
    # horizon 1: the average is the latest weights, so every output is the plain run's
    one = train(config(tmp_path, "lm", "one", average_horizon=1), env=FakeDLEEnv(list(REGIONS)))
    assert_same_weights(weights(plain), weights(one))
    assert rows(plain, "evals.jsonl") == rows(one, "evals.jsonl")
    long = train(config(tmp_path, "lm", "long", average_horizon=50), env=FakeDLEEnv(list(REGIONS)))
    assert rows(plain, "metrics.jsonl") == rows(long, "metrics.jsonl")  # training never reads it
    saved, trained = weights(long), ckpt.load(plain / "model.pt")["policy"]
    assert saved["policy"].keys() == trained["policy"].keys()
    assert any(not torch.equal(saved["policy"][k], trained["policy"][k]) for k in saved["policy"])


@pytest.mark.parametrize("agent", ["dle", "gm"])
def test_an_averaged_run_resumes_to_the_same_average(tmp_path, agent):
    full = train(config(tmp_path, agent, "full", average_horizon=50), env=FakeDLEEnv(list(REGIONS)))
    cut = config(tmp_path, agent, "cut", average_horizon=50)
    train(cut, env=FakeDLEEnv(list(REGIONS)), stop_after_steps=200)
    train(cut, env=FakeDLEEnv(list(REGIONS)), resume=True)
    for name in ("model.pt", "best.pt"):
        theirs, ours = (ckpt.load(d / name)["policy"] for d in (full, tmp_path / "cut"))
        assert_same_weights(theirs, ours)
    assert rows(full, "evals.jsonl") == rows(tmp_path / "cut", "evals.jsonl")


def test_a_checkpoint_without_its_average_is_refused_in_one_line(tmp_path):
    cut = config(tmp_path, "lm", "cut", average_horizon=50)
    train(cut, env=FakeDLEEnv(list(REGIONS)), stop_after_steps=100)
    path = tmp_path / "cut" / "checkpoint.pt"
    state = ckpt.load(path)
    ckpt.save_atomic({**state, "average": None}, path)
    with pytest.raises(DLEError, match=r"checkpoint\.pt: its policy average .*horizon is 50\)$"):
        train(dataclasses.replace(cut), env=FakeDLEEnv(list(REGIONS)), resume=True)
