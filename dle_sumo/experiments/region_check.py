"""``dle-sumo check-regions``: two scripted ego policies whose ranking flips within a pair.

The study needs regions of one pair that call for different driving. This check runs two
fixed, documented ego policies through the Gymnasium env on paired seeds (episode k of
both policies starts from the same traffic state, seed and ego spawn) and reports, per
region and policy, the mean episode return with its standard error, the collision rate
and the cut-ins per episode: merging or turning vehicles (whose route starts off the
ego's route) that newly become the ego's leader on its lane within ``CUTIN_RANGE`` m.

Policies (functions of ``(obs, info, sumo, region=None) -> action``):

- ``keep_lane`` (policy A): keep the lane, cruise at the speed limit, brake only for the
  current leader (gap rule below).
- ``anticipate`` (policy B): before the end of the region's conflict zone move to the
  leftmost lane when the gaps there allow it, then drive as A.

Both read ``info["speed"]``, ``info["ego_lane"]``, ``info["ego_route_pos"]`` and the
region's manifest: ``region`` where the caller has it (a generated region's id names no
shipped folder), else loaded by ``info["region"]``. The leader and the gaps in the left
lane are not in ``info``; they are read from the env's simulation (libsumo, one per
process, or traci under sumo-gui: ``DLESumoEnv.sumo``, passed as ``sumo``), which an env
field ``info["leader"] = (id, gap, speed)`` and ``info["left_gaps"] = (lead gap, lead
speed, follow gap, follow speed)`` would replace.
"""

from __future__ import annotations

import argparse
import math
import time
from dataclasses import dataclass
from functools import cache

import libsumo
import numpy as np

from dle_sumo.env.config import EnvConfig
from dle_sumo.env.crashes import share, tally
from dle_sumo.env.reward import REWARD_MODES, RewardConfig
from dle_sumo.errors import DLEError, nonneg_int, positive_int
from dle_sumo.regions import Region, load_region, regions_of_pair, shipped_pairs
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
        gap, v_lead = leader[1], sumo.vehicle.getSpeed(leader[0])
        needed = MIN_GAP + HEADWAY * v + max(0.0, v * v - v_lead * v_lead) / (2 * BRAKE)
        if gap < needed:
            return SLOWER
        if gap < needed + 8.0 and v > v_lead:
            return IDLE
    if v < region.speed_limit - SPEED_BAND:
        return FASTER
    return IDLE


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


POLICIES = {"A keep_lane": keep_lane, "B anticipate": anticipate}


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
    returns: np.ndarray
    crashed: np.ndarray
    cutins: np.ndarray
    steps: np.ndarray
    crashes: list  # the env's crash records (None where the episode had none)

    def summary(self) -> dict:
        n = len(self.returns)
        return {
            "mean_return": float(self.returns.mean()),
            "se_return": float(self.returns.std(ddof=1) / math.sqrt(n)) if n > 1 else 0.0,
            "collision_rate": float(self.crashed.mean()),
            "rear_end_rate": share(self.crashes, "rear_end"),
            "crashes": tally(self.crashes),
            "cutins_per_episode": float(self.cutins.mean()),
            "mean_steps": float(self.steps.mean()),
            "episodes": n,
        }


def run_policy(env, region: Region, policy, episodes: int, seed: int) -> PolicyResult:
    # the env's copy of the region: its ego route is filled in where the manifest routes it
    region = next((r for r in env.unwrapped.regions if r.id == region.id), region)
    counter = CutInCounter(region)
    returns, crashed, cutins, steps, records = [], [], [], [], []
    for k in range(episodes):
        obs, info = env.reset(seed=seed + k, options={"region": region.id})
        counter.reset()
        total, done, n = 0.0, False, 0
        while not done:
            obs, reward, terminated, truncated, info = env.step(policy(obs, info, region=region))
            total += reward
            n += 1
            done = terminated or truncated
            if not info["passed"] and not info["crashed"]:
                counter.update(bool(info["lane_changed"]))
        returns.append(total)
        crashed.append(bool(info["crashed"]))
        records.append(info.get("crash"))
        cutins.append(counter.count)
        steps.append(n)
    return PolicyResult(
        np.array(returns), np.array(crashed), np.array(cutins), np.array(steps), records
    )


def compare_policies(region: str | Region, episodes: int = 100, seed: int = 0, env=None) -> dict:
    """Both policies on the same seeds in one region.

    Returns ``{"region", "policies": {name: summary}, "winner", "diff", "diff_se"}``, where
    diff is the paired mean of return(A) - return(B) and diff_se its standard error.
    """
    import gymnasium

    import dle_sumo.env  # noqa: F401  (registers the env)

    region = region if isinstance(region, Region) else load_region(region)
    own = env is None
    if own:
        env = gymnasium.make("DLESumo-v0", region=str(region.folder))
    try:
        results = {
            name: run_policy(env, region, policy, episodes, seed)
            for name, policy in POLICIES.items()
        }
    finally:
        if own:
            env.close()
    (name_a, res_a), (name_b, res_b) = results.items()
    diff = res_a.returns - res_b.returns
    summaries = {name: res.summary() for name, res in results.items()}
    winner = max(summaries, key=lambda name: summaries[name]["mean_return"])
    return {
        "region": region.id,
        "policies": summaries,
        "winner": winner,
        "diff": float(diff.mean()),
        "diff_se": float(diff.std(ddof=1) / math.sqrt(len(diff))) if len(diff) > 1 else 0.0,
    }


def check_pair(pair: str, episodes: int, seed: int, config: EnvConfig | None = None) -> list[dict]:
    """compare_policies for each region of a pair, sharing one env (one SUMO)."""
    import gymnasium

    import dle_sumo.env  # noqa: F401

    regions = regions_of_pair(pair)
    env = gymnasium.make(
        "DLESumo-v0", region=[str(r.folder) for r in regions], config=config or EnvConfig()
    )
    try:
        return [compare_policies(r, episodes, seed, env=env) for r in regions]
    finally:
        env.close()


def markdown_table(results: list[dict]) -> str:
    lines = [
        "| region | policy | mean return ± s.e. | collision rate | cut-ins / episode | wins |",
        "|---|---|---|---|---|---|",
    ]
    for res in results:
        for name, s in res["policies"].items():
            lines.append(
                f"| {res['region']} | {name} | {s['mean_return']:.3f} ± {s['se_return']:.3f} "
                f"| {s['collision_rate']:.1%} | {s['cutins_per_episode']:.2f} "
                f"| {'yes' if name == res['winner'] else ''} |"
            )
    lines.append("")
    for res in results:
        lines.append(
            f"- {res['region']}: A - B = {res['diff']:+.3f} ± {res['diff_se']:.3f} "
            f"(paired, {res['policies'][next(iter(res['policies']))]['episodes']} episodes); "
            f"winner {res['winner']}"
        )
    return "\n".join(lines)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--pair", default="all", help="a pair of shipped regions, or all (default)")
    p.add_argument(
        "--episodes", type=positive_int, default=100, help="episodes per policy and region"
    )
    p.add_argument("--seed", type=nonneg_int, default=0, help="first seed; episode k uses seed + k")
    p.add_argument(
        "--reward",
        choices=REWARD_MODES,
        default=RewardConfig.mode,
        help="the env's reward: the paper's [0, 1] mapping (default) or the raw weighted sum",
    )


def main(args: argparse.Namespace) -> int:
    if args.episodes <= 0:
        raise DLEError(f"--episodes must be positive, got {args.episodes}")
    pairs = shipped_pairs() if args.pair == "all" else [args.pair]
    results = []
    start = time.perf_counter()
    for pair in pairs:
        config = EnvConfig(reward=RewardConfig(mode=args.reward))
        found = check_pair(pair, args.episodes, args.seed, config)
        results += found
        winners = {r["winner"] for r in found}
        names = ", ".join(r["region"] for r in found)
        if len(found) == 1:
            print(f"pair {pair}: one region ({names}), no ranking to flip")
            continue
        flip = "flips" if len(winners) == len(found) else "does NOT flip"
        print(f"pair {pair}: the ranking {flip} between {names}")
    print()
    print(markdown_table(results))
    print(
        f"\n({args.reward} reward, {args.episodes} episodes per policy and region, "
        f"seeds {args.seed}.."
        f"{args.seed + args.episodes - 1}, {time.perf_counter() - start:.0f} s)"
    )
    return 0
