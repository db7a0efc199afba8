"""Command-line flags generated from the config dataclasses."""

from __future__ import annotations

import argparse
import dataclasses

import pytest

from dle_sumo.agents.config import AgentConfig
from dle_sumo.experiments.common.flags import add_config_flags, config_from_args, flags
from dle_sumo.experiments.train import TrainConfig


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(exit_on_error=False)
    add_config_flags(p, TrainConfig)
    return p


def test_every_agent_and_train_field_has_a_flag_with_its_comment():
    by_path = {f.path: f for f in flags(TrainConfig)}
    for f in dataclasses.fields(AgentConfig):
        if f.name != "size":
            assert ("agent_config", f.name) in by_path, f.name
    for f in dataclasses.fields(TrainConfig):
        if f.name not in ("agent_config", "env_config"):
            assert (f.name,) in by_path, f.name
    assert by_path[("agent_config", "n_step")].option == "--n-step"
    assert "n-step returns" in by_path[("agent_config", "n_step")].help
    assert by_path[("env_config", "reward", "mode")].option == "--env-reward-mode"
    assert "share of the run" in parser().format_help()  # select_after's block comment


def test_given_flags_replace_only_their_fields():
    args = parser().parse_args(
        ["--lr", "0.001", "--size-head", "64", "--env-reward-mode", "raw", "--no-progress"]
    )
    base = TrainConfig(agent="lm", regions=("merge_1",), steps=10, out="x")
    cfg = config_from_args(args, base)
    assert cfg.agent_config.lr == 0.001 and cfg.agent_config.size.head == 64
    assert cfg.env_config.reward.mode == "raw" and cfg.progress is False
    assert cfg.agent_config.gamma == AgentConfig.gamma  # not given: the default
    assert (
        dataclasses.replace(
            cfg,
            agent_config=base.agent_config,
            env_config=base.env_config,
            progress=True,
        )
        == base
    )


@pytest.mark.parametrize(
    "argv",
    [
        ["--lr", "nan"],
        ["--gamma", "1.5"],
        ["--n-step", "0"],
        ["--loss", "l1"],
        ["--steps", "x"],
        ["--average-horizon", "-1"],
        ["--average-horizon", "1.5"],
    ],
)
def test_bad_values_are_refused_while_parsing(argv):
    with pytest.raises(argparse.ArgumentError):
        parser().parse_args(argv)
