"""The env's settings as one typed config, and its round trip through a run's files.

A run records the settings of the env it was trained in (``config.json``, ``model.pt``,
a study's ``study.json``) so that resuming, evaluating and reusing it rebuild the same
env, and a saved model from other settings is refused by name instead of being run in
an env it never saw.
"""

from __future__ import annotations

import dataclasses
import types
from dataclasses import dataclass, field
from typing import ClassVar

from dle_sumo.env.reward import RewardConfig
from dle_sumo.env.stall import StallConfig
from dle_sumo.errors import OLD_VALUES, Config, check_limits
from dle_sumo.regions import MANIFEST, Region
from dle_sumo.sim.session import SimConfig

# What one region under one env config may make SUMO run, so that every setting the
# command line and the manifests accept finishes: the products are bounded, not only
# each factor (a 60 s decision of 1 ms steps is 60,000 SUMO steps a decision).
MAX_WARM_STATES = 256  # warm states per region: each one a SUMO load and a state file
MAX_WARMUP_S = 4 * 3600.0  # warm_states x warmup: simulated s before a region's first
MAX_WARMUP_STEPS = 144_000  # episode, and SUMO steps (4 h at 0.1 s; shipped 960 s, 9,600)
MAX_EXTRA_WARMUP_STEPS = 6_000  # extra_warmup / step_length: before each episode (shipped 50)
MAX_INSERT_ATTEMPTS = 1_000  # SUMO steps per insertion try of the ego (20 tries)


@dataclass(frozen=True)
class EnvConfig(Config):
    reward: RewardConfig = field(default_factory=RewardConfig)
    sim: SimConfig = field(default_factory=SimConfig)
    speed_levels: int = 7  # target speeds 0 .. speed limit, evenly spaced (at most 100)
    window_ahead: float = 40.0  # m: the lane-node window is centred this far ahead of the ego
    junction_foe_range: float = 60.0  # m: junction foes this close may be held up by the ego
    stall: StallConfig = field(default_factory=StallConfig)  # standing on a free road ends it

    RANGES: ClassVar[dict] = {
        "speed_levels": (2, 100),
        "window_ahead": (0.0, None),
        "junction_foe_range": (0.0, None, True),
    }
    LIMITS: ClassVar[dict] = {
        ("sim.warm_states",): (MAX_WARM_STATES, "warm states per region"),
        ("sim.insert_attempts",): (MAX_INSERT_ATTEMPTS, "SUMO steps per try to insert the ego"),
    }
    # checked with each region (``check_region``): its manifest's timing times these (the
    # manifest alone bounds its steps per decision, MAX_STEPS_PER_DECISION)
    REGION_LIMITS: ClassVar[dict] = {
        ("sim.warm_states", "region.warmup"): (
            MAX_WARMUP_S, "simulated s of warm-up per region, over its warm states"
        ),
        ("sim.warm_states", "region.warmup", "/region.step_length"): (
            MAX_WARMUP_STEPS, "SUMO steps of warm-up per region, over its warm states"
        ),
        ("sim.extra_warmup", "/region.step_length"): (
            MAX_EXTRA_WARMUP_STEPS, "SUMO steps of extra warm-up before each episode"
        ),
    }  # fmt: skip
    WHERE: ClassVar[str] = "env config"
    # fields added after the first saved runs, with the value that behaves as before them
    # standing never ended it (the rest pinned: StallConfig's defaults have changed since)
    OLD_VALUES: ClassVar[dict] = {
        "stall": StallConfig(decisions=0, speed=0.5, gap=50.0, junction_excuse=False)
    }

    def check_region(self, region: Region) -> None:
        """Refuses a region whose timing, under these settings, would make one decision
        or the warm-up run for hours (each field alone in its range)."""
        both = types.SimpleNamespace(sim=self.sim, region=region)
        where = f"{region.folder / MANIFEST} under the env config"
        check_limits(both, where, self.REGION_LIMITS)


def differences(saved: dict, current: dict, prefix: str = "") -> list[str]:
    """The dotted names of the settings in which two asdict() forms differ (tuples and
    lists compare equal, as a JSON round trip makes one of the other). A field one side
    lacks compares equal to its old value (``Config.OLD_VALUES``): a run saved before the
    field existed is the same run as one saved after with the field at that value."""
    out = []
    for key in sorted(set(saved) | set(current)):
        a, b = saved.get(key), current.get(key)
        if (key in saved) != (key in current) and key in OLD_VALUES:
            present = a if key in saved else b
            if _plain(present) == _plain(OLD_VALUES[key]):
                continue
        if isinstance(a, dict) and isinstance(b, dict):
            out += differences(a, b, f"{prefix}{key}.")
        elif _plain(a) != _plain(b):
            out.append(f"{prefix}{key}={a!r} (now {b!r})")
    return out


def _plain(value):
    """``value`` as JSON holds it: tuples as lists, configs (an old value) as tables."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        value = dataclasses.asdict(value)
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    return [_plain(v) for v in value] if isinstance(value, tuple | list) else value
