"""The env benchmark runs and reports its figures (no timing is asserted: that is its job)."""

from dle_sumo.experiments.bench.command import bench_env


def test_bench_env_reports_rates_and_ratio(road_region):
    result = bench_env(str(road_region), steps=60, seed=0, highway=None)
    assert result["region"] == "test_road" and result["steps"] == 60
    assert result["env_steps_per_s"] > 0 and result["bare_steps_per_s"] > 0
    expected = result["env_steps_per_s"] / result["bare_steps_per_s"]
    assert abs(result["ratio"] - expected) < 0.01
    # the bare loop's own split: without its resets it can only be faster
    assert result["bare_without_resets_steps_per_s"] > result["bare_steps_per_s"]
    assert result["reset_ms"] > 0 and result["vehicles_mean"] > 1  # the ego and traffic


def test_bench_train_compares_agents_in_one_run(road_region):
    from dle_sumo.experiments.bench.train import compare

    # (the test road has no local-data container, which DLE needs: GM against LM)
    lm, gm = compare(["lm", "gm"], str(road_region), steps=40, rounds=1)
    assert (lm["agent"], gm["agent"]) == ("lm", "gm") and gm["rounds"] == 1
    assert "env_steps_per_s_ratio_to_lm" not in lm
    expected = gm["env_steps_per_s"] / lm["env_steps_per_s"]
    assert abs(gm["env_steps_per_s_ratio_to_lm"] - expected) < 1e-9  # one round: the ratio
    assert gm["decision_latency_ms_p99"] >= gm["decision_latency_ms_median"] > 0
