"""The crash taxonomy: SUMO's collision records classified into kinds, with origins."""

import gymnasium as gym
import libsumo
import pytest

from dle_sumo import spec
from dle_sumo.env import ENV_ID, crashes
from dle_sumo.env.config import EnvConfig
from dle_sumo.env.stall import StallConfig
from dle_sumo.experiments.common.metrics import choices
from dle_sumo.experiments.common.runner import EpisodeStats, run_episode
from dle_sumo.sim.session import EGO


def test_classify_orders_the_rules():
    base = dict(ego="ego", collider="ego", victim="x", sumo_type="collision")
    assert crashes.classify(**base, ego_changed_lane=False, leader_decisions=5) == "rear_end"
    assert crashes.classify(**base, ego_changed_lane=False, leader_decisions=1) == "cut_in"
    assert crashes.classify(**base, ego_changed_lane=False, leader_decisions=0) == "cut_in"
    assert crashes.classify(**base, ego_changed_lane=True, leader_decisions=5) == "ego_lane_change"
    behind = dict(base, collider="x", victim="ego")
    assert crashes.classify(**behind, ego_changed_lane=False, leader_decisions=0) == (
        "hit_from_behind"
    )
    junction = dict(base, sumo_type="junction")
    assert crashes.classify(**junction, ego_changed_lane=True, leader_decisions=9) == "junction"


def test_origin_relative_to_the_ego_route():
    ego = ["main_in", "main_merge", "main_out"]
    assert crashes.origin(["main_in", "main_merge"], ego) == "main"
    assert crashes.origin(["ramp", "main_merge", "main_out"], ego) == "joining"
    assert crashes.origin(["side1_in", "opp_out"], ego) == "crossing"
    assert crashes.origin([], ego) == ""


def test_tally_counts_kinds_and_origins():
    c = crashes.Crash("rear_end", "v1", "main", "AB", "collision", "AB_0", 14.0, 12.0)
    d = dict(c.to_dict(), other_origin="joining")
    tally = crashes.tally([c, None, d, c])
    assert tally["rear_end"] == {"main": 2, "joining": 1}
    assert set(tally) == set(crashes.KINDS) and tally["cut_in"] == {}


def test_an_ego_driving_into_a_stopped_car_is_a_rear_end(blocked_region):
    env = gym.make(ENV_ID, region=str(blocked_region))
    try:
        for seed in range(3):
            env.reset(seed=seed)
            info = {}
            for _ in range(60):
                _, _, terminated, truncated, info = env.step(spec.FASTER)
                if terminated or truncated:
                    break
            crash = info["crash"]
            assert crash["kind"] == "rear_end" and crash["other"] == "blocker"
            assert crash["other_origin"] == "main" and crash["entry_edge"] == "AB"
            assert crash["sumo_type"] == "collision" and crash["ego_speed"] > crash["other_speed"]
    finally:
        env.close()


def _left_leader(max_gap: float):
    for vid, gap in libsumo.vehicle.getNeighbors(EGO, 2):  # mode 2: left leaders
        if 0.0 <= gap <= max_gap:
            return vid
    return None


def test_a_car_cutting_in_and_stopping_in_front_is_a_cut_in(road_region):
    """A scripted cut-in: a car in the left lane just ahead is made to change into the
    ego's lane and brake hard; the ego, holding its speed, hits it."""
    env = gym.make(ENV_ID, region=str(road_region))
    found = None
    try:
        for seed in range(40):
            env.reset(seed=seed)
            for _ in range(10):
                _, _, terminated, truncated, info = env.step(spec.IDLE)
                if terminated or truncated or info["ego_lane"] != 0:
                    break
                other = _left_leader(6.0)
                if other is None:
                    continue
                libsumo.vehicle.setLaneChangeMode(other, 0)
                libsumo.vehicle.setSpeedMode(other, 0)
                libsumo.vehicle.changeLane(other, 0, 5.0)
                libsumo.vehicle.setSpeed(other, 0.0)
                for _ in range(4):
                    _, _, terminated, truncated, info = env.step(spec.IDLE)
                    if terminated or truncated:
                        break
                if info.get("crash"):
                    found = (other, info["crash"])
                break
            if found:
                break
    finally:
        env.close()
    assert found is not None, "no scripted cut-in happened in 40 episodes"
    other, crash = found
    assert crash["kind"] == "cut_in" and crash["other"] == other
    assert crash["other_origin"] == "main"


def test_a_car_driving_into_the_ego_is_hit_from_behind(road_region):
    env = gym.make(ENV_ID, region=str(road_region))
    found = None
    try:
        for seed in range(40):
            env.reset(seed=seed)
            follower = libsumo.vehicle.getFollower(EGO, 60.0)
            if not follower or not follower[0]:
                continue
            libsumo.vehicle.setSpeedMode(follower[0], 0)
            libsumo.vehicle.setSpeed(follower[0], 20.0)
            for _ in range(8):
                _, _, terminated, truncated, info = env.step(spec.SLOWER)
                if terminated or truncated:
                    break
            if info.get("crash"):
                found = (follower[0], info["crash"])
                break
    finally:
        env.close()
    assert found is not None
    other, crash = found
    assert crash == {**crash, "kind": "hit_from_behind", "other": other}


def test_the_actions_before_a_crash_are_tallied_by_its_kind():
    """Made-up episodes: the last two decisions of each crash, by kind; every action's
    share of all decisions; no crash, no entry."""
    lane_left, idle, faster, slower = (spec.ACTIONS.index(a) for a in
                                       ("lane_left", "idle", "faster", "slower"))  # fmt: skip
    behind = {"kind": "hit_from_behind"}
    episodes = [
        EpisodeStats(actions=[faster, idle, slower, slower], crash=behind),
        EpisodeStats(actions=[idle, faster, slower], crash=behind),
        EpisodeStats(actions=[lane_left], crash={"kind": "rear_end"}),  # shorter than two
        EpisodeStats(actions=[idle, idle]),
    ]
    found = choices(episodes)
    assert list(found["actions_before_crash"]) == ["rear_end", "hit_from_behind"]  # KINDS order
    assert found["actions_before_crash"]["hit_from_behind"] == {
        "lane_left": 0, "idle": 0, "lane_right": 0, "faster": 1, "slower": 3}  # fmt: skip
    assert found["actions_before_crash"]["rear_end"]["lane_left"] == 1
    shares = found["action_shares"]
    assert list(shares) == list(spec.ACTIONS) and sum(shares.values()) == pytest.approx(1.0)
    assert shares["idle"] == 4 / 10 and shares["lane_right"] == 0.0
    assert choices([EpisodeStats()])["actions_before_crash"] == {}
    # a crash with no decision recorded still names its kind, with nothing chosen
    empty = choices([EpisodeStats(crash=behind)])
    assert empty["actions_before_crash"] == {"hit_from_behind": dict.fromkeys(spec.ACTIONS, 0)}
    assert set(empty["action_shares"].values()) == {0.0}
    with pytest.raises(ValueError, match="before must be at least 1"):
        choices(episodes, before=0)  # [-0:] would take the whole episode


def test_an_ego_that_brakes_in_front_of_a_follower_is_tallied_braking(road_region):
    """On SUMO: the follower unleashed at the reset, the ego braking at every decision;
    the hit from behind has "slower" in each of its last decisions (up to two)."""

    def unleash(obs, info):
        follower = libsumo.vehicle.getFollower(EGO, 60.0)
        if follower and follower[0]:
            libsumo.vehicle.setSpeedMode(follower[0], 0)
            libsumo.vehicle.setSpeed(follower[0], 20.0)

    def brake(obs, info):
        return spec.SLOWER

    env = gym.make(ENV_ID, region=str(road_region))
    runs = []
    try:
        for seed in range(40):
            runs.append(run_episode(env, brake, seed=seed, on_reset=unleash, max_steps=8))
            if runs[-1].crash is not None:
                break
    finally:
        env.close()
    found = choices(runs)
    hits = sum(r.crash is not None for r in runs)
    assert hits == 1 and runs[-1].crash["kind"] == "hit_from_behind"
    last = min(2, runs[-1].steps)
    assert found["actions_before_crash"] == {
        "hit_from_behind": {a: last * (a == "slower") for a in spec.ACTIONS}
    }
    assert found["action_shares"]["slower"] == 1.0


def test_a_normal_episode_has_no_crash_record(road_region):
    no_stall = EnvConfig(stall=StallConfig(decisions=0))  # it stands, free road or not
    env = gym.make(ENV_ID, region=str(road_region), config=no_stall)
    try:
        _, info = env.reset(seed=0)
        assert "crash" not in info
        for _ in range(10):  # slow and in lane: no collision on this light road
            _, _, terminated, _, info = env.step(spec.SLOWER)
            assert not terminated and "crash" not in info and not info["crashed"]
    finally:
        env.close()
