"""Training runs end to end on the fake env; resume is exact; checkpoints are atomic."""

import dataclasses
import json

import pytest
import torch
from fakes import FakeDLEEnv

from dle_sumo.agents import checkpoint as ckpt
from dle_sumo.agents.config import AgentConfig
from dle_sumo.errors import DLEError
from dle_sumo.experiments.evaluate import evaluate
from dle_sumo.experiments.train import TrainConfig, train

torch.set_num_threads(1)
REGIONS = ("fake_1", "fake_2")


def config(tmp_path, agent, name, steps=400, **agent_config):
    return TrainConfig(
        agent=agent,
        regions=REGIONS,
        steps=steps,
        out=str(tmp_path / name),
        seed=3,
        eval_every=150,
        eval_episodes=2,
        checkpoint_every=100,
        progress=False,
        agent_config=AgentConfig(
            learning_starts=100, buffer_size=1000, batch_size=16, **agent_config
        ),
    )


def weights(run_dir):
    return ckpt.load(run_dir / "model.pt")["policy"]


def assert_same_weights(a, b):
    def flat(state):
        out = {}
        for k, v in state.items():
            if isinstance(v, dict):
                out.update({f"{k}.{q}": w for q, w in flat(v).items()})
            else:
                out[k] = v
        return out

    a, b = flat(a), flat(b)
    assert a.keys() == b.keys()
    for k in a:
        if torch.is_tensor(a[k]):
            assert torch.equal(a[k], b[k]), k
        else:
            assert a[k] == b[k], k


@pytest.mark.parametrize(
    ("agent", "beta_fraction"),
    [("dle", 0.5), ("dle", 1.0), ("lm", 0.5), ("gm", 0.5)],
)  # DLE with beta_fraction 1.0: MINE still runs after the resume (its RNG, its averages)
def test_resume_ends_with_the_same_weights(tmp_path, agent, beta_fraction):
    full = train(
        config(tmp_path, agent, "full", beta_fraction=beta_fraction), env=FakeDLEEnv(list(REGIONS))
    )
    cut = config(tmp_path, agent, "cut", beta_fraction=beta_fraction)
    train(cut, env=FakeDLEEnv(list(REGIONS)), stop_after_steps=200)  # "killed" here
    state = ckpt.load(tmp_path / "cut" / "checkpoint.pt")
    assert 200 <= state["loop"]["step"] < 400 and not state["loop"]["done"]
    train(cut, env=FakeDLEEnv(list(REGIONS)), resume=True)
    assert_same_weights(weights(full), weights(tmp_path / "cut"))
    # the selected model too: the evaluation at 300 falls between the cut's checkpoints
    assert_same_weights(
        ckpt.load(full / "best.pt")["policy"], ckpt.load(tmp_path / "cut" / "best.pt")["policy"]
    )
    loops = [ckpt.load(d / "checkpoint.pt")["loop"] for d in (full, tmp_path / "cut")]
    assert (
        loops[0]["best_step"] == loops[1]["best_step"]
        and loops[0]["best_score"] == loops[1]["best_score"]
    )
    for name in ("metrics.jsonl", "evals.jsonl"):
        rows = [json.loads(x) for x in (full / name).read_text().splitlines()]
        again = [json.loads(x) for x in (tmp_path / "cut" / name).read_text().splitlines()]
        drop = ("env_steps_per_s", "learner_updates_per_s")
        strip = [[{k: v for k, v in r.items() if k not in drop} for r in t] for t in (rows, again)]
        assert strip[0] == strip[1], name


def test_run_logs_metrics_and_evaluates(tmp_path):
    run = train(config(tmp_path, "dle", "dle", steps=300), env=FakeDLEEnv(list(REGIONS)))
    rows = [json.loads(x) for x in (run / "metrics.jsonl").read_text().splitlines()]
    keys = {"step", "reward", "r_collision", "collisions", "td_loss", "epsilon", "beta"}
    assert keys <= set(rows[-1])
    # MINE runs while beta > 0 and is skipped once beta has decayed to 0
    learning = [r for r in rows if "td_loss" in r]
    assert any(r["beta"] > 0 and "mi_c" in r for r in learning)
    pairs = zip(rows[:-1], rows[1:], strict=True)
    after = [r for prev, r in pairs if prev["beta"] == 0 and "td_loss" in r]
    assert after and all("mi_c" not in r for r in after)  # whole episodes at beta = 0
    assert learning[-1]["beta"] == 0
    assert rows[-1]["step"] == 300 and {r["region"] for r in rows} == set(REGIONS)
    assert {r["local_data"] for r in rows} == {True, False}
    evals = [json.loads(x) for x in (run / "evals.jsonl").read_text().splitlines()]
    assert evals[0]["step"] == 0 and evals[-1]["step"] == 300
    assert not ckpt.load(run / "checkpoint.pt").get("agent")  # finished: buffer dropped
    result = evaluate(run, list(REGIONS), episodes=3, env=FakeDLEEnv(list(REGIONS)))
    assert result["local_data"] is True and result["params"] > 0
    assert set(result["regions"]) == set(REGIONS)
    assert result["decision_latency_ms_p99"] >= result["decision_latency_ms_median"] > 0
    assert (run / "evaluation_best_local_fake_1+fake_2.json").is_file()
    with pytest.raises(DLEError, match="already holds a run"):
        train(config(tmp_path, "dle", "dle", steps=300), env=FakeDLEEnv(list(REGIONS)))


def test_killed_checkpoint_write_keeps_the_old_file(tmp_path, monkeypatch):
    path = tmp_path / "checkpoint.pt"
    ckpt.save_atomic({"version": 1}, path)

    def dying_save(obj, f):
        f.write(b"half a checkpoint")
        raise KeyboardInterrupt  # killed mid-write

    monkeypatch.setattr(ckpt.torch, "save", dying_save)
    with pytest.raises(KeyboardInterrupt):
        ckpt.save_atomic({"version": 2}, path)
    monkeypatch.undo()
    assert ckpt.load(path) == {"version": 1}
    assert [p.name for p in tmp_path.iterdir()] == ["checkpoint.pt"]  # no temp left


def test_user_errors_are_one_line(tmp_path):
    with pytest.raises(DLEError, match="agent must be one of dle, lm, gm"):
        train(TrainConfig(agent="xx", regions=REGIONS, steps=10, out=str(tmp_path / "x")))
    with pytest.raises(DLEError, match="no checkpoint"):
        train(config(tmp_path, "lm", "none"), resume=True)
    with pytest.raises(DLEError, match="model.pt"):
        evaluate(tmp_path, ["fake_1"], 1, env=FakeDLEEnv())


def test_benchmark_reports_speeds():
    from dle_sumo.experiments.bench.train import benchmark

    result = benchmark("dle", "fake_1", 120, env=FakeDLEEnv("fake_1"))
    for key in ("env_steps_per_s", "learner_updates_per_s", "decision_latency_ms_p99"):
        assert result[key] > 0
    assert result["params"] > 0


def test_evaluation_file_named_after_region_folders(tmp_path):
    run = train(config(tmp_path, "lm", "lm", steps=50), env=FakeDLEEnv(list(REGIONS)))
    evaluate(run, ["some/dir/fake_1"], episodes=1, env=FakeDLEEnv("fake_1"))
    # 50 steps, shorter than eval_every: the run ends with an evaluation, which best.pt
    # holds; the file names the weights tested
    assert (run / "evaluation_best_nolocal_fake_1.json").is_file()
    (run / "best.pt").unlink()  # a run of an older version: its final weights are tested
    evaluate(run, ["some/dir/fake_1"], episodes=1, env=FakeDLEEnv("fake_1"))
    assert (run / "evaluation_final_nolocal_fake_1.json").is_file()


def test_the_selection_rules_rank_a_crash_against_a_higher_reward():
    from dle_sumo.experiments.train import selection_score

    clean, bold = {"collision_rate": 0.0, "mean_reward": 50.0}, {"collision_rate": 0.025,
                                                                 "mean_reward": 53.0}  # fmt: skip
    assert selection_score(clean, "collisions") > selection_score(bold, "collisions")
    assert selection_score(bold, "reward") > selection_score(clean, "reward")
    tie = dict(bold, collision_rate=0.05)  # equal rewards: fewer collisions first
    assert selection_score(bold, "reward") > selection_score(tie, "reward")
    with pytest.raises(DLEError, match="select_by must be one of"):
        selection_score(clean, "speed")


@pytest.mark.parametrize(("select_by", "kept"), [("collisions", 1), ("reward", 0)])
def test_select_by_decides_which_evaluation_best_pt_keeps(tmp_path, monkeypatch, select_by, kept):
    """The two eligible evaluations made up: a crash with the higher reward, then none
    with a lower one; each rule keeps its own, through train's own selection."""
    from dataclasses import replace

    from dle_sumo.experiments import train as train_module

    made_up = iter([(1.0, 0.0), (1.0, 0.0), (0.025, 53.0), (0.0, 50.0)])  # (collisions, reward)

    def evaluate_agent(env, agent, regions, *args, **kwargs):
        collisions, reward = next(made_up)
        summary = {"mean_reward": reward, "collision_rate": collisions}
        return {"regions": {r: summary for r in regions}}

    monkeypatch.setattr(train_module, "evaluate_agent", evaluate_agent)
    cfg = replace(config(tmp_path, "lm", "lm", steps=450), select_by=select_by)
    run = train(cfg, env=FakeDLEEnv(list(REGIONS)))
    evals = [json.loads(x) for x in (run / "evals.jsonl").read_text().splitlines()]
    eligible = [e for e in evals if e["step"] >= 0.5 * 450]  # select_after: half the run
    assert [e["mean_reward"] for e in eligible] == [53.0, 50.0]
    assert ckpt.load(run / "best.pt")["step"] == eligible[kept]["step"]


def test_best_validation_model_is_kept_and_tested_by_default(tmp_path):
    run = train(config(tmp_path, "lm", "lm", steps=450), env=FakeDLEEnv(list(REGIONS)))
    evals = [json.loads(x) for x in (run / "evals.jsonl").read_text().splitlines()]
    eligible = [e for e in evals if e["step"] >= 0.5 * 450]  # select_after: half the run
    # the fewest collisions, then the highest reward; the first of equal scores
    best = max(eligible, key=lambda e: (-e["collision_rate"], e["mean_reward"]))
    assert len(eligible) == 2 and all(e["step"] >= 225 for e in eligible)
    saved = ckpt.load(run / "best.pt")
    assert saved["step"] == best["step"] == ckpt.load(run / "checkpoint.pt")["loop"]["best_step"]
    final = evaluate(run, ["fake_1"], 2, env=FakeDLEEnv("fake_1"), which="final", write=False)
    chosen = evaluate(run, ["fake_1"], 2, env=FakeDLEEnv("fake_1"), write=False)
    assert final["trained_steps"] == 450 and chosen["trained_steps"] == best["step"]


def test_the_selecting_evaluations_use_select_episodes(tmp_path):
    from dataclasses import replace

    cfg = replace(config(tmp_path, "lm", "lm", steps=450), select_episodes=5)
    run = train(cfg, env=FakeDLEEnv(list(REGIONS)))
    evals = [json.loads(x) for x in (run / "evals.jsonl").read_text().splitlines()]
    counts = [(e["step"] >= 225, {r["episodes"] for r in e["regions"].values()}) for e in evals]
    assert counts == [(False, {2}), (False, {2}), (True, {5}), (True, {5})]  # from half on: 5


def test_runs_record_their_env_and_layout(tmp_path):
    from dle_sumo import spec
    from dle_sumo.env.config import EnvConfig

    run = train(config(tmp_path, "lm", "lm", steps=50), env=FakeDLEEnv(list(REGIONS)))
    saved = ckpt.load(run / "model.pt")
    assert saved["layout"] == spec.layout()
    assert EnvConfig.from_dict(saved["env_config"]) == EnvConfig()
    on_disk = json.loads((run / "config.json").read_text())
    assert on_disk["env_config"]["reward"]["mode"] == "mapped"
    assert TrainConfig.from_dict(on_disk).env_config == EnvConfig()


def test_a_model_of_another_layout_or_env_is_refused_in_one_line(tmp_path):
    run = train(config(tmp_path, "lm", "lm", steps=50), env=FakeDLEEnv(list(REGIONS)))
    saved = ckpt.load(run / "model.pt")
    ckpt.save_atomic({**saved, "layout": {**saved["layout"], "version": 1}}, run / "best.pt")
    with pytest.raises(DLEError, match=r"observation layout differs: version 1 \(now ") as err:
        evaluate(run, ["fake_1"], 1, env=FakeDLEEnv("fake_1"))
    assert "\n" not in str(err.value)
    env_cfg = {**saved["env_config"], "speed_levels": 9, "extra": 1}
    ckpt.save_atomic({**saved, "env_config": env_cfg}, run / "best.pt")
    with pytest.raises(DLEError, match="unknown field.s. extra"):
        evaluate(run, ["fake_1"], 1, env=FakeDLEEnv("fake_1"))
    config_path = run / "config.json"
    data = json.loads(config_path.read_text())
    del data["env_config"]
    config_path.write_text(json.dumps(data))
    with pytest.raises(DLEError, match="records no env_config"):
        TrainConfig.from_dict(data)


def test_a_model_evaluated_in_an_env_of_other_settings_is_refused(tmp_path, road_region):
    from dle_sumo.env.config import EnvConfig
    from dle_sumo.experiments.common.setup import make_env

    run = train(config(tmp_path, "lm", "lm", steps=50), env=FakeDLEEnv(list(REGIONS)))
    env = make_env([str(road_region)], EnvConfig(speed_levels=9))
    try:
        with pytest.raises(DLEError, match=r"other env settings: speed_levels=7 \(now 9\)$"):
            evaluate(run, [str(road_region)], 1, env=env)
    finally:
        env.close()


def test_a_resume_may_save_on_another_schedule_and_ends_with_the_same_weights(tmp_path):
    """As a study resumes a run that ``train`` saved every 2,500 steps at its eval_every."""
    full = train(config(tmp_path, "lm", "full"), env=FakeDLEEnv(list(REGIONS)))
    cut = config(tmp_path, "lm", "cut")
    train(cut, env=FakeDLEEnv(list(REGIONS)), stop_after_steps=200)
    resumed = dataclasses.replace(cut, checkpoint_every=250)
    train(resumed, env=FakeDLEEnv(list(REGIONS)), resume=True)
    assert_same_weights(weights(full), weights(tmp_path / "cut"))
    assert_same_weights(
        ckpt.load(full / "best.pt")["policy"], ckpt.load(tmp_path / "cut" / "best.pt")["policy"]
    )


def test_a_checkpoint_of_another_layout_is_not_resumed(tmp_path):
    cut = config(tmp_path, "lm", "cut")
    train(cut, env=FakeDLEEnv(list(REGIONS)), stop_after_steps=100)
    state = ckpt.load(tmp_path / "cut" / "checkpoint.pt")
    ckpt.save_atomic({**state, "layout": None}, tmp_path / "cut" / "checkpoint.pt")
    with pytest.raises(DLEError, match="cannot be resumed by this code: it records no observation"):
        train(cut, env=FakeDLEEnv(list(REGIONS)), resume=True)


def test_a_fresh_run_drops_a_stale_best_model(tmp_path):
    out = tmp_path / "lm"
    out.mkdir()
    ckpt.save_atomic({"stale": True}, out / "best.pt")  # left by a run killed early
    train(config(tmp_path, "lm", "lm", steps=50), env=FakeDLEEnv(list(REGIONS)))
    assert ckpt.load(out / "best.pt")["step"] == 50  # the run's own final evaluation's


def test_an_env_with_other_settings_is_refused(tmp_path, road_region):
    from dle_sumo.env.config import EnvConfig
    from dle_sumo.env.reward import RewardConfig
    from dle_sumo.experiments.common.setup import make_env

    env = make_env([str(road_region)], EnvConfig(reward=RewardConfig(mode="raw")))
    try:
        cfg = TrainConfig(
            agent="lm", regions=(str(road_region),), steps=10, out=str(tmp_path / "r"),
            progress=False,
        )  # fmt: skip
        with pytest.raises(
            DLEError, match=r"other env settings: reward.mode='mapped' \(now 'raw'\)"
        ):
            train(cfg, env=env)
    finally:
        env.close()
