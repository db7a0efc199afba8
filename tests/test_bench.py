"""The env benchmark runs and reports its figures (no timing is asserted: that is its job)."""

from dle_sumo.experiments.bench import bench_env


def test_bench_env_reports_rates_and_ratio(road_region):
    result = bench_env(str(road_region), steps=60, seed=0, highway=None)
    assert result["region"] == "test_road" and result["steps"] == 60
    assert result["env_steps_per_s"] > 0 and result["bare_steps_per_s"] > 0
    expected = result["env_steps_per_s"] / result["bare_steps_per_s"]
    assert abs(result["ratio"] - expected) < 0.01
    # the bare loop's own split: without its resets it can only be faster
    assert result["bare_without_resets_steps_per_s"] > result["bare_steps_per_s"]
    assert result["reset_ms"] > 0 and result["vehicles_mean"] > 1  # the ego and traffic
