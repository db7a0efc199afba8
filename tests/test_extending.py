"""The recipes of docs/extending.md, each run as far as it runs fast: a reward term, an
observation column, a policy (learned and scripted), a region family's record and a
study's policy entry."""

import argparse
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
import pytest
import torch
from fakes import FakeDLEEnv

from dle_sumo import spec
from dle_sumo.agents import factory
from dle_sumo.agents.config import AgentConfig
from dle_sumo.agents.dqn import DQNAgent
from dle_sumo.env import reward
from dle_sumo.env.observation import vehicle_rows
from dle_sumo.env.reward import RewardConfig, StepOutcome
from dle_sumo.errors import DLEError
from dle_sumo.experiments.common.runner import run_episode
from dle_sumo.experiments.evaluate import evaluate
from dle_sumo.experiments.study.jobs import Job
from dle_sumo.experiments.train import TrainConfig, train
from dle_sumo.models.encoders import DecisionEncoder, NetSize
from dle_sumo.regions.ranges import MergeRanges

torch.set_num_threads(1)


@dataclass(frozen=True)
class ComfortReward(RewardConfig):
    comfort: float = -0.3  # the new term's weight field


def test_a_reward_term_is_a_weight_field_and_a_registry_entry(monkeypatch):
    terms = {**reward.TERM_VALUES, "comfort": lambda o, c: float(o.speed > 0.9 * o.speed_limit)}
    monkeypatch.setattr(reward, "TERM_VALUES", terms)
    monkeypatch.setattr(reward, "TERMS", tuple(terms))
    config = ComfortReward(mode="raw")
    outcome = StepOutcome(crashed=False, speed=14.0, speed_limit=14.0, lane_changed=False)
    got = reward.terms(outcome, config)
    assert got == {"collision": 0.0, "speed": 1.0, "lane_change": 0.0, "politeness": 0.0,
                   "comfort": 1.0}  # fmt: skip
    assert reward.scalar(got, config) == pytest.approx(0.2 - 0.3)
    # the config checks the new field with the others once it has a range
    assert ComfortReward().to_dict()["comfort"] == -0.3


def test_a_vehicle_column_is_one_table_entry():
    length = spec.VehicleColumn("length", 5.0, relative=False)
    layout = spec.vehicle_layout((*spec.VEHICLE_COLUMNS, length))
    assert layout.position["length"] == spec.VEHICLE_FEATURES  # appended: old indices kept
    assert {k: v for k, v in layout.position.items() if k != "length"} == spec.VEHICLE.position
    values = np.array([[10.0, 1.0, 12.0, 0.5, 0.1, 1.0], [30.0, -2.0, 8.0, -1.0, 3.5, 0.0]])
    lengths = np.array([[4.5], [12.0]])
    rows = vehicle_rows(np.hstack([values, lengths]), layout)
    assert np.array_equal(rows[:, :-1], vehicle_rows(values))  # the other columns unchanged
    assert rows[:, -1].tolist() == pytest.approx([0.9, 2.4])


def test_the_encoder_reads_as_many_columns_as_the_table_has(monkeypatch):
    monkeypatch.setattr(spec, "VEHICLE_FEATURES", spec.VEHICLE_FEATURES + 1)
    encoder = DecisionEncoder(NetSize())
    obs = {
        "vehicles": torch.zeros(2, spec.N_VEHICLES, spec.VEHICLE_FEATURES),
        "vehicle_mask": torch.ones(2, spec.N_VEHICLES),
    }
    x_c, _ = encoder(obs, None)
    assert x_c.shape == (2, encoder.state_dim)


class CautiousLM(DQNAgent):
    """A test policy: the LM network, acting greedily but never faster."""

    def act(self, obs, info, epsilon, rng):
        action = super().act(obs, info, epsilon, rng)
        return spec.IDLE if action == spec.FASTER else action


def test_a_learned_policy_is_a_module_and_a_registry_entry(tmp_path, monkeypatch):
    monkeypatch.setitem(factory.AGENTS, "cautious", CautiousLM)
    cfg = TrainConfig(
        agent="cautious",
        regions=("fake_1",),
        steps=60,
        out=str(tmp_path / "run"),
        eval_every=60,
        eval_episodes=1,
        progress=False,
        agent_config=AgentConfig(learning_starts=20, buffer_size=100, batch_size=8),
    )
    run = train(cfg, env=FakeDLEEnv("fake_1"))
    result = evaluate(run, ["fake_1"], 2, env=FakeDLEEnv("fake_1"), write=False)
    assert result["regions"]["fake_1"]["episodes"] == 2


def test_a_scripted_policy_is_a_function_of_the_observation():
    def brake_when_close(obs, info):
        ahead = obs["vehicles"][1, spec.V_S]  # the column by name, not by position
        return spec.SLOWER if 0.0 <= ahead <= 0.3 else spec.FASTER

    stats = run_episode(FakeDLEEnv("fake_1"), brake_when_close, seed=0)
    assert stats.steps > 0


class RampRanges(MergeRanges):
    """A test family: the merge's road and writer under a name and seed code of its own."""

    family: ClassVar[str] = "ramp"


def test_a_region_family_is_one_family_record(monkeypatch):
    from dle_sumo.experiments import make_regions
    from dle_sumo.experiments.study.scale_plan import ScaleConfig
    from dle_sumo.regions.families import merge
    from dle_sumo.regions.registry import FAMILIES, Family

    monkeypatch.setitem(FAMILIES, "ramp", Family("ramp", RampRanges, merge, code=4))
    cfg = make_regions.GenerateConfig("ramp", 2, seed=5)
    assert cfg.ids == ("ramp_s5_000", "ramp_s5_001") and type(cfg.ranges) is RampRanges
    values = make_regions.sample_values(cfg, 0, [])
    same_seed = make_regions.sample_values(make_regions.GenerateConfig("merge", 2, seed=5), 0, [])
    assert values != same_seed  # its own seed code: other regions than merge's
    assert "routes.rou.xml" in FAMILIES["ramp"].writer(cfg.ids[0], values).files
    parser = argparse.ArgumentParser()
    make_regions.add_arguments(parser)
    args = parser.parse_args(["--family", "ramp", "--count", "1", "--out", "x"])
    assert args.family == "ramp"
    assert ScaleConfig(family="ramp").family == "ramp"
    with pytest.raises(DLEError, match="family must be one of merge, tjunction, .*ramp"):
        ScaleConfig(family="roundabout")
    with pytest.raises(DLEError, match="its ranges are ramp's"):
        Family("merge", RampRanges, merge, code=5)


def _fake_result(job: Job) -> dict:
    """A finished run of a study job, as ``run_job`` returns it: known scores."""
    summary = {"mean_reward": 50.0 + job.seed, "collision_rate": 0.0, "rear_end_rate": 0.0,
               "crashes": {}, "mean_speed": 10.0, "lane_changes_per_episode": 1.0}  # fmt: skip
    tests = {v: {r: summary for r in job.regions} for v in ("final", *job.variants)}
    keys = ("pair", "policy", "agent", "train_regions", "seed", "steps")
    plain = {k: getattr(job, k) for k in keys} | {"train_regions": list(job.train_regions)}
    return {**plain, "params": 1000, "best_step": job.steps,
            "tests": tests, "curve": {"late_mean": 1.0, "late_change": 0.0}}  # fmt: skip


def test_a_study_policy_is_an_agent_and_one_registry_entry(monkeypatch, tmp_path):
    """CAUTIOUS_12 (the CautiousLM above, on both regions of the pair) reaches the jobs,
    the table's rows and checks, and the figures' colours from its one entry."""
    import sys
    from pathlib import Path

    from dle_sumo.experiments.study import plan, policies
    from dle_sumo.experiments.study.table import markdown, summarise

    cautious = policies.Policy("CAUTIOUS_12", "cautious", "tab:brown")
    monkeypatch.setitem(factory.AGENTS, "cautious", CautiousLM)
    monkeypatch.setitem(policies.STUDY, cautious.name, cautious)
    cfg = plan.StudyConfig(pairs=("merge",), seeds=2, out=str(tmp_path))
    jobs = plan.jobs_of(cfg)
    mine = [j for j in jobs if j.policy == "CAUTIOUS_12"]
    assert [(j.agent, j.train_regions, j.seed) for j in mine] == [
        ("cautious", ("merge_1", "merge_2"), 0), ("cautious", ("merge_1", "merge_2"), 1)
    ]  # fmt: skip
    results = [_fake_result(j) for j in jobs if j.kind != "scripted"]
    summary = summarise(cfg, results)
    rows = [r for r in summary["rows"] if r["policy"] == "CAUTIOUS_12"]
    assert [r["tested_on"] for r in rows] == ["1&2", "1", "2"]
    assert rows[0]["apr_own"][0] == pytest.approx(1.0)  # scored as the own LMs are
    checks = {c["check"] for c in summary["checks"] if c["policy"] == "CAUTIOUS_12"}
    assert checks == {"own-region APR", "APR half-width"}  # trained on both regions
    assert "| merge | CAUTIOUS_12 | 1&2 | 1&2 |" in markdown(summary)
    monkeypatch.syspath_prepend(str(Path(__file__).resolve().parents[1] / "analysis"))
    monkeypatch.delitem(sys.modules, "_common", raising=False)
    import _common

    assert _common.colour("CAUTIOUS_12") == "tab:brown"
    assert _common.colour("DLE") == "tab:red"


def test_a_scaling_study_policy_is_one_registry_entry(monkeypatch, tmp_path):
    from dle_sumo.experiments.study import policies
    from dle_sumo.experiments.study.scale_plan import ScaleConfig, jobs_of_scale

    cautious = policies.Policy("CAUTIOUS_all", "cautious", "tab:brown")
    monkeypatch.setitem(policies.SCALE, cautious.name, cautious)
    cfg = ScaleConfig(n_s=(1, 2), held_out=2, seeds=1, out=str(tmp_path))
    mine = [j for j in jobs_of_scale(cfg) if j.policy == "CAUTIOUS_all"]
    assert [(j.n_s, j.agent, len(j.train_regions)) for j in mine] == [
        (2, "cautious", 2), (1, "cautious", 1)
    ]  # fmt: skip
    assert all(j.variants == ("default",) for j in mine)  # no local data: tested as is


def test_a_policy_record_refuses_what_no_study_can_run():
    from dle_sumo.experiments.study.policies import Policy, registry

    with pytest.raises(DLEError, match="only a policy that uses local data"):
        Policy("LM_x", "lm", "k", variants=("default", "nolocal"))
    with pytest.raises(DLEError, match="variants must be 'default' then"):
        Policy("DLE_x", "dle", "k", uses_local=True, variants=("nolocal",))
    with pytest.raises(DLEError, match="names .* repeat"):
        registry(Policy("A", "lm", "k"), Policy("A", "gm", "k"))
