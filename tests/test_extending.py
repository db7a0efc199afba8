"""The recipes of docs/extending.md, each run as far as it runs fast: a reward term, an
observation column, a policy (learned and scripted), a region family's registries and a
study's policy table."""

from dataclasses import dataclass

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
from dle_sumo.experiments.evaluate import evaluate
from dle_sumo.experiments.runner import run_episode
from dle_sumo.experiments.train import TrainConfig, train
from dle_sumo.models.encoders import DecisionEncoder, NetSize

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


def test_a_region_family_is_named_in_each_of_its_registries():
    """Until one Family record holds them (issue 27, item 2), a family is four entries."""
    from dle_sumo.experiments.make_regions import FAMILY_CODES
    from dle_sumo.experiments.study.scale_plan import ScaleConfig
    from dle_sumo.regions.families import WRITERS
    from dle_sumo.regions.ranges import FAMILIES

    assert set(FAMILIES) == set(WRITERS) == set(FAMILY_CODES)
    assert set(ScaleConfig.CHOICES["family"]) == set(FAMILIES)


def test_a_study_policy_is_a_row_of_the_policy_table(monkeypatch, tmp_path):
    from dle_sumo.experiments.study import plan

    monkeypatch.setitem(plan.POLICIES, "CAUTIOUS_12", ("cautious", (0, 1)))
    cfg = plan.StudyConfig(pairs=("merge",), seeds=1, out=str(tmp_path))
    jobs = [j for j in plan.jobs_of(cfg) if j.get("policy") == "CAUTIOUS_12"]
    assert [(j["agent"], j["train_regions"]) for j in jobs] == [
        ("cautious", ["merge_1", "merge_2"])
    ]
