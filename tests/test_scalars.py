"""``train --tensorboard DIR``: the metrics lines' scalars, the same numbers; without the
extra, a one-line error before the run starts."""

import json
import sys

import pytest
import torch
from fakes import FakeDLEEnv

from dle_sumo.agents.config import AgentConfig
from dle_sumo.errors import DLEError
from dle_sumo.experiments.common.scalars import ScalarLogger
from dle_sumo.experiments.train import TrainConfig, train

torch.set_num_threads(1)
REGIONS = ("fake_1", "fake_2")


def tiny(tmp_path) -> TrainConfig:
    return TrainConfig(
        agent="lm",
        regions=REGIONS,
        steps=60,
        out=str(tmp_path / "run"),
        eval_every=1000,
        eval_episodes=1,
        checkpoint_every=1000,
        progress=False,
        agent_config=AgentConfig(learning_starts=20, buffer_size=100, batch_size=8),
    )


def test_tensorboard_holds_the_metrics_lines_scalars(tmp_path):
    pytest.importorskip("tensorboard")  # the optional 'tensorboard' extra
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    run = train(tiny(tmp_path), env=FakeDLEEnv(list(REGIONS)), tensorboard=tmp_path / "tb")
    rows = [json.loads(x) for x in (run / "metrics.jsonl").read_text().splitlines()]
    events = EventAccumulator(str(tmp_path / "tb"))
    events.Reload()
    tags = set(events.Tags()["scalars"])
    assert {"train/reward", "train/crashed", "train/epsilon", "train/td_loss"} <= tags
    assert "train/region" not in tags and "train/step" not in tags  # text, the x axis
    logged = [(e.step, e.value) for e in events.Scalars("train/reward")]
    assert logged == [(r["step"], pytest.approx(r["reward"])) for r in rows]
    crashed = [e.value for e in events.Scalars("train/crashed")]
    assert crashed == [float(r["crashed"]) for r in rows]


def test_without_the_extra_the_logger_is_refused_in_one_line(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "torch.utils.tensorboard", None)  # import fails
    with pytest.raises(DLEError, match=r"^--tensorboard: needs the 'tensorboard' extra") as err:
        ScalarLogger(tmp_path / "tb")
    assert "\n" not in str(err.value)
    with pytest.raises(DLEError, match="tensorboard"):
        train(tiny(tmp_path), env=FakeDLEEnv(list(REGIONS)), tensorboard=tmp_path / "tb")
    assert not (tmp_path / "run").exists()  # refused before the run directory is made
