"""The hidden-style pair study (issue 24): its policy set picked by the pairs' manifests
or ``--policies``, DLE tested with the other region's data, and the context-gap table
(G and the share closed, with their intervals) on constructed per-seed numbers and on a
tiny run of the shipped merge pair."""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from bad_input_sweep import manifest

from dle_sumo import cli
from dle_sumo.errors import DLEError
from dle_sumo.experiments.common.metrics import t_quantile
from dle_sumo.experiments.study import plan
from dle_sumo.experiments.study.execute import check_settings
from dle_sumo.experiments.study.gap import fieller, gap_table, pair_gap
from dle_sumo.experiments.study.plan import StudyConfig, jobs_of, policy_set_name, to_json
from dle_sumo.experiments.study.policies import HIDDEN, STUDY, Policy, gap_policies, registry
from dle_sumo.regions import load_region, regions_of_pair

T90_2 = t_quantile(0.95, 2)  # 3 seeds


def scores(apr, rc, d=(0.9, 0.9, 0.9)) -> dict:
    return {"apr_own": list(apr), "collision_rate": list(rc), "D": list(d)}


# -- the numbers -------------------------------------------------------------------------
def test_fieller_bounds_are_where_the_paired_t_test_turns():
    """At each bound r, the seeds' a_k - r b_k have a mean exactly t standard errors from 0
    (the interval inverts the t test), and the point is the ratio of the means."""
    a, b = np.array([0.03, 0.05, 0.02]), np.array([0.08, 0.10, 0.07])
    found = fieller(a, b, 0.9)
    assert found["value"] == pytest.approx(a.mean() / b.mean())
    lo, hi = found["ci"]
    assert lo < found["value"] < hi
    for r in (lo, hi):
        x = a - r * b
        assert abs(x.mean()) / (x.std(ddof=1) / math.sqrt(3)) == pytest.approx(T90_2)


def test_the_gap_and_the_share_closed_on_known_seeds():
    base = scores([0.80, 0.82, 0.78], [0.10, 0.12, 0.08])
    oracle = scores([0.95, 0.96, 0.94], [0.02, 0.03, 0.01])
    dle = scores([0.87, 0.90, 0.86], [0.06, 0.075, 0.045])  # R_c: half its gap on each seed
    found = pair_gap(base, oracle, {"DLE": dle}, 0.9)
    diffs = np.array([0.15, 0.14, 0.16])
    g = found["gap"]["apr_own"]
    assert g["mean"] == pytest.approx(0.15)
    assert g["half"] == pytest.approx(T90_2 * diffs.std(ddof=1) / math.sqrt(3))
    assert found["gap"]["collision_rate"]["mean"] == pytest.approx(0.08)  # oracle collides less
    assert found["gap"]["D"]["mean"] == pytest.approx(0.0)
    assert found["counts"] is True and found["counted_by"] == ["APR", "R_c"]
    share = found["shares"][0]
    assert share["policy"] == "DLE"
    assert share["apr_own"]["value"] == pytest.approx((0.23 / 3) / 0.15)
    assert share["apr_own"]["ci"][0] < share["apr_own"]["value"] < share["apr_own"]["ci"][1]
    assert share["collision_rate"]["value"] == pytest.approx(0.5)  # sign-free
    assert share["collision_rate"]["ci"] == pytest.approx([0.5, 0.5])  # no spread in the ratio
    assert share["D"]["value"] is None and "includes 0" in share["D"]["why"]  # no D gap


def test_a_gap_whose_interval_holds_0_does_not_count_and_its_share_is_undefined():
    base = scores([0.80, 0.80, 0.80], [0.10, 0.10, 0.10])
    oracle = scores([0.90, 0.78, 0.88], [0.10, 0.11, 0.09])  # APR gap 0.053, t half 0.11
    found = pair_gap(base, oracle, {"DLE": oracle}, 0.9)
    g = found["gap"]["apr_own"]
    assert g["mean"] >= 0.05 and g["lo"] < 0 < g["hi"]
    assert found["counts"] is False and found["counted_by"] == []
    assert found["shares"][0]["apr_own"] == {
        "value": None, "ci": None, "why": "G's 90% interval includes 0"
    }  # fmt: skip


def test_a_clear_gap_below_the_bar_does_not_count_but_five_points_of_rc_do():
    base = scores([0.80, 0.81, 0.79], [0.10, 0.11, 0.12])
    small = scores([0.82, 0.83, 0.81], [0.10, 0.11, 0.12])  # APR +0.02 on every seed
    assert pair_gap(base, small, {}, 0.9)["counts"] is False
    safer = scores([0.82, 0.83, 0.81], [0.04, 0.05, 0.06])  # and 6 points fewer collisions
    found = pair_gap(base, safer, {}, 0.9)
    assert found["counts"] is True and found["counted_by"] == ["R_c"]


def test_a_gap_of_0_gives_an_undefined_share_never_inf_or_nan():
    base = scores([0.80, 0.82, 0.78], [0.10, 0.10, 0.10])
    found = pair_gap(base, base, {"DLE": scores([0.9, 0.9, 0.9], [0.0, 0.0, 0.0])}, 0.9)
    for key in ("apr_own", "collision_rate", "D"):
        assert found["shares"][0][key]["value"] is None
    gap = {"pair": "p", "base": "LM_12", "oracle": "LM_oracle", **found}
    text = "\n".join(gap_table([gap], 0.9))
    assert "undefined (G's 90% interval includes 0)" in text
    assert "inf" not in text and "nan" not in text.lower()
    json.loads(to_json(found))  # strict JSON


def test_one_seed_judges_nothing():
    dle = {"DLE": scores([0.85], [0.05], [0.95])}
    found = pair_gap(scores([0.8], [0.1], [0.9]), scores([0.9], [0.0], [1.0]), dle, 0.9)
    assert found["counts"] is None and found["gap"]["apr_own"]["mean"] == pytest.approx(0.1)
    assert found["shares"][0]["apr_own"]["why"] == "one seed: no interval"
    with pytest.raises(DLEError, match="pairs their runs by seed"):
        pair_gap(scores([0.8, 0.8], [0, 0]), scores([0.9], [0]), {}, 0.9)


# -- the policy set ----------------------------------------------------------------------
def test_the_hidden_plan_holds_the_seven_learned_policies():
    cfg = StudyConfig(pairs=("merge",), seeds=2, out="unused", policies="hidden")
    trained = {}
    for j in jobs_of(cfg):
        if j.kind == "train":
            trained.setdefault(j.policy, set()).add((j.agent, j.train_regions, j.variants))
    both = ("merge_1", "merge_2")
    assert set(trained) == {"LM_1", "LM_2", "LM_12", "LM_oracle", "LM_hist", "GM", "DLE"}
    assert trained["LM_oracle"] == {("oracle", both, ("default",))}
    assert trained["LM_hist"] == {("hist", both, ("default",))}
    assert trained["DLE"] == {("dle", both, ("default", "nolocal", "swapped"))}
    assert trained["LM_1"] == {("lm", ("merge_1",), ("default",))}
    assert sum(j.kind == "train" for j in jobs_of(cfg)) == 7 * 2
    base, oracle, methods = gap_policies(HIDDEN)
    assert (base.name, oracle.name) == ("LM_12", "LM_oracle")
    assert [p.name for p in methods] == ["LM_hist", "DLE"]
    assert gap_policies(STUDY) is None  # the paper set: no gap table
    with pytest.raises(DLEError, match="1 oracles and 0 context-free"):
        gap_policies(registry(Policy("O", "oracle", "k", context="region")))


def test_the_pairs_manifests_pick_the_set_and_the_flag_overrides(monkeypatch):
    shipped = regions_of_pair
    hidden = {"merge": True, "tjunction": False}
    monkeypatch.setattr(
        plan, "regions_of_pair",
        lambda pair: [replace(r, hidden_context=hidden[pair]) for r in shipped(pair)],
    )  # fmt: skip
    assert policy_set_name(StudyConfig(pairs=("merge",))) == "hidden"
    assert policy_set_name(StudyConfig(pairs=("tjunction",))) == "paper"
    with pytest.raises(DLEError, match="hidden: .*merge_1/region.toml.*; paper: .*tjunction_1"):
        policy_set_name(StudyConfig(pairs=("merge", "tjunction")))
    assert policy_set_name(StudyConfig(pairs=("merge", "tjunction"), policies="paper")) == "paper"
    assert policy_set_name(StudyConfig(pairs=("merge",), policies="paper")) == "paper"
    with pytest.raises(DLEError, match="policies must be one of auto, paper, hidden"):
        StudyConfig(policies="oracle")


def test_a_manifest_says_whether_its_context_is_hidden(region_copy):
    assert load_region(region_copy).hidden_context is False
    manifest(region_copy, "hidden_context", "true")
    assert load_region(region_copy).hidden_context is True
    manifest(region_copy, "hidden_context", '"yes"')
    with pytest.raises(DLEError, match="field 'hidden_context' must be bool"):
        load_region(region_copy)
    assert not any(r.hidden_context for p in ("merge", "tjunction") for r in regions_of_pair(p))


def test_a_study_folder_saved_before_the_policy_sets_resumes_as_the_paper_set(tmp_path):
    cfg = StudyConfig(pairs=("merge",), policies="paper", out=str(tmp_path))
    check_settings(tmp_path, cfg)
    with pytest.raises(DLEError, match="policies='paper' \\(now 'hidden'\\)"):
        check_settings(tmp_path, replace(cfg, policies="hidden"))
    settings = json.loads((tmp_path / "study.json").read_text())
    assert settings.pop("policies") == "paper"
    (tmp_path / "study.json").write_text(json.dumps(settings))  # as written before
    check_settings(tmp_path, cfg)
    with pytest.raises(DLEError, match="policies=None \\(now 'hidden'\\)"):
        check_settings(tmp_path, replace(cfg, policies="hidden"))


# -- a tiny hidden study on the shipped merge pair ---------------------------------------
@pytest.mark.slow  # about 2 minutes on 2 busy cores
def test_reproduce_with_the_hidden_set_writes_the_gap_rows(tmp_path, capsys):
    """The quick preset, cut further (its one seed: G without an interval, no share)."""
    out = tmp_path / "hidden"
    argv = ["reproduce", "--quick", "--policies", "hidden", "--pairs", "merge",
            "--steps", "300", "--test-episodes", "2", "--eval-every", "150",
            "--eval-episodes", "1", "--jobs", "2", "--out", str(out), "--no-figures"]  # fmt: skip
    assert cli.main(argv) == 0
    saved = json.loads((out / "results.json").read_text())
    assert saved["config"]["policies"] == "hidden"
    labels = [r["policy"] for r in saved["rows"] if r["tested_on"] == "1&2"]
    assert labels == [*HIDDEN, "DLE (no local data)", "DLE (another region's local data)"]
    [gap] = saved["gaps"]
    assert (gap["pair"], gap["base"], gap["oracle"]) == ("merge", "LM_12", "LM_oracle")
    assert gap["seeds"] == 1
    assert [s["policy"] for s in gap["shares"]] == [
        "LM_hist", "DLE", "DLE (no local data)", "DLE (another region's local data)"
    ]  # fmt: skip
    row = {r["policy"]: r for r in saved["rows"] if r["tested_on"] == "1&2"}
    expected = row["LM_oracle"]["apr_own"][0] - row["LM_12"]["apr_own"][0]
    assert gap["gap"]["apr_own"]["mean"] == pytest.approx(expected)
    assert gap["counts"] is None  # one seed: no interval
    dle = Path(out) / "merge" / "DLE" / "seed_0"
    assert set(json.loads((dle / "test.json").read_text())["tests"]) >= {"swapped", "nolocal"}
    swapped = json.loads((dle / "evaluation_best_local-swapped_merge_1+merge_2.json").read_text())
    assert swapped["local_data_from"] == {"merge_1": "merge_2", "merge_2": "merge_1"}
    text = (out / "results.md").read_text()
    assert "| merge | 1 | " in text  # the gap's row
    assert "| merge | DLE (another region's local data) | undefined" in text  # a share's
    printed = capsys.readouterr().out  # the brief: the rows tested on both regions, the gap
    assert "Context gap G = LM_oracle - LM_12" in printed and len(printed.splitlines()) < 60
    assert "| merge | LM_1 | 1 | 1 |" in text and "| merge | LM_1 | 1 | 1 |" not in printed
