"""A region's start time (``begin``), an ego routed from origin to destination, and the
shipped example cut from a city net (``urban_1``), which stays out of the paper study."""

from __future__ import annotations

import subprocess
import sys

import gymnasium as gym
import pytest
from bad_input_sweep import manifest

from dle_sumo import cli
from dle_sumo.env import ENV_ID
from dle_sumo.local.collect import _portable_args
from dle_sumo.regions import NETWORKS_DIR, load_region, regions_of_pair, shipped_pairs
from dle_sumo.sim.session import SimConfig


def routed_copy(folder, origin: str, destination: str):
    path = folder / "region.toml"
    lines = [line for line in path.read_text().splitlines() if not line.startswith("route")]
    path.write_text("\n".join([*lines, f'origin = "{origin}"', f'destination = "{destination}"']))
    return folder


def test_warmup_counts_from_begin(region_copy):
    manifest(region_copy, "begin", "500.0")
    region = load_region(region_copy)
    assert region.begin == 500.0 and region.warmup == 20.0
    assert _portable_args(region)[-2:] == ["--begin", "500.0"]  # recorded by collect too
    config = SimConfig(warm_states=2)
    from dle_sumo.env.config import EnvConfig

    env = gym.make(ENV_ID, region=str(region_copy), config=EnvConfig(sim=config))
    try:
        env.reset(seed=0)
        now = env.unwrapped._session.sumo.simulation.getTime()
        # warm states at begin + warmup, then up to extra_warmup s and the ego's insertion
        assert 520.0 <= now <= 520.0 + config.extra_warmup + 6.0
    finally:
        env.close()


def test_without_begin_the_clock_starts_at_zero(road_region):
    env = gym.make(ENV_ID, region=str(road_region))
    try:
        env.reset(seed=0)
        assert env.unwrapped._session.sumo.simulation.getTime() < 30.0
    finally:
        env.close()


def test_ego_routed_from_origin_to_destination(region_copy, capsys):
    routed_copy(region_copy, "AB", "BC")
    region = load_region(region_copy)
    assert region.ego.route == () and (region.ego.origin, region.ego.destination) == ("AB", "BC")
    env = gym.make(ENV_ID, region=str(region_copy))
    try:
        assert env.unwrapped.regions[0].ego.route == ("AB", "BC")
        _, info = env.reset(seed=3)
        assert info["ego_lane_id"].startswith("AB_")
        for _ in range(3):
            env.step(1)
    finally:
        env.close()
    assert cli.main(["regions", str(region_copy)]) == 0
    assert "ego_route=AB..BC (routed)" in capsys.readouterr().out


def test_the_example_region_is_shipped_but_not_studied():
    assert shipped_pairs() == ["merge", "tjunction"]  # what reproduce and check-regions run
    (urban,) = regions_of_pair("urban")
    assert urban.id == "urban_1" and not urban.study and urban.begin == 25200.0
    assert all(r.study for pair in shipped_pairs() for r in regions_of_pair(pair))


def test_the_example_region_runs_from_its_begin_through_three_signals():
    env = gym.make(ENV_ID, region="urban_1", local_data=True)
    try:
        inner = env.unwrapped
        assert inner.regions[0].ego.route == ("D5E5", "E5F5", "F5G5", "G5H5")
        obs, info = env.reset(seed=0)
        sumo = inner._session.sumo
        assert sumo.simulation.getTime() >= 25200.0 + 120.0
        assert len(sumo.trafficlight.getIDList()) == 3
        assert obs["vehicle_mask"].sum() > 1 and obs["local_mask"][0] == 1.0
    finally:
        env.close()


@pytest.mark.slow
def test_the_example_region_regenerates_to_the_same_net_and_routes(tmp_path):
    script = NETWORKS_DIR / "make_urban_example.py"
    out = tmp_path / "urban_1"
    out.mkdir()
    (out / "region.toml").write_text((NETWORKS_DIR / "urban_1" / "region.toml").read_text())
    subprocess.run([sys.executable, str(script), "--out", str(out)], check=True)
    shipped, made = load_region(NETWORKS_DIR / "urban_1"), load_region(out)
    assert made.net_checksum() == shipped.net_checksum()
    assert made.route_checksum() == shipped.route_checksum()
