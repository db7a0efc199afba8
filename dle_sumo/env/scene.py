"""What is around the ego at one decision, as plain data: what ``render`` draws, what a
played episode's trace records and what the case-study figure redraws later.

The observation holds only the 7 nearest vehicles, in the ego's lane coordinates; a viewer
needs every vehicle in sight, where it came from (``crashes.origin``: main, joining,
crossing) and where it is along the ego's route.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass


@dataclass(frozen=True)
class SceneVehicle:
    id: str
    x: float
    y: float
    heading: float  # rad, mathematical
    speed: float  # m/s
    origin: str  # "ego", or one of crashes.ORIGINS ("" when unknown)
    s: float  # m along the ego's route (projected onto its centre line)
    d: float  # m off it, + left


@dataclass(frozen=True)
class Scene:
    region: str
    step: int  # decisions taken so far
    ego: SceneVehicle
    others: tuple[SceneVehicle, ...] = ()
    action: str | None = None  # the decision that led here (None at the reset)
    target_speed: float = 0.0
    crash: dict | None = None  # the env's crash record, on the step of a collision
    conflict_zone: tuple[float, float] = (0.0, 0.0)  # m along the route (region.toml)

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict) -> Scene:
        data = dict(data)
        data["ego"] = SceneVehicle(**data["ego"])
        data["others"] = tuple(SceneVehicle(**v) for v in data["others"])
        data["conflict_zone"] = tuple(data["conflict_zone"])
        return cls(**data)

    @property
    def vehicles(self) -> tuple[SceneVehicle, ...]:
        return (self.ego, *self.others)
