"""An ego standing on a free road ends its episode when the stall rule is on
(``env/stall.py``, the default), and never when it is off; a leader, a red light or a car
crossing the junction ahead excuses it."""

from __future__ import annotations

import math

import gymnasium as gym
import libsumo
import pytest

from dle_sumo import spec
from dle_sumo.env import ENV_ID
from dle_sumo.env.config import EnvConfig
from dle_sumo.env.stall import StallConfig, StallWatch
from dle_sumo.errors import DLEError
from dle_sumo.experiments.region_check import cautious
from dle_sumo.sim.session import SimConfig


def park(region, stall: StallConfig) -> list[dict]:
    """One episode of the action "slower" at every decision: its infos."""
    config = EnvConfig(sim=SimConfig(warm_states=1), stall=stall)
    env = gym.make(ENV_ID, region=str(region), config=config)
    try:
        _, info = env.reset(seed=0)
        infos = [info]
        terminated = truncated = False
        while not (terminated or truncated):
            _, _, terminated, truncated, info = env.step(spec.SLOWER)
            infos.append({**info, "terminated": terminated, "truncated": truncated})
        return infos
    finally:
        env.close()


def test_a_parked_ego_on_a_free_road_fails_its_drive(road_region):
    infos = park(road_region, StallConfig(decisions=3))
    last = infos[-1]
    assert last["terminated"] and last["stalled"] and not last["crashed"]
    standing = [i["speed"] < 0.5 * 16.67 for i in infos[1:]]
    assert standing[-3:] == [True, True, True]  # three standing decisions in a row
    assert not any(i["stalled"] for i in infos[:-1])
    assert all(type(i["stalled"]) is bool for i in infos)


def test_switched_off_the_parked_ego_reaches_the_horizon(road_region):
    infos = park(road_region, StallConfig(decisions=0))
    assert infos[-1]["truncated"] and not any(i["stalled"] for i in infos)
    assert len(infos) - 1 == 40  # the test region's horizon


def test_the_watch_counts_consecutive_standing_decisions():
    watch = StallWatch(StallConfig(decisions=2, speed=0.5))
    assert watch.standing(8.0, 20.0) and not watch.standing(10.0, 20.0)
    assert [watch.update(s) for s in (True, False, True, True)] == [False, False, False, True]
    assert not StallWatch(StallConfig(decisions=0)).standing(0.0, 20.0)  # off
    assert StallConfig().decisions == 5  # on by default: five standing decisions end it


@pytest.mark.parametrize(
    ("fields", "message"),
    [
        ({"decisions": -1}, r"stall config: decisions"),
        ({"decisions": 2.5}, r"decisions must be an integer"),
        ({"speed": math.nan}, r"stall config: speed.*nan"),
        ({"speed": 0.0}, r"stall config: speed"),
        ({"gap": math.inf}, r"stall config: gap"),
    ],
)
def test_bad_stall_settings_are_refused_in_one_line(fields, message):
    with pytest.raises(DLEError, match=message) as caught:
        StallConfig(**fields)
    assert "\n" not in str(caught.value)


def test_an_ego_holding_the_level_at_half_the_limit_is_not_standing():
    # the default seven levels put one at exactly half of 16.67 m/s; SUMO reports it a
    # hair below, which the earlier threshold of 0.5 counted as standing
    watch = StallWatch(StallConfig())
    assert not watch.standing(16.67 / 2 - 1e-9, 16.67)
    assert watch.standing(16.67 / 3, 16.67)  # the level below still stands


def _cautious_drive(stall: StallConfig, decisions: int = 20) -> list[dict]:
    """Rule C on the corridor's region 2, seed 4: it brakes to a stop for a side-road
    driver that pulls out at the first junction."""
    env = gym.make(ENV_ID, region="tjunction_corridor_2", config=EnvConfig(stall=stall))
    try:
        obs, info = env.reset(seed=4)
        region, infos = env.unwrapped.regions[0], []
        for _ in range(decisions):
            obs, _, terminated, truncated, info = env.step(cautious(obs, info, libsumo, region))
            infos.append(info)
            if terminated or truncated:
                break
    finally:
        env.close()
    return infos


def test_waiting_for_a_car_crossing_the_junction_is_excused():
    # five decisions below the standing speed in a row, yet not stalled while the car is
    # on the junction, and it drives on once the car has crossed
    infos = _cautious_drive(StallConfig())
    slow = [i["speed"] < StallConfig().speed * 16.67 for i in infos]
    runs = "".join("s" if s else "." for s in slow)
    assert len(infos) == 20 and "sssss" in runs and not any(i["stalled"] for i in infos)
    assert infos[-1]["speed"] > 10.0
    # without the excuse (runs saved before it) the same wait ends the drive
    assert _cautious_drive(StallConfig(junction_excuse=False))[-1]["stalled"]


class _Signals:
    """libsumo with the ego's next traffic light and leader replaced (what a test sets)."""

    def __init__(self, real, light):
        self._real, self.light = real, light
        outer = self

        class Vehicle:
            def __getattr__(self, name):
                return getattr(real.vehicle, name)

            def getNextTLS(self, vid):
                return [outer.light] if outer.light else []

            def getLeader(self, vid, dist):
                return None

        self.vehicle = Vehicle()

    def __getattr__(self, name):
        return getattr(self._real, name)


@pytest.mark.parametrize(
    ("light", "excused"),
    [
        (("tls", 0, 20.0, "r"), True),  # red 20 m ahead
        (("tls", 0, 20.0, "y"), True),
        (("tls", 0, 20.0, "G"), False),  # green: no reason to stand
        (("tls", 0, 80.0, "r"), False),  # red, but beyond the stall gap
        (None, False),
    ],
)
def test_a_red_light_ahead_excuses_standing(monkeypatch, light, excused):
    env = gym.make(ENV_ID, region="merge_1", config=EnvConfig())
    try:
        env.reset(seed=0)
        inner = env.unwrapped
        monkeypatch.setattr(inner._session, "sumo", _Signals(inner._session.sumo, light))
        assert inner._standing_free(0.0) is (not excused)
    finally:
        env.close()
