"""Ranges that finish: every setting the command line and the configs accept makes a run
that ends (bounded products of settings, not only each factor), and values that would
have been taken silently (a repeated option, a NaN loss, a dict for a config) refused."""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import math

import pytest
import torch
from fakes import FakeDLEEnv

from dle_sumo.agents.checkpoint import load
from dle_sumo.agents.config import AgentConfig
from dle_sumo.agents.dqn import DQNLearner
from dle_sumo.cli import OneLineParser, build_parser
from dle_sumo.env import config as env_config
from dle_sumo.env.config import EnvConfig
from dle_sumo.env.reward import RewardConfig
from dle_sumo.errors import DLEError
from dle_sumo.experiments import make_regions
from dle_sumo.experiments.common.setup import make_env
from dle_sumo.experiments.train import TrainConfig, train
from dle_sumo.regions import load_region
from dle_sumo.regions.manifest import (
    MAX_DECISION_PERIOD,
    MAX_STEP_LENGTH,
    MAX_STEPS_PER_DECISION,
    MAX_WARMUP,
    check_timing,
)
from dle_sumo.regions.ranges import MergeRanges
from dle_sumo.sim.session import SimConfig

torch.set_num_threads(1)


def work(region, config: EnvConfig) -> dict[str, float]:
    """What SUMO runs for ``region`` under ``config``: per decision, before the first
    episode (warm-up, seconds and steps) and before each episode."""
    sim = config.sim
    return {
        "decision": region.decision_period / region.step_length,
        "warmup_s": sim.warm_states * region.warmup,
        "warmup_steps": sim.warm_states * region.warmup / region.step_length,
        "extra": sim.extra_warmup / region.step_length,
    }


def test_no_accepted_timing_runs_past_the_bounds(road_region):
    """Corners and middles of the manifest's ranges times the sim settings: what the
    manifest's timing check and check_region let through stays within the documented
    bounds, and the shipped defaults pass."""
    base = load_region(road_region)
    steps = (0.001, 0.01, 0.1, 1.0, MAX_STEP_LENGTH)
    periods = (1.0, 10.0, MAX_DECISION_PERIOD)
    warmups = (0.0, 60.0, 900.0, MAX_WARMUP)
    states = (1, 16, env_config.MAX_WARM_STATES)
    extras = (0.0, 5.0, 600.0)
    accepted = 0
    for step, period, warmup, n, extra in itertools.product(
        steps, periods, warmups, states, extras
    ):
        if period < step:
            continue
        region = dataclasses.replace(base, step_length=step, decision_period=period, warmup=warmup)
        config = EnvConfig(sim=SimConfig(warm_states=n, extra_warmup=extra))
        try:
            check_timing(region, region.folder / "region.toml")
            config.check_region(region)
        except DLEError as exc:
            assert "must be <=" in str(exc) and "\n" not in str(exc)
            continue
        accepted += 1
        w = work(region, config)
        assert w["decision"] <= MAX_STEPS_PER_DECISION, (step, period)
        assert w["warmup_s"] <= env_config.MAX_WARMUP_S, (n, warmup)
        assert w["warmup_steps"] <= env_config.MAX_WARMUP_STEPS, (n, warmup, step)
        assert w["extra"] <= env_config.MAX_EXTRA_WARMUP_STEPS, (extra, step)
    assert accepted > 50  # the bounds leave a researcher room
    EnvConfig().check_region(load_region("merge_1"))
    EnvConfig().check_region(load_region("urban_1"))


def test_make_env_refuses_a_hanging_region_before_sumo_starts(road_region, tmp_path):
    folder = tmp_path / "slow"
    folder.mkdir()
    for path in road_region.iterdir():
        (folder / path.name).write_bytes(path.read_bytes())
    manifest = folder / "region.toml"
    text = manifest.read_text()
    text = "decision_period = 60.0\nstep_length = 0.001\n" + "\n".join(
        line for line in text.splitlines() if not line.startswith(("decision_period", "step_"))
    )
    manifest.write_text(text + "\n")
    with pytest.raises(DLEError, match=r"60.0 / 0.001 = 60000 must be <= 1000 \(SUMO steps per"):
        make_env([str(folder)])
    make_env([str(road_region)], EnvConfig(sim=SimConfig(warm_states=1))).close()  # no session left


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda: EnvConfig(reward={"mode": "raw"}), "reward must be a RewardConfig, got dict"),
        (lambda: EnvConfig(sim="x"), "sim must be a SimConfig, got str"),
        (lambda: AgentConfig(size={"head": 8}), "size must be a NetSize, got dict"),
        (lambda: AgentConfig(batch_size=65, buffer_size=64, learning_starts=0), "batch_size"),
        (lambda: AgentConfig(buffer_size=500), "learning_starts = 1000 must be <= buffer_size"),
        (lambda: AgentConfig(gamma=1.0), r"gamma must be finite and in \[0, 0.999\]"),
        (lambda: AgentConfig(lr=2.0), r"lr must be finite and in \(0, 1\]"),
        (lambda: AgentConfig(n_step=101), r"n_step .*\[1, 100\]"),
        (lambda: RewardConfig(collision=-1e308, politeness=-1e308), r"\[-1000, 1000\]"),
        (lambda: EnvConfig(sim=SimConfig(warm_states=257)), r"sim.warm_states = 257 must be"),
    ],
)
def test_config_values_are_refused_in_one_line(make, message):
    with pytest.raises(DLEError, match=message) as err:
        make()
    assert "\n" not in str(err.value)


def test_round_trips_still_build_nested_configs():
    cfg = EnvConfig(reward=RewardConfig(mode="raw"), sim=SimConfig(warm_states=2))
    assert EnvConfig.from_dict(cfg.to_dict()) == cfg
    agent = AgentConfig(gamma=0.0, buffer_size=2, batch_size=2, learning_starts=2)
    assert AgentConfig.from_dict(agent.to_dict()) == agent


def parse(argv: list[str]) -> argparse.Namespace:
    parser, _ = build_parser(argv)
    return parser.parse_args(argv)


TRAIN = ["train", "--agent", "lm", "--regions", "merge_1", "--steps", "10", "--out", "x"]


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--agent", "gm"], "argument --agent: given more than once: give it once"),
        (["--lr", "1e-3", "--lr", "1e-4"], "argument --lr: given more than once"),
        (["--progress", "--no-progress"], "(as --progress and --no-progress)"),
    ],
)
def test_a_repeated_option_is_refused_in_one_line(extra, message, capsys):
    with pytest.raises(SystemExit) as done:
        parse(TRAIN + extra)
    err = capsys.readouterr().err
    assert done.value.code == 2 and message in err and err.count("\n") == 1


def test_negative_numbers_in_e_notation_are_values():
    args = parse([*TRAIN, "--env-reward-collision", "-1e-3", "--env-reward-speed", "-2E+1"])
    assert args.env_config__reward__collision == -1e-3
    assert args.env_config__reward__speed == -20.0
    parser = OneLineParser(prog="p")
    parser.add_argument("--x", type=float)
    assert math.isnan(parser.parse_args(["--x", "-nan"]).x)  # a value (refused by range later)


def test_repeatable_options_stay_repeatable():
    args = parse(["make-regions", "--family", "merge", "--count", "1", "--out", "g",
                  "--range", "tau=1.2,1.3", "--range", "speed_mean=0.8,0.85"])  # fmt: skip
    assert args.range == ["tau=1.2,1.3", "speed_mean=0.8,0.85"]


def test_help_states_the_bounds(capsys):
    with pytest.raises(SystemExit):
        parse(["train", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "(default 64; >= 1; batch_size <= buffer_size)" in text
    assert "sim.warm_states x region.warmup <= 14400" in text
    assert "region.decision_period" not in text  # a manifest field: no flag of its own
    assert "--n-step N_STEP n-step returns" in text and "in [1, 100]" in text


def test_make_regions_refuses_repeats_empty_traffic_and_unrenamable_outs(tmp_path):
    with pytest.raises(DLEError, match=r"--range tau: given twice"):
        make_regions.parse_ranges(["tau=1.2,1.4", "speed_mean=0.8,0.9", "tau=1.5,1.6"])
    assert make_regions.parse_ranges(["tau=1.2,1.4"]) == {"tau": (1.2, 1.4)}
    with pytest.raises(DLEError, match=r"main_vph .*\[1, 3600\], got 0"):
        MergeRanges().with_overrides({"main_vph": (0, 0)})
    for out in (".", "..", f"{tmp_path}/sub/.."):
        with pytest.raises(DLEError, match="name the folder itself"):
            make_regions.check_out(make_regions.Path(out))
    (tmp_path / "target").mkdir()
    (tmp_path / "link").symlink_to(tmp_path / "target")
    with pytest.raises(DLEError, match="is a symbolic link"):
        make_regions.check_out(tmp_path / "link")
    make_regions.check_out(tmp_path / "target")  # the folder itself is fine


def test_a_nan_loss_stops_the_run_and_keeps_the_last_checkpoint(tmp_path, monkeypatch):
    update = DQNLearner.update

    def diverged(self, *args, **kwargs):
        losses = update(self, *args, **kwargs)
        return {**losses, "td_loss": math.inf} if self.updates > 30 else losses

    monkeypatch.setattr(DQNLearner, "update", diverged)
    cfg = TrainConfig(
        agent="lm", regions=("fake_1",), steps=400, out=str(tmp_path / "run"), eval_every=1000,
        eval_episodes=1, checkpoint_every=100, progress=False,
        agent_config=AgentConfig(learning_starts=50, buffer_size=500, batch_size=8),
    )  # fmt: skip
    with pytest.raises(DLEError, match=r"training stopped at env step 172: td_loss = inf"):
        train(cfg, env=FakeDLEEnv(["fake_1"]))
    state = load(tmp_path / "run" / "checkpoint.pt")
    assert state["loop"]["step"] == 100 and not state["loop"]["done"]
    weights = state["agent"]["learner"]["net"].values()
    assert all(bool(torch.isfinite(w).all()) for w in weights if w.is_floating_point())
