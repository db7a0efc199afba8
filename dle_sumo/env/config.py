"""The env's settings as one typed config, and its round trip through a run's files.

A run records the settings of the env it was trained in (``config.json``, ``model.pt``,
a study's ``study.json``) so that resuming, evaluating and reusing it rebuild the same
env, and a saved model from other settings is refused by name instead of being run in
an env it never saw.
"""

from __future__ import annotations

import dataclasses
from dataclasses import asdict, dataclass, field
from typing import ClassVar

from dle_sumo.env.reward import RewardConfig
from dle_sumo.errors import DLEError, check_fields
from dle_sumo.sim.session import SimConfig


@dataclass(frozen=True)
class EnvConfig:
    reward: RewardConfig = field(default_factory=RewardConfig)
    sim: SimConfig = field(default_factory=SimConfig)
    speed_levels: int = 7  # target speeds 0 .. speed limit, evenly spaced
    window_ahead: float = 40.0  # m: the lane-node window is centred this far ahead of the ego
    junction_foe_range: float = 60.0  # m: junction foes this close may be held up by the ego

    RANGES: ClassVar[dict] = {
        "speed_levels": (2, None),
        "window_ahead": (0.0, None),
        "junction_foe_range": (0.0, None, True),
    }

    def __post_init__(self):
        check_fields(self, "env config")

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict, where: str = "env config") -> EnvConfig:
        return from_plain(cls, data, where)


def from_plain(cls, data, where: str):
    """A (nested) frozen dataclass from its asdict() form; unknown or missing fields are
    a one-line error naming them (a config from another version of the code)."""
    if not isinstance(data, dict):
        raise DLEError(f"{where}: expected a table of settings, got {type(data).__name__}")
    known = {f.name: f for f in dataclasses.fields(cls)}
    unknown = sorted(set(data) - set(known))
    missing = sorted(set(known) - set(data))
    if unknown or missing:
        parts = [f"unknown field(s) {', '.join(unknown)}"] if unknown else []
        parts += [f"missing field(s) {', '.join(missing)}"] if missing else []
        raise DLEError(f"{where}: {'; '.join(parts)} (saved by another version of dle-sumo?)")
    values = {}
    for name, f in known.items():
        value = data[name]
        default = f.default_factory() if f.default_factory is not dataclasses.MISSING else None
        if dataclasses.is_dataclass(default):
            value = from_plain(type(default), value, f"{where}: {name}")
        elif isinstance(value, list):
            value = tuple(value)
        values[name] = value
    return cls(**values)


def differences(saved: dict, current: dict, prefix: str = "") -> list[str]:
    """The dotted names of the settings in which two asdict() forms differ (tuples and
    lists compare equal, as a JSON round trip makes one of the other)."""
    out = []
    for key in sorted(set(saved) | set(current)):
        a, b = saved.get(key), current.get(key)
        if isinstance(a, dict) and isinstance(b, dict):
            out += differences(a, b, f"{prefix}{key}.")
        elif _plain(a) != _plain(b):
            out.append(f"{prefix}{key}={a!r} (now {b!r})")
    return out


def _plain(value):
    return [_plain(v) for v in value] if isinstance(value, tuple | list) else value
