"""The region families ``make-regions`` writes and ``scale`` studies: one ``Family``
record each, from which every family choice is derived (the ranges sampled, the writer of
the net's plain XML and the routes, the seed code, the command lines' choices)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from dle_sumo.errors import DLEError
from dle_sumo.regions.families import RegionFiles, merge, tjunction
from dle_sumo.regions.ranges import FamilyRanges, MergeRanges, TJunctionRanges


@dataclass(frozen=True)
class Family:
    """One region family: what make-regions samples and writes, and its part of the seed."""

    name: str  # --family, the generated regions' ids and their manifests' pair
    ranges: type[FamilyRanges]  # the sampled values' ranges (ranges.py)
    writer: Callable[[str, dict], RegionFiles]  # region id, values -> plain XML, routes
    code: int  # part of each region's seed: a new family takes the next unused number

    def __post_init__(self):
        if self.ranges.family != self.name:
            raise DLEError(f"family {self.name}: its ranges are {self.ranges.family}'s")


def _registry(*families: Family) -> dict[str, Family]:
    codes = [f.code for f in families]
    if len(set(codes)) != len(codes):
        raise DLEError(f"region families: seed codes {codes} repeat")
    return {f.name: f for f in families}


FAMILIES: dict[str, Family] = _registry(
    Family("merge", MergeRanges, merge, code=1),
    Family("tjunction", TJunctionRanges, tjunction, code=2),
)
