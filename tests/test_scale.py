"""The scaling study: its plan (nested training regions, held-out ones no policy trains
on, budgets that grow with n_s; LM_oracle and pinned held-out values on a family with a
latent field only), another region's local data laid onto a road, the table's
normalisations and its latent rows, and (slow) the quick preset end to end and resumed."""

from __future__ import annotations

import json
import subprocess
import sys
from dataclasses import asdict
from pathlib import Path

import numpy as np
import pytest

from dle_sumo import spec
from dle_sumo.errors import DLEError
from dle_sumo.experiments.study.policies import SCALE, the_reference
from dle_sumo.experiments.study.scale_plan import (
    SCALE_QUICK,
    ScaleConfig,
    eval_episodes_for,
    jobs_of_scale,
    region_folders,
    steps_for,
    swapped,
)
from dle_sumo.experiments.study.scale_table import markdown_scale, summarise_scale
from dle_sumo.local.features import load_node_features, transfer_node_features
from dle_sumo.regions import load_region
from dle_sumo.road.lane_graph import build_lane_graph

STATS = slice(spec.NODE_GEOMETRY, spec.NODE_FEATURES - 1)
OWN = the_reference(SCALE, "own").name  # LM_own


def test_plan_trains_on_nested_regions_and_never_on_the_held_out_ones(tmp_path):
    cfg = ScaleConfig(out=str(tmp_path))
    train, held = region_folders(cfg)
    assert len(train) == 8 and len(held) == 2 and not set(train) & set(held)
    jobs = jobs_of_scale(cfg)
    assert len({j.dir for j in jobs}) == len(jobs)
    scripted = [j for j in jobs if j.kind == "scripted"]  # D's references, one per region
    assert sorted(r for j in scripted for r in j.regions) == sorted(train + held)
    jobs = [j for j in jobs if j.kind == "train"]
    assert len(jobs) == 3 * 3 * 3 + 2 * 3
    for job in jobs:
        if job.policy == OWN:
            assert job.train_regions == job.regions == job.held_out
            assert job.train_regions[0] in held
            continue
        n = job.n_s
        assert list(job.train_regions) == train[:n]  # n_s = 4 adds regions to n_s = 2's
        assert list(job.regions) == train[:n] + held and list(job.held_out) == held
        assert job.steps == steps_for(cfg, n)
        assert job.eval_episodes == eval_episodes_for(cfg, n)
    budgets = [steps_for(cfg, n) for n in (1, 2, 4, 8)]
    assert budgets == sorted(budgets) and len(set(budgets)) == 4
    assert [eval_episodes_for(cfg, n) for n in (2, 4, 8)] == [20, 10, 5]


def test_each_held_out_region_gets_another_ones_data():
    assert swapped(["a", "b"]) == {"a": "b", "b": "a"}
    assert swapped(["a", "b", "c"]) == {"a": "b", "b": "c", "c": "a"}
    assert swapped(["a"]) == {}


@pytest.mark.parametrize(
    "field, value",
    [("n_s", ()), ("n_s", (2, 2)), ("n_s", (0, 2)), ("held_out", 0), ("seeds", 0),
     ("family", "roundabout"), ("collect_seconds", float("nan"))],
)  # fmt: skip
def test_bad_scale_settings_are_refused_in_one_line(field, value):
    with pytest.raises(DLEError) as err:
        ScaleConfig(**{field: value})
    assert "\n" not in str(err.value) and field in str(err.value)


def test_n_s_flag_parses_numbers_and_refuses_others(tmp_path):
    from dle_sumo.cli import build_parser

    argv = ["scale", "--n-s", "2,4", "--out", str(tmp_path)]
    parser, _ = build_parser(argv)
    assert parser.parse_args(argv).n_s == (2, 4)
    bad = subprocess.run(
        [sys.executable, "-m", "dle_sumo.cli", "scale", "--n-s", "2,x"],
        capture_output=True, text=True,
    )  # fmt: skip
    assert bad.returncode == 2 and "--n-s" in bad.stderr and "'x'" in bad.stderr


def test_a_region_laid_onto_itself_is_unchanged():
    region = load_region("merge_1")
    graph = build_lane_graph(region.net_file)
    own = load_node_features(region, graph)
    stats, valid = transfer_node_features(graph, own, graph)
    np.testing.assert_array_equal(stats, own[0])
    np.testing.assert_array_equal(valid, own[1])


def test_another_region_laid_on_by_lane_id_and_nothing_where_lanes_differ():
    merge_1, merge_2 = load_region("merge_1"), load_region("merge_2")
    g1, g2 = build_lane_graph(merge_1.net_file), build_lane_graph(merge_2.net_file)
    data_2 = load_node_features(merge_2, g2)
    stats, valid = transfer_node_features(g2, data_2, g1)
    assert stats.shape == (g1.n_nodes, data_2[0].shape[1]) and valid.shape == (g1.n_nodes,)
    assert valid.sum() > 0.5 * g1.n_nodes
    assert not np.array_equal(stats, load_node_features(merge_1, g1)[0])  # other drivers
    tj = load_region("tjunction_1")  # another family: no lane id in common with merge_1
    g_tj = build_lane_graph(tj.net_file)
    common = set(g_tj.lane_ids) & set(g1.lane_ids)
    _, valid_tj = transfer_node_features(g_tj, load_node_features(tj, g_tj), g1)
    on_common = np.isin(np.array(g1.lane_ids)[g1.lane], list(common))
    assert (valid_tj[~on_common] == 0).all()


def test_env_gives_another_regions_data_on_request():
    from dle_sumo.env.dle_env import DLESumoEnv

    env = DLESumoEnv(["merge_1", "merge_2"])
    try:
        options = {"region": "merge_1", "local_data": True}
        own, _ = env.reset(seed=3, options=options)
        same, _ = env.reset(seed=3, options={**options, "local_data_from": "merge_1"})
        other, _ = env.reset(seed=3, options={**options, "local_data_from": "merge_2"})
        with pytest.raises(DLEError, match="not one of this env's"):
            env.reset(seed=3, options={**options, "local_data_from": "tjunction_1"})
    finally:
        env.close()
    np.testing.assert_array_equal(own["nodes"], same["nodes"])
    geometry = slice(0, spec.NODE_GEOMETRY)
    np.testing.assert_array_equal(own["nodes"][:, geometry], other["nodes"][:, geometry])
    assert not np.array_equal(own["nodes"][:, STATS], other["nodes"][:, STATS])


def _fake_results(cfg: ScaleConfig) -> list[dict]:
    """Runs whose mean reward is known: GM 50 everywhere, DLE 55, LM_all 45, LM_oracle 60;
    LM_own 40."""
    train, held = region_folders(cfg)
    reward = {"GM": 50.0, "DLE": 55.0, "LM_all": 45.0, "LM_oracle": 60.0, OWN: 40.0}
    results = []
    for job in (j for j in jobs_of_scale(cfg) if j.kind == "train"):

        def test(regions, r=reward[job.policy], seed=job.seed):
            return {g: {"mean_reward": r + seed, "collision_rate": 0.01 * seed,
                        "rear_end_rate": 0.0, "crashes": {"rear_end": {"main": seed}}}
                    for g in regions}  # fmt: skip

        tests = {"default": test(job.regions)}
        if job.policy == "DLE":
            tests["nolocal"] = test(held, r=30.0)
            tests["swapped"] = test(held, r=35.0)
        results.append({**asdict(job), "params": 10 * job.n_s if job.policy == "GM" else 10,
                        "tests": tests, "best_step": job.steps, "wall_s": 1.0,
                        "curve": {"late_mean": 50.0, "late_change": 0.1}})  # fmt: skip
    return results


def test_table_normalises_by_gm_on_training_and_own_lm_on_held_out(tmp_path):
    cfg = ScaleConfig(n_s=(2, 4), held_out=2, seeds=3, out=str(tmp_path))
    train, held = region_folders(cfg)
    positions = {g: (float(i), 0.0) for i, g in enumerate(train + held)}
    summary = summarise_scale(cfg, _fake_results(cfg), positions)

    def row(n, policy, tested, variant="default"):
        return next(r for r in summary["rows"] if r["n_s"] == n and r["policy"] == policy
                    and r["tested"] == tested and r["variant"] == variant)  # fmt: skip

    # GM's seeds average 51 (50 + 0, 1, 2): seed k of DLE scores (55 + k) / 51
    assert row(2, "GM", "training")["per_seed"]["apr"] == pytest.approx([50 / 51, 1, 52 / 51])
    assert row(4, "DLE", "training")["per_seed"]["apr"] == pytest.approx(
        [55 / 51, 56 / 51, 57 / 51]
    )
    assert row(2, "DLE", "held-out")["apr"][0] == pytest.approx(56 / 41)
    assert row(2, "DLE", "held-out", "swapped")["apr"][0] == pytest.approx(36 / 41)
    assert row(4, "GM", "held-out")["params"] == 40
    assert row(2, "LM_all", "training")["crashes"] == {"rear_end": {"main": 2 * 3}}
    # GM drives a held-out region with its nearest training region's expert
    last = Path(train[3]).name
    assert summary["gm_fallback"]["4"][Path(held[0]).name]["expert"] == last
    text = markdown_scale(summary)
    assert "another held-out region's local data" in text and "| 4 | GM | 40 |" in text
    assert row(2, "DLE", "held-out")["D"][0] != row(2, "DLE", "held-out")["D"][0]  # no refs


def test_d_in_the_scale_tables_comes_from_each_regions_scripted_references(tmp_path):
    """The rules and a parked car per region (the scripted jobs): D = (G - G_park) /
    (G_rule - G_park), pooled over the tested regions as APR is."""
    cfg = ScaleConfig(n_s=(2,), held_out=2, seeds=3, out=str(tmp_path))
    train, held = region_folders(cfg)

    def rule(g):
        return {"mean_return": g, "collision_rate": 0.0, "crashes": {}, "episodes": 50}

    # keyed by region id, as run_scripted writes them (a generated region's id is its
    # folder's name); the held-out regions' references differ from each other
    scripted = [{"pair": Path(g).name, "policy": "scripted", "regions": {
        Path(g).name: {"policies": {"A": rule(60.0), "B": rule(55.0)}, "park": rule(park)}}}
        for g, park in zip(train[:2] + held, (10.0, 10.0, 10.0, 30.0), strict=True)]  # fmt: skip
    positions = {g: (float(i), 0.0) for i, g in enumerate(train + held)}
    summary = summarise_scale(cfg, _fake_results(cfg) + scripted, positions)
    dle = next(r for r in summary["rows"] if r["n_s"] == 2 and r["policy"] == "DLE"
               and r["tested"] == "held-out" and r["variant"] == "default")  # fmt: skip
    # seed k scores 55 + k on both held-out regions: pooled (110 + 2k - 40) / (120 - 40)
    assert dle["per_seed"]["D"] == pytest.approx([(70 + 2 * k) / 80 for k in range(3)])
    assert "| D | speed | distance (m) | passes |" in markdown_scale(summary)


def test_a_latent_family_adds_lm_oracle_and_pins_the_held_out_values(tmp_path):
    """tjunction_hidden: LM_oracle (told the true parameter) beside DLE, GM and LM_all at
    every n_s, the held-out regions made with held_out_latent; the families without a
    latent field keep their plan (the merge plan's count is pinned above)."""
    from dle_sumo.experiments.scale import generate_config

    cfg = ScaleConfig(family="tjunction_hidden", n_s=(4, 8), out=str(tmp_path))
    train, held = region_folders(cfg)
    jobs = [j for j in jobs_of_scale(cfg) if j.kind == "train"]
    oracle = [j for j in jobs if j.policy == "LM_oracle"]
    assert sorted((j.n_s, j.seed) for j in oracle) == [(n, s) for n in (4, 8) for s in range(3)]
    for job in oracle:
        assert job.agent == "latent_oracle" and list(job.train_regions) == train[: job.n_s]
        assert list(job.held_out) == held and job.variants == ("default",)
    assert len(jobs) == 4 * 2 * 3 + 2 * 3
    assert generate_config(cfg).latent_last == (0.3, 0.9)
    assert SCALE["LM_oracle"].oracle
    for family in ("merge", "tjunction"):
        plain = ScaleConfig(family=family, out=str(tmp_path))
        assert generate_config(plain).latent_last == ()
        assert "LM_oracle" not in {j.policy for j in jobs_of_scale(plain)}


@pytest.mark.parametrize(
    "values, part",
    [((0.3,), "one value per held-out region"), ((0.3, 1.2), "in [0, 1]"),
     ((float("nan"), 0.9), "finite")],
)  # fmt: skip
def test_bad_held_out_latent_values_are_refused_in_one_line(values, part):
    with pytest.raises(DLEError) as err:
        ScaleConfig(family="tjunction_hidden", held_out_latent=values)
    assert "\n" not in str(err.value) and "held_out_latent" in str(err.value)
    assert part in str(err.value)


def test_held_out_latent_on_the_command_line_and_in_a_study_saved_before_it(tmp_path, capsys):
    """--held-out-latent parses a list and refuses NaN; a study folder written before the
    field existed resumes (its old value is the default); a family without a latent field
    refuses any other value (it would pin nothing, yet make a resumed study differ)."""
    from dle_sumo.cli import build_parser
    from dle_sumo.experiments.study.execute import check_settings

    argv = ["scale", "--family", "tjunction_hidden", "--held-out-latent", "0.2,0.8"]
    parser, _ = build_parser(argv)
    assert parser.parse_args(argv).held_out_latent == (0.2, 0.8)
    with pytest.raises(SystemExit):
        parser.parse_args([*argv[:-1], "0.2,nan"])
    assert "--held-out-latent: must be finite, got 'nan'" in capsys.readouterr().err
    cfg = ScaleConfig(out=str(tmp_path))
    check_settings(tmp_path, cfg)  # writes study.json
    saved = json.loads((tmp_path / "study.json").read_text())
    del saved["held_out_latent"]
    (tmp_path / "study.json").write_text(json.dumps(saved))
    check_settings(tmp_path, cfg)
    with pytest.raises(DLEError, match="held_out_latent = .* has no latent field"):
        ScaleConfig(out=str(tmp_path), held_out_latent=(0.1, 0.2))  # merge: nothing to pin


def _latent_summary(cfg: ScaleConfig) -> dict:
    train, held = region_folders(cfg)
    positions = {g: (float(i), 0.0) for i, g in enumerate(train + held)}
    latents = dict(zip(train + held, (0.5, 0.1, 0.4, 0.2, 0.3, 0.9), strict=True))
    return summarise_scale(cfg, _fake_results(cfg), positions, latents)


def test_the_latent_table_scores_each_region_against_its_latent_value(tmp_path):
    cfg = ScaleConfig(family="tjunction_hidden", n_s=(2, 4), seeds=3, out=str(tmp_path))
    train, held = (list(map(lambda g: Path(g).name, f)) for f in region_folders(cfg))
    summary = _latent_summary(cfg)
    table = summary["latent"]
    assert table["field"] == "pull_out_prob"

    def rows(n, policy):
        return [r for r in table["rows"] if r["n_s"] == n and r["policy"] == policy]

    oracle = rows(4, "LM_oracle")  # by latent value: training regions and held-out ones
    assert [r["latent"] for r in oracle] == [0.1, 0.2, 0.3, 0.4, 0.5, 0.9]
    assert [r["region"] for r in oracle] == [train[1], train[3], held[0], train[2], train[0],
                                             held[1]]  # fmt: skip
    by_region = {r["region"]: r for r in oracle}
    assert by_region[train[0]]["tested"] == "training" and by_region[held[1]]["tested"] == (
        "held-out"
    )
    # seed k scores 60 + k; GM's seeds average 51 on a training region, LM_own's 41 held out
    assert by_region[train[0]]["per_seed"]["apr"] == pytest.approx([60 / 51, 61 / 51, 62 / 51])
    assert by_region[held[1]]["apr"][0] == pytest.approx(61 / 41)
    assert by_region[held[1]]["collision_rate"][0] == pytest.approx(0.01)
    assert len(rows(2, "DLE")) == 2 + 2  # n_s = 2: its two training regions, the held-out
    assert [r["latent"] for r in rows(None, OWN)] == [0.3, 0.9]
    text = markdown_scale(summary)
    assert "| n_s | policy | region | tested on | pull_out_prob | APR | R_c | D |" in text
    assert f"| 4 | LM_oracle | {held[1]} | held-out | 0.9 | 1.49 ±" in text
    assert "held-out regions' pull_out_prob: 0.3, 0.9" in text
    assert "the region's true behaviour probabilities" in text  # the zero-shot table's LM_oracle
    plain = ScaleConfig(n_s=(2, 4), seeds=3, out=str(tmp_path))
    positions = {g: (float(i), 0.0) for i, g in enumerate(sum(region_folders(plain), []))}
    merge = summarise_scale(plain, _fake_results(plain), positions)
    assert "latent" not in merge and "pull_out_prob" not in markdown_scale(merge)
    assert "LM_oracle" not in {r["policy"] for r in merge["rows"]}


def test_the_latent_figure_is_drawn_only_from_results_with_a_latent_table(tmp_path):
    from dle_sumo.experiments.study.plan import to_json

    cfg = ScaleConfig(family="tjunction_hidden", n_s=(2, 4), seeds=3, out=str(tmp_path))
    plain = ScaleConfig(n_s=(2, 4), seeds=3, out=str(tmp_path))
    positions = {g: (float(i), 0.0) for i, g in enumerate(sum(region_folders(plain), []))}
    script = Path(__file__).resolve().parents[1] / "analysis" / "plot_scale.py"
    for name, summary in (
        ("latent", _latent_summary(cfg)),
        ("merge", summarise_scale(plain, _fake_results(plain), positions)),
    ):
        folder = tmp_path / name
        folder.mkdir()
        (folder / "results.json").write_text(to_json(summary))
        done = subprocess.run([sys.executable, str(script), str(folder)], capture_output=True,
                              text=True, timeout=120)  # fmt: skip
        assert done.returncode == 0, done.stderr[-2000:]
        assert (folder / "figures" / "scale_apr_rc.png").is_file()
        assert (folder / "figures" / "latent.png").is_file() == (name == "latent")


@pytest.mark.slow
def test_quick_scale_study_runs_and_resumes_to_the_same_table(tmp_path):
    out = tmp_path / "scale"
    command = [sys.executable, "-m", "dle_sumo.cli", "scale", "--quick", "--out", str(out)]
    first = subprocess.run(command, capture_output=True, text=True, timeout=900)
    assert first.returncode == 0, first.stderr[-2000:]
    table = (out / "results.md").read_text()
    summary = json.loads((out / "results.json").read_text())
    cfg = ScaleConfig(**SCALE_QUICK, out=str(out))
    assert {r["variant"] for r in summary["rows"]} == {"default", "nolocal", "swapped"}
    assert {r["n_s"] for r in summary["rows"]} == {None, *cfg.n_s}
    regions = sorted(p.name for p in (out / "regions").iterdir() if p.is_dir())
    assert len(regions) == max(cfg.n_s) + cfg.held_out
    # D from the scripted jobs' references, on every row (the rules beat a parked car)
    assert all(r["D"][0] is not None for r in summary["rows"] if r["variant"] == "default")
    (out / "results.md").unlink()
    again = subprocess.run(command, capture_output=True, text=True, timeout=900)
    assert again.returncode == 0, again.stderr[-2000:]
    assert (out / "results.md").read_text() == table  # every run reused
    changed = [*command, "--seeds", "2"]
    refused = subprocess.run(changed, capture_output=True, text=True, timeout=300)
    assert refused.returncode == 2 and "other settings" in refused.stderr
