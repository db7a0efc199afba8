"""Saved runs outlive new options: a config written before a field existed loads with
the field's old value (and says so on stderr), resumes and evaluates; a missing field
without an old value, and another observation layout, are still refused."""

import dataclasses
import json

import pytest
import torch
from fakes import FakeDLEEnv

from dle_sumo.agents import checkpoint as ckpt
from dle_sumo.agents.config import AgentConfig
from dle_sumo.env.config import EnvConfig, differences
from dle_sumo.env.reward import RewardConfig
from dle_sumo.errors import OLD_VALUES, DLEError
from dle_sumo.experiments.evaluate import evaluate
from dle_sumo.experiments.train import TrainConfig, train
from dle_sumo.models.encoders import NetSize
from dle_sumo.sim.session import SimConfig

torch.set_num_threads(1)
REGIONS = ("fake_1", "fake_2")
# the fields added after the first saved runs (observation layout 2), as config.json nests them
NEWEST = ("select_episodes", "select_by", "agent_config.priority_alpha")
NEWEST += ("agent_config.priority_beta", "agent_config.size.dueling")
FILLED_LINE = (
    "config.json: written before select_episodes, select_by, agent_config.priority_alpha, "
    "agent_config.priority_beta, agent_config.size.dueling; filled with their old values "
    "(0, 'collisions', 0.0, 0.4, False)"
)


def written_before_newest(data: dict, fields=NEWEST) -> dict:
    """``data`` (a config.json or a checkpoint's settings) as a run saved before ``fields``."""
    data = json.loads(json.dumps(data))
    for dotted in fields:
        *path, name = dotted.split(".")
        table = data
        for part in path:
            table = table[part]
        del table[name]
    return data


def test_every_old_value_names_a_field_of_its_config():
    classes = (TrainConfig, AgentConfig, NetSize, EnvConfig, RewardConfig, SimConfig)
    for cls in classes:
        names = {f.name for f in dataclasses.fields(cls)}
        assert set(cls.OLD_VALUES) <= names, cls
        for name, value in cls.OLD_VALUES.items():
            assert OLD_VALUES[name] == value
    assert {name.rsplit(".", 1)[-1] for name in NEWEST} <= set(OLD_VALUES)


def test_a_config_json_written_before_the_newest_options_loads_with_their_old_values(capsys):
    cfg = TrainConfig("lm", ("merge_1",), 10, "runs/x")
    old = written_before_newest(cfg.to_dict())
    assert TrainConfig.from_dict(old) == cfg
    assert capsys.readouterr().err.splitlines() == [FILLED_LINE]
    TrainConfig.from_dict(cfg.to_dict())  # a current one: nothing filled, nothing said
    assert capsys.readouterr().err == ""
    # the old value, not today's default: a run without the field ran without it
    loaded = AgentConfig.from_dict(written_before_newest(AgentConfig().to_dict(), ["size.dueling"]))
    assert loaded.size.dueling is False


def test_a_missing_field_without_an_old_value_is_refused_in_one_line():
    old = written_before_newest(TrainConfig("lm", ("merge_1",), 10, "x").to_dict(), ["steps"])
    with pytest.raises(DLEError, match=r"^config.json: records no steps \(written by") as err:
        TrainConfig.from_dict(old)
    assert "\n" not in str(err.value)
    agent = written_before_newest(AgentConfig().to_dict(), ["n_step"])
    with pytest.raises(DLEError, match="records no n_step"):
        AgentConfig.from_dict(agent, "model.pt: agent_config")


def test_train_config_checks_its_ranges_on_construction():
    with pytest.raises(DLEError, match="train config: steps must be an integer"):
        TrainConfig("lm", ("merge_1",), 1.5, "x")
    with pytest.raises(DLEError, match="train config: agent must be one of dle, lm, gm"):
        TrainConfig("xx", ("merge_1",), 10, "x")
    with pytest.raises(DLEError, match="train config: regions must be a list of names"):
        TrainConfig.from_dict({**TrainConfig("lm", ("a",), 10, "x").to_dict(), "regions": "a"})


def test_a_field_one_side_lacks_compares_equal_at_its_old_value_only():
    new = AgentConfig().to_dict()
    old = written_before_newest(new, ["priority_alpha", "size.dueling"])
    assert differences(old, new) == [] and differences(new, old) == []
    env = EnvConfig(stall=EnvConfig.OLD_VALUES["stall"]).to_dict()  # a config as old value
    assert differences({k: v for k, v in env.items() if k != "stall"}, env) == []
    changed = AgentConfig(priority_alpha=0.6, size=NetSize(dueling=True)).to_dict()
    assert differences(old, changed) == [
        "priority_alpha=None (now 0.6)",
        "size.dueling=None (now True)",
    ]


def _config(tmp_path, name: str) -> TrainConfig:
    return TrainConfig(
        agent="lm",
        regions=REGIONS,
        steps=200,
        out=str(tmp_path / name),
        seed=3,
        eval_every=100,
        eval_episodes=2,
        checkpoint_every=100,
        progress=False,
        agent_config=AgentConfig(learning_starts=50, buffer_size=500, batch_size=16),
    )


def test_a_run_saved_before_the_newest_options_resumes_and_evaluates(tmp_path, capsys):
    """An interrupted run of an older dle-sumo: its config.json, its checkpoint's settings
    and its model.pt lack the newest fields. It resumes (the checkpoint's settings equal
    the filled config.json), and its model, rewritten by today's code with the fields,
    agrees with its config.json."""
    cfg = _config(tmp_path, "old")
    run = tmp_path / "old"
    train(cfg, env=FakeDLEEnv(list(REGIONS)), stop_after_steps=100)
    config_json = run / "config.json"
    config_json.write_text(json.dumps(written_before_newest(json.loads(config_json.read_text()))))
    state = ckpt.load(run / "checkpoint.pt")
    checkpoint = run / "checkpoint.pt"
    ckpt.save_atomic({**state, "config": written_before_newest(state["config"])}, checkpoint)
    best = ckpt.load(run / "best.pt")
    agent_fields = [f.removeprefix("agent_config.") for f in NEWEST if f.startswith("agent_")]
    old_model = {**best, "agent_config": written_before_newest(best["agent_config"], agent_fields)}
    ckpt.save_atomic(old_model, run / "best.pt")
    evaluate(run, ["fake_1"], 1, env=FakeDLEEnv("fake_1"), write=False)  # an old best.pt
    capsys.readouterr()

    loaded = TrainConfig.from_dict(json.loads(config_json.read_text()))
    assert capsys.readouterr().err.splitlines() == [FILLED_LINE]
    # the checkpoint lacks the field, and is still told from a run with another value
    dueling = dataclasses.replace(
        loaded, agent_config=dataclasses.replace(loaded.agent_config, size=NetSize(dueling=True))
    )
    with pytest.raises(DLEError, match=r"differs .*agent_config.size.dueling=None \(now True\)"):
        train(dueling, env=FakeDLEEnv(list(REGIONS)), resume=True)
    train(loaded, env=FakeDLEEnv(list(REGIONS)), resume=True)
    assert ckpt.load(checkpoint)["loop"]["done"]
    result = evaluate(run, ["fake_1"], 1, env=FakeDLEEnv("fake_1"), which="final", write=False)
    assert result["regions"]["fake_1"]["episodes"] == 1
