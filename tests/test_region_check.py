"""The regions of each pair call for different driving: the scripted policies' ranking flips.

Paired, seeded episodes (seeds 0..N-1) make these checks deterministic for one SUMO build.
"""

from __future__ import annotations

import argparse

import pytest

from dle_sumo.experiments import region_check

FAST_EPISODES = 50
SLOW_EPISODES = 100


def _winners(results: list[dict]) -> dict[str, str]:
    return {r["region"]: r["winner"] for r in results}


@pytest.mark.parametrize(
    ("pair", "first", "second"),
    [("merge", "merge_1", "merge_2"), ("tjunction", "tjunction_1", "tjunction_2")],
)
def test_ranking_flips_within_pair(pair, first, second):
    results = region_check.check_pair(pair, FAST_EPISODES, seed=0)
    winners = _winners(results)
    assert winners[first] == "B anticipate"
    assert winners[second] == "A keep_lane"
    for res in results:
        for summary in res["policies"].values():
            assert summary["episodes"] == FAST_EPISODES
            assert 0.0 <= summary["collision_rate"] <= 1.0
            assert summary["cutins_per_episode"] >= 0.0


@pytest.mark.slow
@pytest.mark.parametrize(
    ("pair", "first", "second"),
    [("merge", "merge_1", "merge_2"), ("tjunction", "tjunction_1", "tjunction_2")],
)
@pytest.mark.parametrize(
    ("mode", "seed"),
    # raw: seeds 1000..; mapped (the default): the study's test seeds. Under the mapped
    # reward merge_2's flip is not significant on seeds 1000..1199 (+0.41 +- 0.35): a
    # few crashes, each forfeiting ~30 of return, swamp the lane-speed difference there
    # (networks/README.md)
    [("raw", 1000), ("mapped", 1_000_000)],
)
def test_ranking_flip_is_significant(pair, first, second, mode, seed):
    from dle_sumo.env.config import EnvConfig
    from dle_sumo.env.reward import RewardConfig

    config = EnvConfig(reward=RewardConfig(mode=mode))
    found = region_check.check_pair(pair, SLOW_EPISODES, seed=seed, config=config)
    results = {r["region"]: r for r in found}
    # A - B, paired: B clearly better in region 1, A clearly better in region 2.
    assert results[first]["diff"] < -2 * results[first]["diff_se"]
    assert results[second]["diff"] > 2 * results[second]["diff_se"]
    # Merging / turning vehicles get in front of the keep-lane ego more often in region 2.
    a = "A keep_lane"
    assert (
        results[second]["policies"][a]["cutins_per_episode"]
        > results[first]["policies"][a]["cutins_per_episode"]
    )


def test_cli_prints_a_markdown_table(capsys):
    parser = argparse.ArgumentParser()
    region_check.add_arguments(parser)
    args = parser.parse_args(["--pair", "merge", "--episodes", "2", "--seed", "3"])
    assert region_check.main(args) == 0
    out = capsys.readouterr().out
    assert "| region | policy |" in out
    assert "merge_1" in out and "merge_2" in out
