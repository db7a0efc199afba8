"""What a newcomer sees: check-regions on folders, a winner only outside its interval, the
driving score D, train's kept-model lines and its closing evaluation, evaluate's summary
on stderr beside its JSON on stdout, a finished run's resume, the study's one-seed checks."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import torch
from conftest import make_region
from fakes import FakeDLEEnv

from dle_sumo import cli
from dle_sumo.agents import checkpoint as ckpt
from dle_sumo.agents.config import AgentConfig
from dle_sumo.env import crashes
from dle_sumo.experiments import region_check
from dle_sumo.experiments.common.metrics import driving_score, driving_scores, paired_winner
from dle_sumo.experiments.train import TrainConfig, train

torch.set_num_threads(1)
REGIONS = ("fake_1", "fake_2")


def tiny_config(out, steps=40, eval_every=1000) -> TrainConfig:
    return TrainConfig(
        agent="lm",
        regions=REGIONS,
        steps=steps,
        out=str(out),
        eval_every=eval_every,
        eval_episodes=1,
        checkpoint_every=1000,
        progress=False,
        agent_config=AgentConfig(learning_starts=20, buffer_size=100, batch_size=8),
    )


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    """A 40-step LM run on the fake env (seconds): its one network drives any region."""
    return train(tiny_config(tmp_path_factory.mktemp("newcomer") / "lm"), env=FakeDLEEnv(REGIONS))


# -- the driving score and the winner rule (made-up numbers) ---------------------------
def test_the_driving_score_puts_a_return_between_the_parked_car_and_the_rule():
    d = driving_score(g=52.0, g_park=50.0, g_rule=58.0)
    assert 0.0 < d < 1.0 and d == pytest.approx(0.25)
    assert driving_score(50.0, 50.0, 58.0) == 0.0 and driving_score(58.0, 50.0, 58.0) == 1.0
    assert driving_score(40.0, 50.0, 58.0) < 0.0  # worse than parking
    assert driving_score(55.0, 50.0, 50.0) is None  # the rule no better than parking
    assert driving_score(55.0, 50.0, 49.0) is None
    scores = driving_scores({"A": 56.0, "B": 58.0, "park": 50.0, "me": 54.0}, ("A", "B"), "park")
    assert scores["B"] == 1.0 and scores["park"] == 0.0  # by construction
    assert scores["A"] == pytest.approx(0.75) and scores["me"] == pytest.approx(0.5)


def test_a_winner_is_named_only_outside_the_interval():
    spread = np.array([-2.0, 2.0, -1.0, 1.0, 0.0])
    found = paired_winner(-0.59 + spread, ("A", "B"))  # -0.59 +- 1.51: includes 0
    assert found["diff"] == pytest.approx(-0.59) and found["diff_ci"] > 0.59
    assert found["winner"] is None
    clear = paired_winner(2.0 + spread / 4, ("A", "B"))  # 2.0 +- 0.38
    assert clear["diff"] > clear["diff_ci"] and clear["winner"] == "A"
    assert paired_winner(-2.0 + spread / 4, ("A", "B"))["winner"] == "B"
    one = paired_winner([3.0], ("A", "B"))  # one episode: no interval, no winner
    assert one["winner"] is None and one["diff_ci"] is None and one["diff_se"] is None
    policies = {"A keep_lane": {"episodes": 20}}
    line = region_check.verdict_line({"region": "r", "policies": policies, **found})
    assert "no clear winner" in line and "90 % interval" in line
    line = region_check.verdict_line({"region": "r", "policies": policies, **one})
    assert "no interval" in line and "winner" not in line.replace("no winner", "")


# -- check-regions on folders ------------------------------------------------------------
def test_check_regions_takes_folders(road_region, tmp_path, capsys):
    other = make_region(tmp_path / "road_b", "road_b")
    argv = ["check-regions", str(road_region), str(other), "--episodes", "2", "--no-progress"]
    assert cli.main(argv) == 0
    out = capsys.readouterr().out
    assert out.startswith("regions: the ranking ")
    rows = [line for line in out.splitlines() if line.startswith(("| test_road", "| road_b"))]
    assert [row.split(" | ")[:2] for row in rows] == [
        [f"| {region}", policy]
        for region in ("test_road", "road_b")
        for policy in ("A keep_lane", "B anticipate", "park")
    ]
    parked = [row for row in rows if "| park |" in row]
    assert all("| 0.00 |" in row or "| n/a |" in row for row in parked)  # D of the parked car
    assert "episodes per policy and region" in out and "90 % level" in out


def test_check_regions_refuses_regions_and_a_pair_together(road_region, capsys):
    assert cli.main(["check-regions", str(road_region), "--pair", "merge"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "not both" in err


def test_the_driving_metrics_of_an_episode(road_region, tmp_path):
    """Distance is the route position's change, a parked car passes no region, mean speed
    is over the decisions: one code path (metrics.driving) for evaluate and check-regions.
    The pass rate needs a conflict zone: none without one."""
    zoned = make_region(tmp_path / "zoned", "zoned")
    manifest = zoned / "region.toml"
    manifest.write_text(manifest.read_text() + "conflict_zone = [250.0, 350.0]\n")
    regions = [region_check.load_region(f) for f in (road_region, zoned)]
    plain, found = region_check.check_regions(regions, 2, 0)
    assert plain["park"]["pass_rate"] is None and plain["policies"]["A keep_lane"]["D"] <= 1.0
    park, rule = found["park"], found["policies"][found["ahead"]]
    assert park["D"] == 0.0 and rule["D"] == 1.0
    assert 0.0 <= park["distance"] < rule["distance"] and park["mean_speed"] < rule["mean_speed"]
    assert park["pass_rate"] == 0.0 and rule["pass_rate"] > 0.0


# -- train: the closing evaluation, the kept model's lines, a finished run's resume ------
def test_a_run_shorter_than_eval_every_ends_with_an_evaluation(tmp_path, capsys):
    run = train(tiny_config(tmp_path / "lm", steps=50), env=FakeDLEEnv(REGIONS))
    evals = [json.loads(x) for x in (run / "evals.jsonl").read_text().splitlines()]
    assert [e["step"] for e in evals] == [0, 50]
    assert ckpt.load(run / "best.pt")["step"] == 50  # from that evaluation, not model.pt
    err = capsys.readouterr().err  # progress=False hides the bar, not these lines
    assert "eval @ 0:" in err and "eval @ 50:" in err
    assert "kept best.pt: the evaluation at step 50 (reward " in err
    assert err.count("kept best.pt") == 1  # step 0 is before select_after: not kept

    train(tiny_config(tmp_path / "lm", steps=50), env=FakeDLEEnv(REGIONS), resume=True)
    err = capsys.readouterr().err
    assert "this run is finished (50 of 50 steps)" in err
    assert f"{run / 'best.pt'} (kept at step 50)" in err and str(run / "model.pt") in err


# -- evaluate: the model named, a summary on stderr, the JSON on stdout ------------------
def test_evaluate_prints_json_on_stdout_and_a_summary_on_stderr(tiny_run, road_region, capsys):
    argv = ["evaluate", str(tiny_run), "--regions", str(road_region), "--episodes", "2"]
    assert cli.main([*argv, "--no-progress"]) == 0
    captured = capsys.readouterr()
    result = json.loads(captured.out)
    region = result["regions"][str(road_region)]
    assert result["model_file"] == "best.pt" and result["trained_steps"] == 40
    assert set(region["scripted"]) == {"A keep_lane", "B anticipate", "park"}
    assert region["scripted"]["park"]["D"] == 0.0
    assert region["D"] is None or np.isfinite(region["D"])
    assert {"pass_rate", "distance", "mean_speed"} <= set(region)
    assert sum(region["action_shares"].values()) == pytest.approx(1.0)
    assert set(region["actions_before_crash"]) <= set(crashes.KINDS)
    lines = captured.err.splitlines()
    assert "lm run " in lines[0] and "best.pt, kept at step 40 of 40" in lines[0]
    assert lines[1].startswith("  test_road: return ") and "passes " in lines[1]
    assert "scripted rule" in lines[2] and "parked car" in lines[2]
    written = tiny_run / "evaluation_best_nolocal_test_road.json"
    assert lines[-1] == f"wrote {written}"
    assert json.loads(written.read_text())["regions"][str(road_region)]["D"] == region["D"]


# -- the study's table: one seed judges no interval, the quick preset prints briefly ------
def quick_summary() -> dict:
    from dle_sumo.experiments.study.plan import QUICK, StudyConfig
    from dle_sumo.experiments.study.policies import STUDY as POLICIES
    from dle_sumo.experiments.study.table import safety_checks

    cfg = StudyConfig(**QUICK, pairs=("merge", "tjunction"), quick=True)
    nan = float("nan")

    def row(pair, policy, tested):
        score = {"apr_own": [0.9], "apr_gm": [1.0], "collision_rate": [0.0],
                 "rear_end_rate": [0.0], "mean_reward": [50.0]}  # fmt: skip
        return {"pair": pair, "policy": policy, "trained_on": "1&2", "tested_on": tested,
                "seeds": 1, "per_seed": score, "params": 1000,
                **{k: (v[0], nan) for k, v in score.items()}}  # fmt: skip

    rows = [
        row(pair, policy, tested)
        for pair in cfg.pairs
        for policy in (*POLICIES, "DLE (no local data)")
        for tested in ("1&2", "1", "2")
    ]
    from dataclasses import asdict

    checks = safety_checks(cfg, rows, {})
    return {"config": asdict(cfg), "ci_level": 0.9, "rows": rows, "checks": checks}


def test_one_seed_checks_read_n_a_and_the_quick_table_is_brief():
    from dle_sumo.experiments.study.table import markdown

    summary = quick_summary()
    half_width = [c for c in summary["checks"] if c["check"] == "APR half-width"]
    assert half_width and all(c["ok"] is None for c in half_width)  # not failed: not judged
    full = markdown(summary).splitlines()
    assert full[0].startswith("QUICK PRESET") and "noise" in full[0]
    assert sum("APR half-width" in line and "n/a (1 seed)" in line for line in full) == 6
    brief = markdown(summary, brief="out/results.md").splitlines()
    assert brief[0] == full[0] and len(brief) < 60 and len(full) > len(brief)
    assert brief[-1].startswith("Safety checks: ") and brief[-1].endswith("out/results.md")


# -- evaluate names files and lines by region id, never past a file name's 255 bytes ------
def twin_folders(road_region, tmp_path, ids) -> list[str]:
    """Copies of the test region in folders all called ``x``, with the ids given."""
    import shutil

    folders = []
    for k, region_id in enumerate(ids):
        folder = shutil.copytree(road_region, tmp_path / f"d{k}" / "x")
        manifest = folder / "region.toml"
        manifest.write_text(manifest.read_text().replace('id = "test_road"', f'id = "{region_id}"'))
        folders.append(str(folder))
    return folders


def test_evaluate_names_its_file_and_lines_by_region_id(tiny_run, road_region, tmp_path, capsys):
    folders = twin_folders(road_region, tmp_path, ["road_a", "road_b"])
    argv = ["evaluate", str(tiny_run), "--regions", ",".join(folders), "--episodes", "1"]
    assert cli.main([*argv, "--no-progress", "--no-scripted"]) == 0
    lines = capsys.readouterr().err.splitlines()
    assert [line.split(":")[0] for line in lines[1:3]] == ["  road_a", "  road_b"]
    written = tiny_run / "evaluation_best_nolocal_road_a+road_b.json"
    assert lines[-1] == f"wrote {written}" and written.is_file()
    long = [f"region_{k}_{'y' * 40}" for k in range(3)]  # joined: past MAX_TAGS
    assert cli.main([*argv[:3], ",".join(twin_folders(road_region, tmp_path / "l", long)),
                     "--episodes", "1", "--no-progress", "--no-scripted"]) == 0  # fmt: skip
    written = Path(capsys.readouterr().err.splitlines()[-1].removeprefix("wrote "))
    assert written.is_file() and len(written.name.encode()) <= 160
    assert written.name.startswith(f"evaluation_best_nolocal_{long[0]}+2more-")
