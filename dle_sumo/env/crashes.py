"""The crash taxonomy: what kind of collision the ego had, from SUMO's own records.

A study that reports only a collision rate cannot tell a policy that fails at the
region's hazard (a merging car cutting in, a side-road car pulling out) from one that
cannot follow a leader. Each ego collision is classified from SUMO's collision record
(``simulation.getCollisions()``: collider, victim, type, lane) and what the env knows of
the moments before it, checked in this order:

- ``junction``: SUMO registered it on a junction (type ``junction``): a conflict of
  crossing or merging paths inside the intersection.
- ``ego_lane_change``: the ego changed lanes in the decision that ended in the crash
  (into a vehicle, or cutting in front of one that then hit it).
- ``hit_from_behind``: another vehicle drove into the ego.
- ``cut_in``: the ego drove into a vehicle that had become its leader less than
  ``CUT_IN_DECISIONS`` decisions before (merging, turning or lane-changing in front of
  it, or pulling out of a side road), so the ego had little time to react.
- ``rear_end``: the ego drove into a leader it had been following for longer: a
  car-following failure.
- ``unrecorded``: SUMO flagged the ego as colliding but returned no record naming it
  (not seen so far; counted rather than guessed).

Who hit whom decides between ``rear_end``/``cut_in`` and ``hit_from_behind``; SUMO's own
collision type (``collision`` for a follower running into its leader, ``side`` for a
lateral contact during a lane change, ``frontal`` on bidirectional lanes, which the
shipped nets do not have) is kept beside the kind in ``sumo_type``. A leader that changes
lanes away and reveals a slower car makes that car a new leader, so running into it
within ``CUT_IN_DECISIONS`` counts as a cut-in too: the ego had as little time.

The other vehicle's origin comes from its route: ``main`` when it entered on the ego's
route, ``joining`` when it came from elsewhere onto the ego's route (an on-ramp, a side
road turning in), ``crossing`` when its route never shares an edge with the ego's
(oncoming traffic, side-road cars crossing to the far side); ``entry_edge`` names the
edge it entered on.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

KINDS = ("rear_end", "cut_in", "hit_from_behind", "ego_lane_change", "junction", "unrecorded")
ORIGINS = ("main", "joining", "crossing")
CUT_IN_DECISIONS = 2  # a leader of fewer decisions than this is a cut-in


@dataclass(frozen=True)
class Crash:
    kind: str  # one of KINDS
    other: str  # the other vehicle's id ("" when SUMO named none)
    other_origin: str  # one of ORIGINS ("" when unknown)
    entry_edge: str  # the edge the other vehicle entered the network on
    sumo_type: str  # SUMO's collision type (collision, junction, frontal, side, ...)
    lane: str  # where SUMO registered it
    ego_speed: float  # m/s at the collision
    other_speed: float

    def to_dict(self) -> dict:
        return asdict(self)


def origin(other_route: list[str], ego_route: list[str]) -> str:
    """Where the other vehicle came from, relative to the ego's route."""
    ego_edges = set(ego_route)
    if not other_route:
        return ""
    if other_route[0] in ego_edges:
        return "main"
    if ego_edges.intersection(other_route):
        return "joining"
    return "crossing"


def classify(
    *,
    ego: str,
    collider: str,
    victim: str,
    sumo_type: str,
    ego_changed_lane: bool,
    leader_decisions: int,
) -> str:
    """The crash kind. ``leader_decisions``: for how many completed decisions the other
    vehicle had been the ego's leader before the crash (0 if it never was)."""
    if sumo_type == "junction":
        return "junction"
    if ego_changed_lane:
        return "ego_lane_change"
    if victim == ego:
        return "hit_from_behind"
    if collider == ego and leader_decisions >= CUT_IN_DECISIONS:
        return "rear_end"
    return "cut_in"


def share(crashes: list[Crash | dict | None], kind: str) -> float:
    """The share of episodes (one record or None each) whose crash was of ``kind``."""
    if not crashes:
        return float("nan")
    hits = [c is not None and (c if isinstance(c, dict) else c.to_dict())["kind"] == kind
            for c in crashes]  # fmt: skip
    return sum(hits) / len(hits)


def tally(crashes: list[Crash | dict | None]) -> dict[str, dict[str, int]]:
    """Counts by kind and, within each kind, by the other vehicle's origin."""
    out: dict[str, dict[str, int]] = {kind: {} for kind in KINDS}
    for crash in crashes:
        if crash is None:
            continue
        c = crash if isinstance(crash, dict) else crash.to_dict()
        by_origin = out[c["kind"]]
        key = c["other_origin"] or "unknown"
        by_origin[key] = by_origin.get(key, 0) + 1
    return out
