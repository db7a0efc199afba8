"""``dle-sumo check-regions``: two scripted ego policies whose ranking flips within a pair.

The study needs regions of one pair that call for different driving. This check runs two
fixed, documented ego policies (and a parked car, for scale) through the Gymnasium env on
paired seeds (episode k of every policy starts from the same traffic state, seed and ego
spawn) and reports, per region and policy, the mean episode return with its standard
error, the driving score D (``metrics.driving_score``: 0 the parked car, 1 the better
rule), the collision rate, the share of episodes that pass the region, the mean speed,
the distance along the route (``metrics.driving``) and the cut-ins per episode: merging
or turning vehicles (whose route starts off the ego's route) that newly become the ego's
leader on its lane within ``CUTIN_RANGE`` m. A region's winner is named only where the
paired difference of returns lies outside its ``metrics.CI_LEVEL`` interval.

Policies (functions of ``(obs, info, sumo, region=None) -> action``):

- ``keep_lane`` (policy A): keep the lane, cruise at the speed limit, brake only for the
  current leader (gap rule below).
- ``anticipate`` (policy B): before the end of the region's conflict zone move to the
  leftmost lane when the gaps there allow it, then drive as A.
- ``park``: the action "slower" at every decision (down to a standstill and staying
  there): what a learner that learned nothing but caution would score.
- ``cautious`` (policy C, compared where a manifest's ``rules`` or ``--rules`` names it:
  the hidden-style pairs): as A, but near a junction whose side road holds a car at its
  stop line approach at ``cautious_speed``, and brake to stop before the junction while
  one pulls out; and keep a gap to a car that must merge into the ego's lane from an
  ending lane (networks/README.md, "A hidden-style pair").
- ``cautious_unfollowed`` (policy F, by ``--rules``): as C, but as A while a car follows
  within ``FOLLOW_NEAR`` m: a driver without context that reads the follower's gap; over the
  tailgate pair, where slowing is hit from behind, it earns 0.45 % less than the best
  rule in each region.
- ``cautious_clear_behind`` (policy H, by ``--rules``): as F, reading the lanes beside the
  ego's as well (any car within ``FOLLOW_NEAR`` m behind): the rule without context for
  tjunction_blindside, whose region-1 followers may change in from the next lane.

The rules read ``info["speed"]``, ``info["ego_lane"]``, ``info["ego_route_pos"]`` and the
region's manifest: ``region`` where the caller has it (a generated region's id names no
shipped folder), else loaded by ``info["region"]``. The leader and the gaps in the left
lane (and the followers F and H read) are not in ``info``; they are read from the env's
simulation (libsumo, one per process, or traci under sumo-gui: ``DLESumoEnv.sumo``, passed
as ``sumo``), which an env field ``info["leader"] = (id, gap, speed)`` and
``info["left_gaps"] = (lead gap, lead speed, follow gap, follow speed)`` would replace.
"""

from __future__ import annotations

import argparse
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from functools import cache

import gymnasium
import libsumo
import numpy as np
from tqdm import tqdm

import dle_sumo.env  # noqa: F401  (registers the env)
from dle_sumo.env.config import EnvConfig
from dle_sumo.env.crashes import share, tally
from dle_sumo.env.reward import REWARD_MODES, RewardConfig
from dle_sumo.errors import DLEError, nonneg_int, positive_int
from dle_sumo.experiments.common.metrics import (
    CI_LEVEL,
    better_rule,
    driving,
    driving_scores,
    paired_winner,
    pass_line,
)
from dle_sumo.experiments.common.runner import EpisodeStats, run_episode
from dle_sumo.regions import (
    Region,
    distinct_regions,
    load_region,
    regions_of_pair,
    shipped_pairs,
)
from dle_sumo.regions.manifest import RULE_LETTERS
from dle_sumo.sim.behaviours import ending_lanes
from dle_sumo.sim.session import EGO
from dle_sumo.spec import FASTER, IDLE, LANE_LEFT, SLOWER

LOOKAHEAD = 150.0  # m: the leader is searched this far ahead
CUTIN_RANGE = 50.0  # m: a new leader closer than this counts as a cut-in
# Gap rule of the leader-following controller: brake (one speed level) when the gap is
# below MIN_GAP + HEADWAY * v + (v^2 - v_leader^2) / (2 * BRAKE); a speed level is about
# 2.8 m/s a second, so BRAKE is what the ego can count on.
MIN_GAP, HEADWAY, BRAKE = 4.0, 1.2, 2.2
SPEED_BAND = 1.4  # m/s: accelerate below limit - band


@cache
def _region(region_id: str) -> Region:
    return load_region(region_id)


# -- the two scripted policies ---------------------------------------------------------
def follow_leader(info: dict, sumo=libsumo, region: Region | None = None) -> int:
    """Cruise at the speed limit; brake only for the current leader on the ego's lane."""
    region = region or _region(info["region"])
    v = float(info["speed"])
    leader = sumo.vehicle.getLeader(EGO, LOOKAHEAD)
    if leader and leader[0]:
        held = _gap_rule(v, leader[1], sumo.vehicle.getSpeed(leader[0]))
        if held is not None:
            return held
    if v < region.speed_limit - SPEED_BAND:
        return FASTER
    return IDLE


def _gap_rule(v: float, gap: float, v_lead: float) -> int | None:
    """Brake when the gap to a car ahead is short, hold the speed when it is closing."""
    needed = MIN_GAP + HEADWAY * v + max(0.0, v * v - v_lead * v_lead) / (2 * BRAKE)
    if gap < needed:
        return SLOWER
    if gap < needed + 8.0 and v > v_lead:
        return IDLE
    return None


def _left_lane_free(v: float, sumo=libsumo) -> bool:
    """Gaps to the nearest leader and follower in the lane to the left are safe."""
    for vid, gap in sumo.vehicle.getNeighbors(EGO, 2):  # mode 2: left leaders
        if gap < 8.0 + 1.6 * max(0.0, v - sumo.vehicle.getSpeed(vid)):
            return False
    for vid, gap in sumo.vehicle.getNeighbors(EGO, 0):  # mode 0: left followers
        if gap < 8.0 + 2.0 * max(0.0, sumo.vehicle.getSpeed(vid) - v):
            return False
    return True


def keep_lane(obs, info: dict, sumo=libsumo, region: Region | None = None) -> int:
    """Policy A: keep the lane and the speed, brake only for the current leader."""
    return follow_leader(info, sumo, region)


def anticipate(obs, info: dict, sumo=libsumo, region: Region | None = None) -> int:
    """Policy B: move to the leftmost lane before the end of the conflict zone, then as A."""
    region = region or _region(info["region"])
    action = follow_leader(info, sumo, region)
    lane = int(info["ego_lane"])
    if lane < 0 or info["ego_route_pos"] >= region.ego.conflict_zone[1] or action == SLOWER:
        return action
    edge = sumo.vehicle.getRoadID(EGO)
    if lane < sumo.edge.getLaneNumber(edge) - 1 and _left_lane_free(float(info["speed"]), sumo):
        return LANE_LEFT
    return action


def park(obs, info: dict, sumo=libsumo, region: Region | None = None) -> int:
    """The parked car: "slower" at every decision; the floor of the driving score D."""
    return SLOWER


# -- policy C: the cautious rule of the hidden-style pair -------------------------------
APPROACH = 80.0  # m: C heeds the next junction's minor roads from this far before it
WAIT_RANGE = 20.0  # m: a minor-road car this close to its stop line waits (or arrives)
STOP_MARGIN = 3.0  # m: C stops this far before the junction when one pulls out
ALONGSIDE = 10.0  # m: a merging car this far behind the ego's front is still beside it
PULL_OUT_NEAR = 25.0  # m: the nearest pull-out C expects where a region declares none
LEVELS = EnvConfig().speed_levels  # the env's default levels: C brakes one a decision
PULL_OUT = (8.0, 0.3)  # a car this close (m) to its stop line, accelerating (m/s^2)
LEVEL_SLACK = 0.065  # m/s: C holds its approach level up to this much above it (8.4 for 8.335)


def cautious_speed(region: Region) -> float:
    """C's approach speed while a side-road car waits: the highest speed level from which
    the ego, braking one level a decision after a decision's delay, stops STOP_MARGIN
    short of a car that pulls out at the nearest distance the region's pull_out
    behaviours declare (``within``'s near end; PULL_OUT_NEAR without one): 8.33 m/s for
    25 m, 5.56 for 15 m. The same in both regions of a pair, whose manifests differ only
    in ``prob``: C is one fixed rule."""
    near = min(
        (b.within[0] for b in region.behaviours if b.kind == "pull_out"), default=PULL_OUT_NEAR
    )
    step = region.speed_limit / (LEVELS - 1)
    decel = step / region.decision_period
    level = 0.0
    for k in range(1, LEVELS):
        v = k * step
        if v * region.decision_period + v * v / (2 * decel) + STOP_MARGIN > near:
            break
        level = v
    return level + LEVEL_SLACK


def _side_traffic(sumo=libsumo) -> tuple[float, bool, bool] | None:
    """(the ego's distance to the junction its lane ends in, a car waits at a minor
    (yielding) approach's stop line, a car from one is on the junction), the ego being
    within APPROACH of it; else None. Read from SUMO's links, not from the region."""
    lane, edge = sumo.vehicle.getLaneID(EGO), sumo.vehicle.getRoadID(EGO)
    if not lane or edge.startswith(":"):
        return None
    dist = sumo.lane.getLength(lane) - sumo.vehicle.getLanePosition(EGO)
    if dist > APPROACH:
        return None
    waiting = crossing = False
    for side in sumo.junction.getIncomingEdges(sumo.edge.getToJunction(edge)):
        for i in range(sumo.edge.getLaneNumber(side) if side != edge else 0):
            minor = f"{side}_{i}"
            links = [link for link in sumo.lane.getLinks(minor) if not link[1]]
            if not links:
                continue
            length = sumo.lane.getLength(minor)
            to_line = {
                v: length - sumo.vehicle.getLanePosition(v)
                for v in sumo.lane.getLastStepVehicleIDs(minor)
            }
            waiting = waiting or any(d < WAIT_RANGE for d in to_line.values())
            crossing = (
                crossing
                or any(sumo.lane.getLastStepVehicleNumber(link[4]) for link in links)
                or any(
                    d < PULL_OUT[0] and sumo.vehicle.getAcceleration(v) > PULL_OUT[1]
                    for v, d in to_line.items()
                )
            )
    return dist, waiting, crossing


def _merging_ahead(sumo=libsumo) -> tuple[float, float] | None:
    """(gap, speed) of the nearest car ahead of or beside the ego that must change into
    its lane: on the ending lane to its right (an on-ramp's acceleration lane,
    ``sim.behaviours.ending_lanes``), or on an approach that feeds such a lane right of
    the one the ego enters next (its position projected by distance to the junction).
    Read from SUMO's lanes and links, not from the region."""
    lane, edge = sumo.vehicle.getLaneID(EGO), sumo.vehicle.getRoadID(EGO)
    if not lane or edge.startswith(":"):
        return None
    ending = {left: right for right, left in _ending_lanes(sumo)}  # lane -> ending lane right of it
    own = sumo.vehicle.getLanePosition(EGO)
    cars = []
    if lane in ending:
        ids = sumo.lane.getLastStepVehicleIDs(ending[lane])
        cars += [(sumo.vehicle.getLanePosition(v) - own, v) for v in ids]
    to_end, nxt = sumo.lane.getLength(lane) - own, sumo.vehicle.getNextLinks(EGO)
    fed = ending.get(nxt[0][0]) if nxt else None
    if fed and to_end <= LOOKAHEAD:
        for side in sumo.junction.getIncomingEdges(sumo.edge.getToJunction(edge)):
            if side == edge or side.startswith(":"):
                continue
            for i in range(sumo.edge.getLaneNumber(side)):
                feeder = f"{side}_{i}"
                if not any(k[0] == fed for k in sumo.lane.getLinks(feeder)):
                    continue
                length = sumo.lane.getLength(feeder)
                cars += [
                    (to_end - (length - sumo.vehicle.getLanePosition(v)), v)
                    for v in sumo.lane.getLastStepVehicleIDs(feeder)
                ]
    ahead = [(d - sumo.vehicle.getLength(v), v) for d, v in cars if d > -ALONGSIDE]
    if not ahead:
        return None
    gap, nearest = min(ahead)
    return max(gap, 0.0), sumo.vehicle.getSpeed(nearest)


def _ending_lanes(sumo) -> tuple[tuple[str, str], ...]:
    """``ending_lanes`` of the loaded net, scanned once per net file."""
    return _ending_lanes_of(sumo.simulation.getOption("net-file"), sumo)


@cache
def _ending_lanes_of(net: str, sumo) -> tuple[tuple[str, str], ...]:
    return tuple(ending_lanes(sumo))


def cautious(obs, info: dict, sumo=libsumo, region: Region | None = None) -> int:
    """Policy C: as A, but approach a junction at ``cautious_speed`` while a side-road car
    waits at its stop line, and brake to stop before it while one pulls out; and keep the
    gap to a car beside it on an ending lane ahead as if it were its leader already: what
    expecting drivers who do not yield (or cut in) means."""
    region = region or _region(info["region"])
    action = follow_leader(info, sumo, region)
    v, v_cautious = float(info["speed"]), cautious_speed(region)
    merging = _merging_ahead(sumo)
    if merging is not None and action != SLOWER:
        # kept like a leader's gap, down to the cautious speed: a car that waits at the
        # end of its lane would otherwise hold the ego (and itself) for good
        held = _gap_rule(v, *merging)
        if held == SLOWER and v <= v_cautious:
            held = IDLE
        action = action if held is None else held
    found = _side_traffic(sumo)
    if action == SLOWER or found is None:
        return action
    dist, waiting, crossing = found
    if crossing and v + v * v / (2 * BRAKE) + STOP_MARGIN > dist:
        return SLOWER  # to a stop if need be: the crossing car clears within the stall rule's 5 s
    if (waiting or crossing) and v > v_cautious:
        return SLOWER
    if (waiting or crossing) and action == FASTER and v >= v_cautious - SPEED_BAND:
        return IDLE
    return action


# -- policy F: the cautious rule where no car follows close --------------------------------
FOLLOW_NEAR = 20.0  # m: F drives as A while a car follows the ego this close


def _followed(sumo, beside: bool) -> bool:
    """A car within FOLLOW_NEAR m behind the ego in its lane, or with ``beside`` in a lane
    next to it (SUMO's followers on the right and the left; one alongside, at a negative
    gap, is beside the ego, not behind it)."""
    found = sumo.vehicle.getFollower(EGO, FOLLOW_NEAR)
    if found and found[0] and found[1] <= FOLLOW_NEAR:
        return True
    sides = (0, 1) if beside else ()
    return any(
        0.0 <= gap <= FOLLOW_NEAR for m in sides for _, gap in sumo.vehicle.getNeighbors(EGO, m)
    )


def cautious_unfollowed(obs, info: dict, sumo=libsumo, region: Region | None = None) -> int:
    """Policy F: C, but A while a car follows within FOLLOW_NEAR m. A rule without context
    that reads what the scene does show, the follower's gap: it slows for a side-road car
    only where no follower can run into it. On tjunction_tailgate it is near-optimal in
    both regions, which a comparison of A with C alone does not reveal (networks/README.md)."""
    rule = keep_lane if _followed(sumo, beside=False) else cautious
    return rule(obs, info, sumo, region)


def cautious_clear_behind(obs, info: dict, sumo=libsumo, region: Region | None = None) -> int:
    """Policy H: F that also reads the lanes beside the ego's, where tjunction_blindside's
    region-1 drivers change in behind a car that slows (networks/README.md)."""
    rule = keep_lane if _followed(sumo, beside=True) else cautious
    return rule(obs, info, sumo, region)


POLICIES = {"A keep_lane": keep_lane, "B anticipate": anticipate}  # the rules compared
PARK = "park"
SCRIPTED = {**POLICIES, PARK: park}  # what each region is driven by
# every rule --rules may name (by its letter); C, F and H only for the hidden-style pairs,
# whose comparison is A against C: adding them to POLICIES would change every region's report
RULES = {
    **POLICIES,
    "C cautious": cautious,
    "F cautious_unfollowed": cautious_unfollowed,
    "H cautious_clear_behind": cautious_clear_behind,
}
if sorted(name.split()[0] for name in RULES) != sorted(RULE_LETTERS):  # a manifest names them
    raise TypeError(f"RULES {list(RULES)} and the manifests' RULE_LETTERS {RULE_LETTERS} differ")
DEFAULT_RULES = ("A keep_lane", "B anticipate")  # POLICIES, the comparison of every pair


def add_rules_argument(p: argparse.ArgumentParser, role: str, default: str) -> None:
    """``--rules A C``: two of RULES by letter, for the commands that drive scripted rules."""
    p.add_argument(
        "--rules",
        nargs=2,
        metavar="LETTER",
        help=f"the two rules {role}: {', '.join(RULES)} (default: {default})",
    )


def rules_named(letters) -> tuple[str, str]:
    """The two RULES named by their letters (``["A", "C"]``)."""
    by_letter = {name.split()[0]: name for name in RULES}
    if len(letters) != 2 or len(set(letters)) != 2 or not set(letters) <= set(by_letter):
        raise DLEError(f"--rules: two different letters of {sorted(by_letter)}, got {letters}")
    return by_letter[letters[0]], by_letter[letters[1]]


# -- cut-ins: merging / turning vehicles that become the ego's leader -------------------
class CutInCounter:
    """Counts, once per decision, new leaders of the ego that entered its lane from a
    ramp or side road (their route starts off the ego's route), not because the ego
    itself changed lanes."""

    def __init__(self, region: Region):
        self.route = set(region.ego.route)
        self.reset()

    def reset(self) -> None:
        self.leader: str | None = None
        self.seen: set[str] = set()
        self.count = 0

    def update(self, ego_changed_lane: bool) -> None:
        found = libsumo.vehicle.getLeader(EGO, CUTIN_RANGE)
        leader = found[0] if found and found[0] else None
        if (
            leader
            and leader != self.leader
            and leader not in self.seen
            and not ego_changed_lane
            and libsumo.vehicle.getRoute(leader)[0] not in self.route
        ):
            self.count += 1
            self.seen.add(leader)
        self.leader = leader


# -- the comparison --------------------------------------------------------------------
@dataclass
class PolicyResult:
    episodes: list[EpisodeStats]
    cutins: np.ndarray
    zone_end: float | None  # metrics.pass_line: an episode past it passes the region

    @property
    def returns(self) -> np.ndarray:
        return np.array([e.reward for e in self.episodes])

    def summary(self) -> dict:
        n, returns = len(self.episodes), self.returns
        records: list = [e.crash for e in self.episodes]
        return {
            "mean_return": float(returns.mean()),
            "se_return": float(returns.std(ddof=1) / math.sqrt(n)) if n > 1 else 0.0,
            "collision_rate": float(np.mean([e.crashed for e in self.episodes])),
            "rear_end_rate": share(records, "rear_end"),
            "crashes": tally(records),
            "cutins_per_episode": float(self.cutins.mean()),
            "mean_steps": float(np.mean([e.steps for e in self.episodes])),
            **driving(self.episodes, self.zone_end),
            "episodes": n,
        }


def run_policy(
    env, region: Region, policy, episodes: int, seed: int, on_episode: Callable | None = None
) -> PolicyResult:
    """``episodes`` episodes of a scripted policy on seeds seed + k; ``on_episode(k)``
    after each (a progress bar)."""
    # the env's copy of the region: its ego route is filled in where the manifest routes it
    region = next((r for r in env.unwrapped.regions if r.id == region.id), region)
    counter = CutInCounter(region)
    runs, cutins = [], []

    def count(obs, action, reward, next_obs, terminated, truncated, info):
        if not info["passed"] and not info["crashed"]:
            counter.update(bool(info["lane_changed"]))

    for k in range(episodes):
        counter.reset()
        runs.append(
            run_episode(
                env,
                lambda obs, info: policy(obs, info, region=region),
                seed=seed + k,
                options={"region": region.id},
                on_step=count,
            )
        )
        cutins.append(counter.count)
        if on_episode is not None:
            on_episode(k)
    return PolicyResult(runs, np.array(cutins), pass_line(region))


def compare_policies(
    region: str | Region,
    episodes: int = 100,
    seed: int = 0,
    env=None,
    progress: bool = False,
    rules: tuple[str, str] | None = None,
) -> dict:
    """Both rules (names in RULES; the region's manifest's, A and B by default, unless
    told) and the parked car on the same seeds in one region.

    Returns ``{"region", "policies": {rule: summary}, "park": summary, "winner", "ahead",
    "diff", "diff_se", "diff_ci", "ci_level"}``: diff is the paired mean of return(A) -
    return(B), diff_se its standard error and diff_ci the half-width of its ``ci_level``
    interval; winner the better rule where that interval excludes 0, else None (no
    clear winner); ahead the rule of the higher mean either way. Each summary has its
    driving score ``D`` (the parked car's 0, the better rule's 1).
    """

    region = region if isinstance(region, Region) else load_region(region)
    rules = rules or rules_named(region.rules)
    own = env is None
    if own:
        env = gymnasium.make("DLESumo-v0", region=str(region.folder))
    driven = {**{name: RULES[name] for name in rules}, PARK: park}
    bar = tqdm(
        total=len(driven) * episodes,
        desc=f"scripted {region.id}",
        unit="episode",
        disable=not progress,
        leave=None,
    )
    try:
        results = {}
        for name, policy in driven.items():
            bar.set_postfix_str(name)
            results[name] = run_policy(env, region, policy, episodes, seed, lambda _: bar.update())
    finally:
        bar.close()
        if own:
            env.close()
    summaries = {name: res.summary() for name, res in results.items()}
    scores = driving_scores({name: s["mean_return"] for name, s in summaries.items()}, rules, PARK)
    for name, s in summaries.items():
        s["D"] = scores[name]
    (name_a, res_a), (name_b, res_b) = ((n, results[n]) for n in rules)
    paired = paired_winner(res_a.returns - res_b.returns, (name_a, name_b))
    park_summary = summaries.pop(PARK)
    ahead = better_rule(summaries, rules)
    return {
        "region": region.id,
        "policies": summaries,
        "park": park_summary,
        "ahead": ahead,
        "compared": f"{name_a.split()[0]} - {name_b.split()[0]}",
        **paired,
    }


def check_regions(
    regions: list[Region],
    episodes: int,
    seed: int,
    config: EnvConfig | None = None,
    progress: bool = False,
    rules: tuple[str, str] | None = None,
) -> list[dict]:
    """compare_policies for each region, sharing one env (one SUMO)."""

    env = gymnasium.make(
        "DLESumo-v0", region=[str(r.folder) for r in regions], config=config or EnvConfig()
    )
    try:
        return [compare_policies(r, episodes, seed, env, progress, rules) for r in regions]
    finally:
        env.close()


def check_pair(pair: str, episodes: int, seed: int, config: EnvConfig | None = None) -> list[dict]:
    """compare_policies for each region of a shipped pair."""
    return check_regions(regions_of_pair(pair), episodes, seed, config)


def _cell(value, fmt: str) -> str:
    return "n/a" if value is None else format(value, fmt)


def markdown_table(results: list[dict]) -> str:
    lines = [
        "| region | policy | mean return ± s.e. | D | collision rate | passes | mean speed "
        "| distance | cut-ins / episode | wins |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for res in results:
        for name, s in [*res["policies"].items(), (PARK, res["park"])]:
            lines.append(
                f"| {res['region']} | {name} | {s['mean_return']:.3f} ± {s['se_return']:.3f} "
                f"| {_cell(s['D'], '.2f')} | {s['collision_rate']:.1%} "
                f"| {_cell(s['pass_rate'], '.0%')} | {s['mean_speed']:.1f} m/s "
                f"| {s['distance']:.0f} m | {s['cutins_per_episode']:.2f} "
                f"| {'yes' if name == res['winner'] else ''} |"
            )
    lines.append("")
    lines += [verdict_line(res) for res in results]
    lines.append(
        "\nD: (G - G_park) / (G_rule - G_park) on the same seeds (0 a parked car, 1 the "
        "better rule); passes: episodes whose ego got past the end of the region's conflict "
        "zone without a collision; distance: along the ego's route."
    )
    return "\n".join(lines)


def verdict_line(res: dict) -> str:
    """A region's paired comparison: the winner only outside the interval."""
    n = res["policies"][next(iter(res["policies"]))]["episodes"]
    level = f"{int(100 * res['ci_level'])} %"
    compared = res.get("compared", "A - B")
    if res["diff_ci"] is None:
        return (
            f"- {res['region']}: {compared} = {res['diff']:+.3f} (1 episode: no interval, "
            f"no winner named; give --episodes 2 or more)"
        )
    found = f"winner {res['winner']}" if res["winner"] else "no clear winner"
    return (
        f"- {res['region']}: {compared} = {res['diff']:+.3f} ± {res['diff_ci']:.3f} ({level} "
        f"interval, paired, {n} episodes{_in_se(res)}): {found}"
    )


def _in_se(res: dict) -> str:
    """The paired difference in standard errors (none where they are 0)."""
    return f"; {abs(res['diff']) / res['diff_se']:.1f} s.e." if res["diff_se"] else ""


def flip_verdict(found: list[dict]) -> str:
    """Whether the rules' ranking differs between the regions, on clear winners only."""
    names = ", ".join(r["region"] for r in found)
    if len(found) == 1:
        return f"one region ({names}), no ranking to flip"
    winners = {r["winner"] for r in found if r["winner"]}
    unclear = [r["region"] for r in found if not r["winner"]]
    tail = f"; no clear winner in {', '.join(unclear)}" if unclear else ""
    if len(winners) > 1:
        return f"the ranking flips between {names}{tail}"
    if not unclear:
        return f"the ranking does NOT flip between {names} (the same rule wins in all)"
    return f"the ranking is unclear between {names}{tail}"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "regions",
        nargs="*",
        metavar="REGION",
        help="region folders or names, any number (compared as one group); or --pair",
    )
    p.add_argument("--pair", help="a pair of shipped regions, or all (the default without REGION)")
    p.add_argument(
        "--episodes", type=positive_int, default=100, help="episodes per policy and region"
    )
    p.add_argument("--seed", type=nonneg_int, default=0, help="first seed; episode k uses seed + k")
    add_rules_argument(p, "compared", "each region's manifest's 'rules', A B unless it says")
    p.add_argument(
        "--reward",
        choices=REWARD_MODES,
        default=RewardConfig.mode,
        help="the env's reward: the paper's [0, 1] mapping (default) or the raw weighted sum",
    )
    p.add_argument(
        "--progress",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="a progress bar per region (default on; --no-progress hides it)",
    )


def groups_of(args: argparse.Namespace) -> list[tuple[str, list[Region]]]:
    """What to compare: the given regions as one group, or the shipped pairs."""
    if args.regions and args.pair is not None:
        raise DLEError("check-regions: give REGION folders or names, or --pair, not both")
    if args.regions:
        regions = distinct_regions(args.regions, "check-regions")
        return [("regions", regions)]
    pairs = shipped_pairs() if args.pair in (None, "all") else [args.pair]
    return [(f"pair {pair}", regions_of_pair(pair)) for pair in pairs]


def main(args: argparse.Namespace) -> int:
    if args.episodes <= 0:
        raise DLEError(f"--episodes must be positive, got {args.episodes}")
    groups = groups_of(args)  # unknown regions or pairs fail before any episode
    rules = rules_named(args.rules) if args.rules else None
    results = []
    start = time.perf_counter()
    config = EnvConfig(reward=RewardConfig(mode=args.reward))
    for label, regions in groups:
        found = check_regions(regions, args.episodes, args.seed, config, args.progress, rules)
        results += found
        print(f"{label}: {flip_verdict(found)}")
    print()
    print(markdown_table(results))
    print(
        f"\n({args.reward} reward, {args.episodes} episodes per policy and region, "
        f"seeds {args.seed}..{args.seed + args.episodes - 1}; winners at the "
        f"{int(100 * CI_LEVEL)} % level of the paired difference; "
        f"{time.perf_counter() - start:.0f} s)"
    )
    return 0
