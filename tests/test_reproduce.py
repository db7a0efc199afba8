"""The whole study pipeline on a tiny budget: train, evaluate, table, figures."""

import json
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import matplotlib.image
import numpy as np
import pytest

from dle_sumo.env import crashes
from dle_sumo.errors import DLEError
from dle_sumo.experiments.reproduce import reproduce
from dle_sumo.experiments.study.plan import StudyConfig
from dle_sumo.experiments.study.plan import to_json as _json
from dle_sumo.experiments.study.policies import STUDY as POLICIES
from dle_sumo.experiments.study.table import markdown

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    out = tmp_path_factory.mktemp("study")
    cfg = StudyConfig(
        pairs=("merge",), seeds=1, steps=300, test_episodes=2, eval_every=150,
        eval_episodes=1, out=str(out), jobs=2,
    )  # fmt: skip
    return cfg, reproduce(cfg)


def test_table_is_written_and_well_formed(study):
    cfg, summary = study
    out = Path(cfg.out)
    saved = json.loads((out / "results.json").read_text())
    assert saved["rows"] == json.loads(_json(summary["rows"]))  # strict JSON: NaN -> null
    policies = {row["policy"] for row in saved["rows"]}
    assert policies == {*POLICIES, "DLE (no local data)"}
    assert len(saved["rows"]) == 3 * (len(POLICIES) + 1)  # tested on 1&2, on 1, on 2
    for row in saved["rows"]:
        assert 0.0 <= row["collision_rate"][0] <= 1.0
    gm = next(r for r in saved["rows"] if r["policy"] == "GM")
    lm = next(r for r in saved["rows"] if r["policy"] == "LM_12")
    dle = next(r for r in saved["rows"] if r["policy"] == "DLE")
    assert gm["params"] == 2 * lm["params"] and dle["params"] == lm["params"]
    text = (out / "results.md").read_text()
    assert text == markdown(saved)
    lines = [line for line in text.splitlines() if line.startswith("| merge")]
    by_width: dict[int, list[str]] = {}
    for line in lines:
        by_width.setdefault(line.count("|"), []).append(line)
    # the main table (14 columns), the scripted references (9: two rules and the parked
    # car per region), the crash taxonomy (5 + one per kind), the checks (7), the curves' end (5)
    assert len(by_width[15]) == len(saved["rows"])
    assert len(by_width[10]) == 2 * 3
    assert len(by_width[6 + len(crashes.KINDS)]) == len(saved["taxonomy"])
    assert len(by_width[6]) == len(saved["curves"]) == len(POLICIES)
    assert len(by_width[8]) == len(
        {(c["policy"], c["tested_on"], c["check"]) for c in saved["checks"]}
    )
    assert sum(len(v) for v in by_width.values()) == len(lines)
    # the taxonomy: every tested policy on each region, plus the two scripted policies
    assert len(saved["taxonomy"]) == 2 * (len(POLICIES) + 1 + 2)
    for row in saved["taxonomy"]:
        total = sum(sum(v.values()) for v in row["crashes"].values())
        assert 0 <= total <= row["episodes"]
    for row in saved["curves"]:
        run = Path(cfg.out) / "merge" / row["policy"] / "seed_0" / "evals.jsonl"
        rewards = [json.loads(line)["mean_reward"] for line in run.read_text().splitlines()]
        q = max(1, len(rewards) // 4)
        assert row["late_mean"][0] == pytest.approx(np.mean(rewards[-q:]))
    # the final weights are tested, and nothing beside them
    lm1 = next(r for r in saved["rows"] if r["policy"] == "LM_1" and r["tested_on"] == "1")
    assert "final" not in lm1
    # D from the run's own test return and the scripted references on the same seeds
    test = json.loads((out / "merge" / "LM_1" / "seed_0" / "test.json").read_text())
    assert test["best_step"] >= cfg.steps and set(test["tests"]) == {"default"}
    refs = json.loads((out / "merge" / "scripted.json").read_text())["regions"]["merge_1"]
    g_rule = max(p["mean_return"] for p in refs["policies"].values())
    g, g_park = test["tests"]["default"]["merge_1"]["mean_reward"], refs["park"]["mean_return"]
    assert lm1["D"][0] == pytest.approx((g - g_park) / (g_rule - g_park))
    assert lm1["mean_speed"][0] == test["tests"]["default"]["merge_1"]["mean_speed"] >= 0
    checks = {c["check"] for c in saved["checks"] if c["policy"] == "LM_1"}
    assert {"D", "D pooled", "R_c vs the better rule", "R_c pooled vs the better rule"} <= checks


def test_a_study_of_the_selected_weights_tests_the_final_ones_beside_them(tmp_path):
    """``test_weights = "best"``: best.pt from the selecting evaluations is the tested
    policy, and the final weights' scores are the table's last two columns."""
    cfg = StudyConfig(
        pairs=("merge",), seeds=1, steps=300, test_episodes=2, eval_every=100,
        eval_episodes=1, select_episodes=2, test_weights="best", out=str(tmp_path), jobs=2,
    )  # fmt: skip
    summary = reproduce(cfg)
    lm1 = next(r for r in summary["rows"] if r["policy"] == "LM_1" and r["tested_on"] == "1")
    assert set(lm1["final"]) >= {"apr_own", "collision_rate", "rear_end_rate", "D"}
    test = json.loads((tmp_path / "merge" / "LM_1" / "seed_0" / "test.json").read_text())
    assert {"default", "final"} <= set(test["tests"])
    evals = [json.loads(line) for line in (tmp_path / "merge" / "LM_1" / "seed_0" /
             "evals.jsonl").read_text().splitlines()]  # fmt: skip
    kept = [e for e in evals if e["step"] >= 150]  # from half the run on: 2 episodes
    assert kept and all(e["regions"]["merge_1"]["episodes"] == 2 for e in kept)
    assert test["best_step"] in {e["step"] for e in kept}
    header = next(line for line in markdown(summary).splitlines() if line.startswith("| pair"))
    assert header.endswith("| final weights: APR (own) | final weights: R_c |")


def test_selecting_episodes_without_testing_best_pt_are_refused():
    with pytest.raises(DLEError, match="select_episodes 40 picks best.pt"):
        StudyConfig(select_episodes=40)
    assert StudyConfig(select_episodes=40, test_weights="best").select_episodes == 40


def test_driving_checks_hold_the_own_region_models_to_the_rule():
    """D per seed (bar 0.85) and pooled (0.95) and R_c against the better rule's + 2
    points: constructed scripted references and runs with known answers."""
    from dle_sumo.experiments.study.table import references, summarise

    cfg = StudyConfig(pairs=("merge",), seeds=2)

    def summary(g, rc=0.0):
        return {"mean_reward": g, "collision_rate": rc, "rear_end_rate": 0.0, "crashes": {},
                "mean_speed": 10.0, "distance": 500.0, "pass_rate": 1.0}  # fmt: skip

    def run(policy, seed, g1, g2, rc=0.0):
        t = {"merge_1": summary(g1, rc), "merge_2": summary(g2, rc)}
        return {"pair": "merge", "policy": policy, "seed": seed, "params": 1,
                "train_regions": ["merge_1"], "tests": {"default": t, "final": t, "nolocal": t},
                "curve": {"late_mean": 1.0, "late_change": 0.0}}  # fmt: skip

    def rule(g, rc):
        return {"mean_return": g, "collision_rate": rc, "crashes": {}, "episodes": 100}

    scripted = {"pair": "merge", "policy": "scripted", "regions": {
        "merge_1": {"policies": {"A": rule(50.0, 0.02), "B": rule(40.0, 0.0)},
                    "park": rule(10.0, 0.0)},
        "merge_2": {"policies": {"A": rule(30.0, 0.02), "B": rule(40.0, 0.0)},
                    "park": rule(20.0, 0.0)},
    }}  # fmt: skip
    assert references(scripted, ["merge_1"])["merge_1"]["rule_name"] == "A"
    assert references(scripted, ["merge_2"])["merge_2"]["rule_name"] == "B"
    # LM_1: D 0.95 and 0.80 (pooled 0.875 fails, the second seed fails), R_c 1 % and 5 %
    # (bar 2 + 2: the second seed fails, pooled 3 % passes); LM_2: D 1.0 twice, R_c 5 %
    # (bar 0 + 2: fails, per seed and pooled)
    results = [run("LM_1", 0, 48.0, 0.0, 0.01), run("LM_1", 1, 42.0, 0.0, 0.05),
               run("LM_2", 0, 0.0, 40.0, 0.05), run("LM_2", 1, 0.0, 40.0, 0.05)]  # fmt: skip
    for policy in ("LM_12", "GM", "DLE"):
        results += [run(policy, 0, 45.0, 45.0), run(policy, 1, 45.0, 45.0)]
    summary_ = summarise(cfg, [*results, scripted])
    got = {(c["policy"], c["check"], c["seed"]): c for c in summary_["checks"]}
    assert got[("LM_1", "D", 0)]["value"] == pytest.approx(0.95) and got[("LM_1", "D", 0)]["ok"]
    assert got[("LM_1", "D", 1)]["value"] == pytest.approx(0.8) and not got[("LM_1", "D", 1)]["ok"]
    assert not got[("LM_1", "D pooled", None)]["ok"]
    assert got[("LM_1", "D pooled", None)]["value"] == pytest.approx(0.875)
    assert got[("LM_1", "R_c vs the better rule", 0)]["ok"]
    assert not got[("LM_1", "R_c vs the better rule", 1)]["ok"]
    pooled = got[("LM_1", "R_c pooled vs the better rule", None)]
    assert pooled["ok"] and pooled["value"] == pytest.approx(0.03)
    assert got[("LM_2", "D pooled", None)]["ok"]
    assert not got[("LM_2", "R_c vs the better rule", 1)]["ok"]
    assert not got[("LM_2", "R_c pooled vs the better rule", None)]["ok"]
    assert "| merge | LM_1 | 1 | R_c pooled vs the better rule | 3.0% | <= 4.0% | 1/1 |" in (
        markdown(summary_)
    )
    row = next(r for r in summary_["rows"] if r["policy"] == "GM" and r["tested_on"] == "1&2")
    # pooled over the regions as APR is: (45 + 45 - 30) / (50 + 40 - 30), not the mean of
    # the regions' D (0.875 and 2.5)
    assert row["D"][0] == pytest.approx(60 / 60)
    assert "| merge | merge_1 | park | 10.00" in markdown(summary_)


def test_safety_checks_hold_the_learners_to_the_scripted_bar():
    """Per seed, against the safer scripted policy's rate + 3 points: a constructed table
    with known answers."""
    from dle_sumo.experiments.study.table import safety_checks

    cfg = StudyConfig(pairs=("merge",))

    def row(policy, tested, rc, rear, apr_own, half=0.05):
        return {"pair": "merge", "policy": policy, "tested_on": tested,
                "per_seed": {"collision_rate": rc, "rear_end_rate": rear, "apr_own": apr_own},
                "apr_own": (0.95, half)}  # fmt: skip

    rows = [
        row("LM_1", "1", [0.0, 0.04], [0.0, 0.0], [1.0, 0.95]),
        row("LM_2", "2", [0.05, 0.06], [0.01, 0.02], [0.89, 1.0]),
        row("GM", "1", [0.03, 0.0], [0.0, 0.0], [1.0, 1.0]),
        row("GM", "2", [0.0, 0.0], [0.0, 0.0], [1.0, 1.0]),
        *(row(p, "1&2", [0.0, 0.0], [0.0, 0.0], [0.95, 0.91], half)
          for p, half in (("LM_12", 0.06), ("GM", 0.07), ("DLE", float("nan")))),
    ]  # fmt: skip
    scripted = {"merge": {"regions": {
        "merge_1": {"policies": {"A": {"collision_rate": 0.02}, "B": {"collision_rate": 0.0}}},
        "merge_2": {"policies": {"A": {"collision_rate": 0.02}, "B": {"collision_rate": 0.04}}},
    }}}  # fmt: skip
    got = {(c["policy"], c["tested_on"], c["check"], c["seed"]): c["ok"]
           for c in safety_checks(cfg, rows, scripted)}  # fmt: skip
    assert got[("LM_1", "1", "R_c", 0)] and not got[("LM_1", "1", "R_c", 1)]  # bar 0 + 3
    assert got[("LM_2", "2", "R_c", 0)] and not got[("LM_2", "2", "R_c", 1)]  # bar 2 + 3
    assert got[("GM", "1", "R_c", 0)] and got[("GM", "1", "R_c", 1)]
    assert got[("LM_2", "2", "rear-end rate", 0)] and not got[("LM_2", "2", "rear-end rate", 1)]
    assert not got[("LM_2", "2", "own-region APR", 0)] and got[("LM_2", "2", "own-region APR", 1)]
    assert got[("LM_12", "1&2", "APR half-width", None)]
    assert not got[("GM", "1&2", "APR half-width", None)]
    assert not got[("DLE", "1&2", "APR half-width", None)]  # no interval: not passed


def test_runs_are_reused_on_a_second_call(study):
    cfg, _ = study
    marks = sorted(Path(cfg.out).glob("merge/*/seed_0/test.json"))
    assert len(marks) == len(POLICIES)
    before = {p: p.stat().st_mtime_ns for p in marks}
    reproduce(cfg)
    assert {p: p.stat().st_mtime_ns for p in marks} == before


def test_a_run_recorded_without_its_curve_end_gets_it_on_reuse(study):
    cfg, _ = study
    done = Path(cfg.out) / "merge" / "GM" / "seed_0" / "test.json"
    result = json.loads(done.read_text())
    expected = result.pop("curve")
    done.write_text(json.dumps(result))  # as an older version wrote it
    summary = reproduce(cfg)
    assert json.loads(done.read_text())["curve"] == expected
    assert any(row["policy"] == "GM" for row in summary["curves"])


def test_a_study_folder_from_before_the_policy_sets_resumes_and_tabulates(study):
    """Settings and results written before ``policies`` existed: Table II's set, the runs
    reused, the same tables and no context gap (the paper set has no oracle)."""
    cfg, _ = study
    out = Path(cfg.out)
    table = (out / "results.md").read_text()
    saved = json.loads((out / "results.json").read_text())
    assert saved["config"].pop("policies") == "paper" and "gaps" not in saved
    assert markdown(saved) == table
    settings = json.loads((out / "study.json").read_text())
    settings.pop("policies")
    (out / "study.json").write_text(json.dumps(settings))
    marks = {p: p.stat().st_mtime_ns for p in out.glob("merge/*/seed_0/test.json")}
    summary = reproduce(cfg)
    assert {p: p.stat().st_mtime_ns for p in marks} == marks
    assert markdown(summary) == table == (out / "results.md").read_text()


def test_a_study_folder_with_other_learner_settings_is_refused(study, tmp_path):
    cfg, _ = study
    other = tmp_path / "other"
    other.mkdir()
    settings = json.loads((Path(cfg.out) / "study.json").read_text())
    settings["agent_config"]["train_every"] += 1
    (other / "study.json").write_text(json.dumps(settings))
    with pytest.raises(DLEError, match="train_every|agent_config"):
        reproduce(replace(cfg, out=str(other)))


def test_figures_are_drawn_from_the_written_results(study):
    cfg, _ = study
    done = subprocess.run(
        [sys.executable, str(ROOT / "analysis" / "make_figures.py"), cfg.out],
        capture_output=True, text=True,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    figures = Path(cfg.out) / "figures"
    for name in (
        "training_curves",
        "results_table",
        "driving",
        "params_vs_regions",
        "case_study_merge",
    ):
        png = matplotlib.image.imread(figures / f"{name}.png")
        assert png.shape[0] > 100 and png.shape[1] > 100 and png.std() > 0
        assert (figures / f"{name}.pdf").read_bytes().startswith(b"%PDF")
