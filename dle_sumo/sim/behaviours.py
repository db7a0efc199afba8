"""A region's declared behaviours (dle_sumo/regions/behaviours.py) applied to a running
simulation, once a decision period, by the env's session and by ``dle-sumo collect``.

``pull_out``: a driver of the listed vTypes, the first in line and standing within
``wait_range`` of a minor (yielding) approach's stop line, draws once for each target
that is the nearest vehicle on the junction's major approaches, ``within`` (a range of
distances) from it; with probability ``prob`` it gets SUMO's speed mode without "regard
right of way at intersections" (31 - 8) and enters as if the road were clear, until it
has left its approach. Before it goes, nothing about such a driver differs from one who
yields: that is what makes the style hidden.

``cut_in``: a driver of the listed vTypes on a lane that ends (no link onwards: an
on-ramp's acceleration lane) draws once for each target that is the nearest vehicle
behind it on the lane beside (to the left), ``within`` m back; with probability ``prob``
it changes into that lane at once with SUMO's lane-change mode 0 (TraCI's request
followed without regard to the others' gaps), ahead of the target. Until then it drives
as every driver of its group does.

``tailgate``: a driver of the listed vTypes that follows a target, at most ``behind`` m
behind it, while the target is ``within`` (a range of distances) from a junction with a
side road on one of its major approaches, draws once for that target; with probability
``prob`` it gets SUMO's speed mode without "regard safe speed" (31 - 1) and paces itself
on the traffic, not on the target: its own desired speed, or the speed of the car ahead
of the target if that is slower. A driver that does not expect a car with right of way
to slow for a side road, while nothing ahead gives it a reason to (``_close_leader``).
It drives so until the target has crossed the junction, is no longer its leader, or
has such a reason. An ego that keeps up with the traffic there meets nothing; one that
slows for a side-road car is run into from behind.

``cut_behind``: as ``tailgate``, but the driver is on a lane beside the target's, at most
``behind`` m behind it and faster by CUT_BEHIND_CLOSING m/s or more; if its draw says so,
it changes into the target's lane at once (lane-change mode 0) and paces itself as a
tailgater. Until then it is a car passing in the next lane, as in a region without it:
its threat shows only as it changes in, too late for an ego that has slowed to get away.
"""

from __future__ import annotations

import numpy as np

from dle_sumo.errors import DLEError
from dle_sumo.regions import MANIFEST, Region
from dle_sumo.regions.behaviours import MAX_RANGE

DEFAULT_SPEED_MODE = 31  # SUMO's: every check on
PULL_OUT_SPEED_MODE = DEFAULT_SPEED_MODE - 8  # bit 3 off: right of way at junctions ignored
TAILGATE_SPEED_MODE = DEFAULT_SPEED_MODE - 1  # bit 0 off: the safe speed to its leader ignored
DEFAULT_LANE_CHANGE_MODE = 1621  # SUMO's default (0b011001010101)
CUT_IN_LANE_CHANGE_MODE = 0  # TraCI's lane change followed whatever the gaps (bits 8-9: 0)
CUT_IN_DURATION = 3.0  # s: how long the requested lane change stays in force
# a target's leader nearer than CLOSE_AHEAD s (at the target's speed), or closed on
# within CLOSING s, is a reason to slow that a tailgater sees
CLOSE_AHEAD, CLOSING = 1.0, 5.0
# s: a tailgater paces itself on a car this near ahead of its target (at the target's
# speed, at least PACE_MIN m): one the target must keep behind
PACE_AHEAD, PACE_MIN = 2.5, 10.0
# m/s: a cut_behind driver must be at least this much faster than its target (a car that
# keeps up with the traffic is not one to pull in behind)
CUT_BEHIND_CLOSING = 2.5
# m/s: a driver slower than this at its stop line waits; one still rolling up to it does
# not pull out (an ego then meets only drivers it could see standing from afar)
STANDING = 0.5


SIDE_ROAD_JUNCTION = "a junction with a minor approach (a side road that yields)"


def ending_lanes(sumo) -> list[tuple[str, str]]:
    """(lane, the lane to its left) for each lane whose drivers must change out of it: no
    link onwards, on an edge whose next lane to the left goes on (an on-ramp's
    acceleration lane; not the lanes where the net ends, nor internal ones)."""
    found = []
    for edge in sumo.edge.getIDList():
        if edge.startswith(":"):
            continue
        lanes = [f"{edge}_{i}" for i in range(sumo.edge.getLaneNumber(edge))]
        onwards = [bool(sumo.lane.getLinks(lane)) for lane in lanes]
        found += [
            (lane, lanes[i + 1])
            for i, lane in enumerate(lanes[:-1])
            if not onwards[i] and onwards[i + 1]
        ]
    return found


class BehaviourRunner:
    """The behaviours of one region's simulation: its approach lanes, the draws made."""

    def __init__(self, region: Region):
        self.specs = region.behaviours
        self.manifest = region.folder / MANIFEST
        self.major: dict[str, list[tuple[str, float]]] = {}  # junction: (lane, length)
        self.minor: dict[str, list[tuple[str, float]]] = {}
        self.rng = np.random.default_rng(0)
        self.drawn: dict[tuple[int, str, str], bool] = {}
        self.going: dict[str, str] = {}  # driver -> the approach lane it pulls out of
        self.ending: list[tuple[str, str]] = []  # (lane that ends, the lane to its left)
        self.cutting: dict[str, str] = {}  # driver -> the ending lane it cuts in from
        # driver -> (its target, the target's approach lane, the junction it approaches)
        self.tailing: dict[str, tuple[str, str, str]] = {}

    def new_run(self, seed: int, sumo) -> None:
        """A new episode or collection run: fresh draws, seeded."""
        self.rng = np.random.default_rng(seed)
        self.drawn.clear()
        self.going.clear()
        self.cutting.clear()
        self.tailing.clear()
        if not self.major and not self.minor:
            self._approaches(sumo)
        self._check_net()  # every run: a session keeps the runner after a refusal

    def _approaches(self, sumo) -> None:
        """Each junction's incoming lanes, minor (only yielding links) or major, from SUMO."""
        for lane in sumo.lane.getIDList():
            links = sumo.lane.getLinks(lane) if not lane.startswith(":") else []
            if not links:
                continue
            junction = sumo.edge.getToJunction(sumo.lane.getEdgeID(lane))
            side = self.minor if not any(link[1] for link in links) else self.major
            side.setdefault(junction, []).append((lane, sumo.lane.getLength(lane)))
        self.ending = ending_lanes(sumo)

    def _check_net(self) -> None:
        """A behaviour whose net has nothing for it to act on is refused, not left idle:
        a region would otherwise study a hazard that never happens."""
        where = {
            "cut_in": (self.ending, "a lane that ends (an on-ramp's acceleration lane)"),
            "pull_out": (self.minor, "a minor approach (a side road that yields)"),
            "tailgate": (self.minor, SIDE_ROAD_JUNCTION),
            "cut_behind": (self.minor, SIDE_ROAD_JUNCTION),
        }
        for i, spec in enumerate(self.specs):
            found, what = where[spec.kind]
            if not found:
                raise DLEError(
                    f"{self.manifest}: field 'behaviour[{i}].kind' = {spec.kind!r} needs {what}, "
                    "and the region's net has none"
                )

    def apply(self, sumo) -> None:
        """Once a decision period: releases first (a released driver may draw anew for
        another target), then each declared behaviour in manifest order."""
        acting = self.going or self.cutting or self.tailing
        present = set(sumo.vehicle.getIDList()) if acting else set()
        self._release(sumo, present)
        self._release_tailing(sumo, present)
        kinds = {
            "pull_out": self._pull_out,
            "cut_in": self._cut_in,
            "tailgate": self._tailgate,
            "cut_behind": self._cut_behind,
        }
        for i, spec in enumerate(self.specs):
            kinds[spec.kind](sumo, i, spec)

    def _pull_out(self, sumo, i: int, spec) -> None:
        for junction, minors in self.minor.items():
            near = self._approaching(sumo, junction, spec)
            for lane, length in minors if near else []:
                driver = self._first_waiting(sumo, lane, length, spec)
                if driver is not None and self._draws(i, driver, near, spec.prob):
                    sumo.vehicle.setSpeedMode(driver, PULL_OUT_SPEED_MODE)
                    self.going[driver] = lane

    def _tailgate(self, sumo, i: int, spec) -> None:
        """Followers of targets near a junction with a side road stop heeding them, if
        their draw says so."""
        for target, lane, junction in self._unhindered(sumo, spec):
            driver, gap = sumo.vehicle.getFollower(target, spec.behind)
            if not driver or driver in self.tailing or gap > spec.behind:
                continue
            # the release reads the driver's leader: trigger only where that is the target
            mine = _leader(sumo, driver, spec.behind) == target
            if (
                mine
                and sumo.vehicle.getTypeID(driver) in spec.drivers
                and self._draws(i, driver, [target], spec.prob)
            ):
                self._start_tailing(sumo, driver, (target, lane, junction))

    def _cut_behind(self, sumo, i: int, spec) -> None:
        """Faster drivers close behind a target on a lane beside it change in behind it and
        stop heeding it, if their draw says so."""
        for target, lane, junction in self._unhindered(sumo, spec):
            v = sumo.vehicle.getSpeed(target)
            for mode in (0, 1):  # followers on the left, the right (bit 0 set: right)
                for driver, gap in sumo.vehicle.getNeighbors(target, mode):
                    if (
                        driver in self.tailing
                        or not 0.0 <= gap <= spec.behind
                        or sumo.vehicle.getSpeed(driver) < v + CUT_BEHIND_CLOSING
                        or sumo.vehicle.getTypeID(driver) not in spec.drivers
                        or not self._draws(i, driver, [target], spec.prob)
                    ):
                        continue
                    sumo.vehicle.setLaneChangeMode(driver, CUT_IN_LANE_CHANGE_MODE)
                    into = sumo.vehicle.getLaneIndex(target)
                    sumo.vehicle.changeLane(driver, into, CUT_IN_DURATION)
                    self._start_tailing(sumo, driver, (target, lane, junction))

    def _start_tailing(self, sumo, driver: str, of: tuple[str, str, str]) -> None:
        """The driver stops heeding ``of``'s target (target, its lane, the junction) and
        paces itself on the traffic until ``_release_tailing`` lets it heed again."""
        sumo.vehicle.setSpeedMode(driver, TAILGATE_SPEED_MODE)
        sumo.vehicle.setSpeed(driver, _pace(sumo, driver, of[0]))
        self.tailing[driver] = of

    def _unhindered(self, sumo, spec) -> list[tuple[str, str, str]]:
        """``_nearing_side_roads``' targets with no car close ahead (``_close_leader``): a
        reason to slow that a follower sees, so one it does not tailgate."""
        return [t for t in self._nearing_side_roads(sumo, spec) if not _close_leader(sumo, t[0])]

    def _nearing_side_roads(self, sumo, spec) -> list[tuple[str, str, str]]:
        """(target, its lane, the junction) for each target on a major approach ``within``
        from a junction that has a minor one."""
        near, far = spec.within
        return [
            (v, lane, junction)
            for junction in self.minor
            for to_go, v, lane in self._on_major(sumo, junction)
            if near <= to_go <= far and sumo.vehicle.getTypeID(v) in spec.targets
        ]

    def _on_major(self, sumo, junction: str) -> list[tuple[float, str, str]]:
        """(distance to the junction, vehicle, its lane) on the junction's major approaches."""
        return [
            (length - sumo.vehicle.getLanePosition(v), v, lane)
            for lane, length in self.major.get(junction, [])
            for v in sumo.lane.getLastStepVehicleIDs(lane)
        ]

    def _cut_in(self, sumo, i: int, spec) -> None:
        """Drivers on an ending lane whose nearest follower beside them is a target within
        ``within`` m change in front of it, if their draw says so."""
        for lane, beside in self.ending:
            ids = sumo.lane.getLastStepVehicleIDs(beside)
            behind = [(sumo.vehicle.getLanePosition(v), v) for v in ids]
            for driver in sumo.lane.getLastStepVehicleIDs(lane):
                if driver in self.cutting or sumo.vehicle.getTypeID(driver) not in spec.drivers:
                    continue
                pos = sumo.vehicle.getLanePosition(driver)
                target = _nearest_target(sumo, [(pos - p, v) for p, v in behind if p <= pos], spec)
                if target and self._draws(i, driver, target, spec.prob):
                    sumo.vehicle.setLaneChangeMode(driver, CUT_IN_LANE_CHANGE_MODE)
                    sumo.vehicle.changeLane(driver, int(beside.rsplit("_", 1)[1]), CUT_IN_DURATION)
                    self.cutting[driver] = lane

    def _approaching(self, sumo, junction: str, spec) -> list[str]:
        """The vehicle nearest the junction on its major approaches, if it is a target
        between ``within``'s ends from it: a driver misjudges the car it would yield to
        first, not one behind it."""
        found = [(dist, v) for dist, v, _ in self._on_major(sumo, junction)]
        return _nearest_target(sumo, found, spec)

    def _first_waiting(self, sumo, lane: str, length: float, spec) -> str | None:
        ids = sumo.lane.getLastStepVehicleIDs(lane)
        if not ids:
            return None
        pos = {v: sumo.vehicle.getLanePosition(v) for v in ids}
        first = max(ids, key=pos.__getitem__)
        waiting = length - pos[first] <= spec.wait_range and sumo.vehicle.getSpeed(first) < STANDING
        return first if waiting and sumo.vehicle.getTypeID(first) in spec.drivers else None

    def _draws(self, i: int, driver: str, targets: list[str], prob: float) -> bool:
        """One draw per (behaviour, driver, target), kept: a driver decides once per car."""
        for target in targets:
            key = (i, driver, target)
            if key not in self.drawn:
                self.drawn[key] = bool(self.rng.random() < prob)
        return any(self.drawn[(i, driver, t)] for t in targets)

    def _release(self, sumo, present: set[str]) -> None:
        """Drivers that have left their approach (or their ending lane) get SUMO's default
        speed mode (lane-change mode) back."""
        for acting, restore in (
            (self.going, lambda d: sumo.vehicle.setSpeedMode(d, DEFAULT_SPEED_MODE)),
            (self.cutting, lambda d: sumo.vehicle.setLaneChangeMode(d, DEFAULT_LANE_CHANGE_MODE)),
        ):
            for driver, lane in list(acting.items()):
                if driver not in present:
                    del acting[driver]
                elif sumo.vehicle.getLaneID(driver) != lane and not sumo.vehicle.getRoadID(
                    driver
                ).startswith(":"):
                    restore(driver)
                    del acting[driver]

    def _release_tailing(self, sumo, present: set[str]) -> None:
        """Tailgaters whose target has crossed the junction, is no longer their leader,
        or has a reason to slow get SUMO's own speed control back; the others pace again."""
        for driver, (target, lane, junction) in list(self.tailing.items()):
            if driver not in present:
                del self.tailing[driver]
                continue
            on_lane = target in present and (
                sumo.vehicle.getLaneID(target) == lane
                or sumo.vehicle.getRoadID(target).startswith(f":{junction}_")  # crossing it
            )
            heeded = on_lane and (
                _leader(sumo, driver, MAX_RANGE) != target or _close_leader(sumo, target)
            )
            if not on_lane or heeded:
                sumo.vehicle.setSpeed(driver, -1)
                sumo.vehicle.setSpeedMode(driver, DEFAULT_SPEED_MODE)
                sumo.vehicle.setLaneChangeMode(driver, DEFAULT_LANE_CHANGE_MODE)
                del self.tailing[driver]
            else:
                sumo.vehicle.setSpeed(driver, _pace(sumo, driver, target))


def _ahead(sumo, vehicle: str, within: float) -> tuple[str, float]:
    """(the vehicle's leader, the gap) within ``within`` m, ("", inf) if none: SUMO's
    lookahead may reach further, so its gap is checked."""
    found = sumo.vehicle.getLeader(vehicle, within)
    return (found[0], found[1]) if found and found[0] and found[1] <= within else ("", np.inf)


def _leader(sumo, vehicle: str, within: float) -> str:
    """The vehicle's leader within ``within`` m ("" if none)."""
    return _ahead(sumo, vehicle, within)[0]


def _pace(sumo, driver: str, target: str) -> float:
    """A tailgater's speed: its own desired speed, or the speed of the car ahead of its
    target if slower (within PACE_AHEAD s): it expects the target to keep up with the
    traffic ahead, not to slow below it. (SUMO's getAllowedSpeed is the lane's limit
    times the driver's speed factor: 12.9-13.6 m/s for the tailgate pair's drivers.)"""
    own = min(sumo.vehicle.getAllowedSpeed(driver), sumo.vehicle.getMaxSpeed(driver))
    reach = max(sumo.vehicle.getSpeed(target) * PACE_AHEAD, PACE_MIN)
    ahead = _leader(sumo, target, reach)
    return min(own, sumo.vehicle.getSpeed(ahead)) if ahead else own


def _close_leader(sumo, vehicle: str) -> str:
    """Its leader if it gives the vehicle a reason to slow that a follower sees: nearer
    than CLOSE_AHEAD s at the vehicle's speed, or closing on within CLOSING s."""
    v = sumo.vehicle.getSpeed(vehicle)
    leader, gap = _ahead(sumo, vehicle, max(v * CLOSING, PACE_MIN))
    if not leader:
        return ""
    closing = v - sumo.vehicle.getSpeed(leader)
    near = gap <= v * CLOSE_AHEAD or (closing > 0 and gap <= closing * CLOSING)
    return leader if near else ""


def _nearest_target(sumo, found: list[tuple[float, str]], spec) -> list[str]:
    """The nearest of ``found`` (distance, vehicle), if it is a target between ``within``'s
    ends: a driver misjudges the car it would yield to (or cut in ahead of) first."""
    if not found:
        return []
    dist, nearest = min(found)
    near, far = spec.within
    is_target = sumo.vehicle.getTypeID(nearest) in spec.targets
    return [nearest] if is_target and near <= dist <= far else []
