"""An ego that stands on a free road has failed the drive: the episode ends (terminated).

The paper's simulator cannot park: highway-env's ego tracks target speeds of 20-30 m/s
only. Here the speed levels reach 0, which SUMO's queues and junctions need, and under
the paper's [0, 1] mapping a parked ego earns 0.846 a step against about 0.97 for the
scripted rules, so standing still is nearly optimal (docs/environment.md, "Standing
still"). The rule of the CARLA leaderboard ("agent blocked": a route is failed when the
agent stands too long) ends that: below ``speed`` x the limit for ``decisions``
consecutive decisions, with nothing within ``gap`` m to excuse it (a leader: a queue, a
slower car ahead; with ``junction_excuse``, a red or yellow light, or a car crossing the
ego's way on the junction ahead), the episode terminates, so the rest of its reward is
forfeit as after a crash, without the collision term. Terminated, not truncated: failing
the drive is a state of the task, and a learner must not bootstrap past it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from dle_sumo.errors import Config


@dataclass(frozen=True)
class StallConfig(Config):
    decisions: int = 5  # consecutive standing decisions that end the episode; 0: never
    # "standing": below this fraction of the region's speed limit. Not 0.5: the default
    # seven speed levels put one at exactly half the limit (8.335 m/s at 16.67), and
    # SUMO's float speeds land on either side of it, so an ego holding that level stalled
    # or not by rounding (a cautious rule's approach at it was cut short). 0.45 lies
    # between the levels at 1/3 and 1/2 of the limit.
    speed: float = 0.45
    gap: float = 50.0  # m: a leader on the ego's lanes closer than this excuses standing
    # ... and so do a red or yellow light, or a car crossing the ego's way on the junction
    # ahead, within that distance (added 2026-12-18: before, a cautious ego that stopped
    # for a crossing car stalled; runs saved before it load without it)
    junction_excuse: bool = True

    RANGES: ClassVar[dict] = {
        "decisions": (0, 1000),
        "speed": (0.0, 1.0, True),
        "gap": (0.0, 1000.0),
    }
    WHERE: ClassVar[str] = "stall config"
    OLD_VALUES: ClassVar[dict] = {"junction_excuse": False}


class StallWatch:
    """Counts an episode's consecutive standing decisions."""

    def __init__(self, config: StallConfig):
        self.config = config
        self.run = 0

    def standing(self, speed: float, limit: float) -> bool:
        """Whether this speed counts as standing (then the leader is worth asking for)."""
        return self.config.decisions > 0 and speed < self.config.speed * limit

    def update(self, standing_free: bool) -> bool:
        """One decision's verdict (standing with no close leader); True: the drive failed."""
        self.run = self.run + 1 if standing_free else 0
        return self.config.decisions > 0 and self.run >= self.config.decisions
