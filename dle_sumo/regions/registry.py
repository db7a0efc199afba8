"""The region families ``make-regions`` writes and ``scale`` studies: one ``Family``
record each, from which every family choice is derived (the ranges sampled, the writer of
the net's plain XML and the routes, the seed code, the command lines' choices)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, fields

from dle_sumo.errors import DLEError
from dle_sumo.regions.families import RegionFiles, merge, tjunction, tjunction_hidden
from dle_sumo.regions.ranges import (
    FamilyRanges,
    MergeRanges,
    TJunctionHiddenRanges,
    TJunctionRanges,
)


@dataclass(frozen=True)
class Family:
    """One region family: what make-regions samples and writes, and its part of the seed."""

    name: str  # --family, the generated regions' ids and their manifests' pair
    ranges: type[FamilyRanges]  # the sampled values' ranges (ranges.py)
    writer: Callable[[str, dict], RegionFiles]  # region id, values -> plain XML, routes
    code: int  # part of each region's seed: a new family takes the next unused number
    # the one sampled field the study reads regions against (a continuum of regions: the
    # scaling study pins it on the held-out regions and trains an oracle told it); None:
    # the family's regions differ in many fields at once
    latent: str | None = None

    def __post_init__(self):
        if self.ranges.family != self.name:
            raise DLEError(f"family {self.name}: its ranges are {self.ranges.family}'s")
        if self.latent is not None and self.latent not in {f.name for f in fields(self.ranges)}:
            raise DLEError(f"family {self.name}: latent {self.latent!r} is none of its ranges")


def _registry(*families: Family) -> dict[str, Family]:
    codes = [f.code for f in families]
    if len(set(codes)) != len(codes):
        raise DLEError(f"region families: seed codes {codes} repeat")
    return {f.name: f for f in families}


FAMILIES: dict[str, Family] = _registry(
    Family("merge", MergeRanges, merge, code=1),
    Family("tjunction", TJunctionRanges, tjunction, code=2),
    Family(
        "tjunction_hidden", TJunctionHiddenRanges, tjunction_hidden, code=3, latent="pull_out_prob"
    ),
)
