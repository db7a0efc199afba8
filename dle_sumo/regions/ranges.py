"""The ranges ``dle-sumo make-regions`` samples a region from: one typed config per family.

Every field is a (low, high) pair, sampled uniformly (``INTEGER`` fields: an integer in
[low, high]; ``LOG`` fields: log-uniformly, for parameters whose effect is by orders of
magnitude). Driver-style fields (``STYLE``) are coupled through one per-region draw,
``aggression``: each sits at aggression +- ``JITTER`` of the way along its range (from its
polite end to its pushy end, the direction in ``STYLE``). Drawn independently, the
corner that makes keeping the lane win (main-road drivers that do not keep right *and*
ramp drivers that cut across, networks/README.md: both are needed) came up too rarely:
four regions per family all ranked "anticipate" first.

Each range spans the two shipped regions of its family (networks/README.md: the
parameters found to carry a region's style) and some way beyond, so that regions of one
family call for different driving; the comment on each field says why its bounds.
``BOUNDS`` holds what SUMO and the env can mean; a config outside them, an empty
interval (low > high) or a cross-field contradiction (a ramp longer than the road) is
refused in one line when the config is made.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from typing import ClassVar

from dle_sumo.errors import DLEError, number
from dle_sumo.regions.routes import MAX_SPEED

Range = tuple[float, float]


@dataclass(frozen=True)
class FamilyRanges:
    """What every family samples: the speed limit, car-following style, global position."""

    # m/s, 50-70 km/h: the shipped 60 km/h in the middle; every vType's maxSpeed is 20
    speed_limit: Range = (13.89, 19.44)
    # s, IDM time gap T: Table I's 1.5 +- 0.3 (drivers who follow closer or looser)
    tau: Range = (1.2, 1.8)
    # mean desired speed / limit: Table I's 0.834 +- 0.07 (a region's habit of speeding)
    speed_mean: Range = (0.76, 0.9)
    # km: the region's global position g, far from the shipped (0-10 km) ones
    global_x: Range = (20.0, 1000.0)
    global_y: Range = (20.0, 1000.0)
    # the region's driver style, 0 polite (merge_1, tjunction_1) to 1 pushy (the _2s)
    aggression: Range = (0.0, 1.0)

    INTEGER: ClassVar[frozenset[str]] = frozenset()
    LOG: ClassVar[frozenset[str]] = frozenset()
    STYLE: ClassVar[dict[str, int]] = {}  # field -> +1 (pushy at high) or -1 (at low)
    JITTER: ClassVar[float] = 0.25  # a style field's spread around the aggression
    BOUNDS: ClassVar[dict[str, Range]] = {
        "aggression": (0.0, 1.0),
        "speed_limit": (5.0, MAX_SPEED),
        "tau": (0.5, 5.0),
        "speed_mean": (0.5, 1.1),
        "global_x": (-1e5, 1e5),
        "global_y": (-1e5, 1e5),
    }
    family: ClassVar[str] = ""

    def __post_init__(self):
        for f in fields(self):
            self._check(f.name, getattr(self, f.name))
        self.check_geometry()

    def _check(self, name: str, pair) -> None:
        where = f"{self.family} ranges: {name}"
        ok = isinstance(pair, tuple) and len(pair) == 2
        if not ok or not all(isinstance(v, int | float) and not isinstance(v, bool) for v in pair):
            raise DLEError(f"{where} must be a (low, high) pair of numbers, got {pair!r}")
        lo, hi = self.bounds()[name]
        for value in pair:
            number(f"{where} = ({pair[0]:g}, {pair[1]:g}): each value", value, lo, hi)
        if pair[0] > pair[1]:
            raise DLEError(f"{where} = ({pair[0]:g}, {pair[1]:g}) is empty (low > high)")
        if name in self.INTEGER and any(v != int(v) for v in pair):
            raise DLEError(f"{where} = ({pair[0]:g}, {pair[1]:g}) must be whole numbers")

    @classmethod
    def bounds(cls) -> dict[str, Range]:
        merged: dict[str, Range] = {}
        for klass in reversed(cls.__mro__):
            merged.update(getattr(klass, "BOUNDS", {}))
        return merged

    def check_geometry(self) -> None:
        """Cross-field rules of the family (a side road longer than the road...)."""

    def with_overrides(self, overrides: dict[str, Range]) -> FamilyRanges:
        """This config with some ranges replaced (``--range NAME=LOW,HIGH``), checked."""
        names = {f.name for f in fields(self)}
        for name in overrides:
            if name not in names:
                known = ", ".join(sorted(names))
                raise DLEError(f"--range {name}: no such {self.family} range (known: {known})")
        return replace(self, **overrides)

    def sample(self, rng) -> dict[str, float]:
        """One region's values: one uniform draw per field in field order (so a seed fixes
        them), style fields pulled towards the region's aggression."""
        u = {f.name: float(rng.uniform()) for f in fields(self)}
        lo, hi = self.aggression
        a = (lo + (hi - lo) * u["aggression"] - lo) / (hi - lo) if hi > lo else lo
        values: dict[str, float] = {}
        for f in fields(self):
            w = u[f.name]
            if f.name in self.STYLE:
                w = min(1.0, max(0.0, a + self.JITTER * (2 * w - 1)))
                w = w if self.STYLE[f.name] > 0 else 1 - w
            values[f.name] = self._at(f.name, w)
        return values

    def _at(self, name: str, w: float) -> float:
        """The value a fraction w along the field's range."""
        lo, hi = getattr(self, name)
        if name in self.INTEGER:
            return int(min(hi, lo + math.floor(w * (hi - lo + 1))))
        if name in self.LOG and lo > 0:
            return round(math.exp(math.log(lo) + w * (math.log(hi) - math.log(lo))), 3)
        return round(lo + w * (hi - lo), 3)


def _not_longer(ranges: FamilyRanges, branch: str, road: str, what: str) -> None:
    """The longest branch (ramp, side road) must fit the shortest road before it: its
    traffic comes from as far away as the main road's, not from outside the region."""
    b, r = getattr(ranges, branch), getattr(ranges, road)
    if b[1] > r[0]:
        raise DLEError(
            f"{ranges.family} ranges: {branch} = ({b[0]:g}, {b[1]:g}) allows {what} longer than "
            f"the road before it ({road} = ({r[0]:g}, {r[1]:g})): high must be <= {r[0]:g}"
        )


@dataclass(frozen=True)
class MergeRanges(FamilyRanges):
    """An on-ramp merge (geometry of networks/merge_*, style of merge_1 to merge_2)."""

    # main-road lanes: the shipped 2, or 3 (a wider road where keeping right matters more)
    main_lanes: Range = (2, 3)
    # m of main road before the acceleration lane: shipped 400; the ego's run-up
    upstream_length: Range = (350.0, 550.0)
    # m, the merge zone (acceleration lane): shipped 170; short ones force early merges
    merge_length: Range = (100.0, 300.0)
    # m of main road after the merge, raised where needed so the route outlasts the horizon
    downstream_length: Range = (500.0, 800.0)
    # m and degrees: the on-ramp (shipped 228 m at 15 degrees)
    ramp_length: Range = (150.0, 340.0)
    ramp_angle: Range = (5.0, 35.0)
    # ramp speed / limit: shipped 11 / 16.67 = 0.66
    ramp_speed: Range = (0.55, 0.8)
    # main-road drivers: lcKeepRight 5 (merge_1) to 0 (merge_2) and beyond; speed gain 1
    main_keep_right: Range = (0.0, 8.0)
    main_speed_gain: Range = (0.5, 2.0)
    main_cooperative: Range = (0.5, 1.0)
    # ramp drivers: merge_1 (keepRight 10, speedGain 0.1, cooperative 1) to merge_2
    # (keepRight 0, speedGain 20, cooperative 0, assertive 5, impatience 1, strategic 5)
    ramp_keep_right: Range = (0.0, 10.0)
    ramp_speed_gain: Range = (0.1, 20.0)
    ramp_cooperative: Range = (0.0, 1.0)
    ramp_assertive: Range = (1.0, 5.0)
    ramp_impatience: Range = (0.0, 1.0)
    ramp_strategic: Range = (1.0, 5.0)
    # share of ramp drivers heading for the left lane (arrivalLane): merge_1 0, merge_2 1
    ramp_left_share: Range = (0.0, 1.0)
    # veh/h: the shipped 1200 main and 600 ramp, +- about a quarter
    main_vph: Range = (900, 1500)
    ramp_vph: Range = (400, 750)

    INTEGER: ClassVar[frozenset[str]] = frozenset({"main_lanes", "main_vph", "ramp_vph"})
    LOG: ClassVar[frozenset[str]] = frozenset({"ramp_speed_gain", "main_speed_gain"})
    STYLE: ClassVar[dict[str, int]] = {
        "main_keep_right": -1, "ramp_keep_right": -1, "ramp_speed_gain": 1,
        "ramp_cooperative": -1, "ramp_assertive": 1, "ramp_impatience": 1,
        "ramp_strategic": 1, "ramp_left_share": 1,
    }  # fmt: skip
    BOUNDS: ClassVar[dict[str, Range]] = {
        "main_lanes": (1, 5),
        "upstream_length": (100.0, 5000.0),
        "merge_length": (30.0, 2000.0),
        "downstream_length": (100.0, 10000.0),
        "ramp_length": (30.0, 5000.0),
        "ramp_angle": (1.0, 60.0),
        "ramp_speed": (0.2, 1.0),
        "main_keep_right": (0.0, 100.0),
        "main_speed_gain": (0.01, 100.0),
        "main_cooperative": (0.0, 1.0),
        "ramp_keep_right": (0.0, 100.0),
        "ramp_speed_gain": (0.01, 100.0),
        "ramp_cooperative": (0.0, 1.0),
        "ramp_assertive": (0.1, 100.0),
        "ramp_impatience": (-1.0, 1.0),
        "ramp_strategic": (0.0, 100.0),
        "ramp_left_share": (0.0, 1.0),
        "main_vph": (1, 3600),  # not 0: without main-road drivers no style to learn
        "ramp_vph": (0, 3600),
    }
    family: ClassVar[str] = "merge"

    def check_geometry(self) -> None:
        _not_longer(self, "ramp_length", "upstream_length", "a ramp")


@dataclass(frozen=True)
class TJunctionRanges(FamilyRanges):
    """Two T-junctions on one main road (networks/tjunction_*, styles of both)."""

    # lanes in the ego's direction (shipped 2) and the other way (shipped 1)
    main_lanes: Range = (2, 3)
    opp_lanes: Range = (1, 2)
    # m to the first junction (shipped 450) and between the two (shipped 400: the zone
    # where side-road traffic enters)
    upstream_length: Range = (350.0, 550.0)
    junction_spacing: Range = (300.0, 500.0)
    # m after the second junction, raised where needed so the route outlasts the horizon
    downstream_length: Range = (350.0, 600.0)
    # m and degrees off the perpendicular: the side roads (shipped 240 m at 0); 25
    # degrees keeps the two side roads apart at the smallest spacing
    side_length: Range = (150.0, 340.0)
    side_angle: Range = (-25.0, 25.0)
    # side-road speed / limit: shipped 13.89 / 16.67 = 0.83
    side_speed: Range = (0.7, 0.9)
    # through drivers: lcKeepRight 0 and speedGain 0.5 in both shipped regions; the share
    # of them entering the left lane carries the flip (tjunction_1 0.2, tjunction_2 0.85).
    # lcKeepRight up to 0.5 only: above it through traffic drifts right whatever lane it
    # entered, which erases that lane habit (a first draw up to 1 ranked B first everywhere)
    main_keep_right: Range = (0.0, 0.5)
    main_speed_gain: Range = (0.2, 1.0)
    left_share: Range = (0.1, 0.95)
    # side-road gap acceptance: tjunction_1 (timegap 1, impatience 0, sigma 0) to
    # tjunction_2 (0, 1, 1, ignoring the foe with probability 0.05); 0.1 at most (at 0.3
    # cars pulled out too late for any ego to react, the findings)
    side_timegap: Range = (0.0, 1.5)
    side_impatience: Range = (0.0, 1.0)
    side_sigma: Range = (0.0, 1.0)
    side_ignore_foe: Range = (0.0, 0.1)
    # veh/h: shipped 1000 east, 400 west, 200 left- and 100 right-turners per side road
    main_vph: Range = (800, 1300)
    opp_vph: Range = (250, 550)
    left_vph: Range = (100, 260)
    right_vph: Range = (50, 160)

    INTEGER: ClassVar[frozenset[str]] = frozenset(
        {"main_lanes", "opp_lanes", "main_vph", "opp_vph", "left_vph", "right_vph"}
    )
    STYLE: ClassVar[dict[str, int]] = {
        "main_keep_right": -1, "left_share": 1, "side_timegap": -1, "side_impatience": 1,
        "side_sigma": 1, "side_ignore_foe": 1,
    }  # fmt: skip
    BOUNDS: ClassVar[dict[str, Range]] = {
        "main_lanes": (1, 5),
        "opp_lanes": (1, 5),
        "upstream_length": (100.0, 5000.0),
        "junction_spacing": (100.0, 5000.0),
        "downstream_length": (100.0, 10000.0),
        "side_length": (30.0, 5000.0),
        "side_angle": (-40.0, 40.0),
        "side_speed": (0.2, 1.0),
        "main_keep_right": (0.0, 100.0),
        "main_speed_gain": (0.01, 100.0),
        "left_share": (0.0, 1.0),
        "side_timegap": (0.0, 10.0),
        "side_impatience": (-1.0, 1.0),
        "side_sigma": (0.0, 1.0),
        "side_ignore_foe": (0.0, 1.0),
        "main_vph": (1, 3600),  # not 0: the through drivers' lanes carry the flip
        "opp_vph": (0, 3600),
        "left_vph": (0, 3600),
        "right_vph": (0, 3600),
    }
    family: ClassVar[str] = "tjunction"

    def check_geometry(self) -> None:
        _not_longer(self, "side_length", "upstream_length", "a side road")
        # the side roads' ends, off the perpendicular, must not reach each other
        reach = self.side_length[1] * math.sin(math.radians(max(map(abs, self.side_angle))))
        if 2 * reach >= self.junction_spacing[0]:
            raise DLEError(
                f"tjunction ranges: side_length up to {self.side_length[1]:g} m at "
                f"{max(map(abs, self.side_angle)):g} degrees lets the two side roads cross "
                f"(junction_spacing from {self.junction_spacing[0]:g} m)"
            )


@dataclass(frozen=True)
class TJunctionHiddenRanges(TJunctionRanges):
    """The shipped hidden pair (networks/tjunction_hidden_*) as a continuum: every range
    pinned at its values (tjunction_1's road and drivers, side roads of 400 + 200 veh/h,
    a fifth of the through traffic "av" drivers), the global position sampled (GM routes
    by it), and one latent field, the declared pull_out probability, sampled: regions
    whose scenes look alike and call for more or less caution by degree."""

    speed_limit: Range = (16.67, 16.67)
    tau: Range = (1.5, 1.5)
    speed_mean: Range = (0.834, 0.834)
    aggression: Range = (0.0, 0.0)  # every style field is pinned: nothing to pull
    main_lanes: Range = (2, 2)
    opp_lanes: Range = (1, 1)
    upstream_length: Range = (450.0, 450.0)
    junction_spacing: Range = (400.0, 400.0)
    downstream_length: Range = (400.0, 400.0)
    side_length: Range = (240.0, 240.0)
    side_angle: Range = (0.0, 0.0)
    side_speed: Range = (0.833, 0.833)  # 13.89 m/s at 16.67
    main_keep_right: Range = (0.0, 0.0)
    main_speed_gain: Range = (0.5, 0.5)
    left_share: Range = (0.2, 0.2)
    side_timegap: Range = (1.0, 1.0)
    side_impatience: Range = (0.0, 0.0)
    side_sigma: Range = (0.0, 0.0)
    side_ignore_foe: Range = (0.0, 0.0)
    main_vph: Range = (1000, 1000)
    opp_vph: Range = (400, 400)
    left_vph: Range = (400, 400)
    right_vph: Range = (200, 200)
    # share of each through flow (both ways) driven by the "av" group (the main style):
    # the vehicles the pull_out is aimed at besides the ego, so that collect sees it
    av_share: Range = (0.2, 0.2)
    # the latent parameter: the probability that a side-road driver waiting at its stop
    # line pulls out in front of an approaching ego or av (the pair: 0 and 1)
    pull_out_prob: Range = (0.0, 0.6)

    BOUNDS: ClassVar[dict[str, Range]] = {"av_share": (0.0, 1.0), "pull_out_prob": (0.0, 1.0)}
    family: ClassVar[str] = "tjunction_hidden"
