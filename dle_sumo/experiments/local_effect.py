"""``dle-sumo local-effect RUN``: does a policy's local data move its Q-values at all?

Issue 24 item 5 asks, where DLE does not close a context gap, whether its local data
reaches its decisions. This drives the run's policy greedily on the test seeds with each
region's own local data, then replays the same seed and the same actions twice: with
another region's local data (``evaluate``'s ``swapped``: the next region's) and with none.
SUMO is deterministic for a seed and a sequence of actions and local data is only part
of the observation, so the three replays pass through the same traffic states; a replay
whose vehicles differ from the first run's is cut at that step and counted
(``diverged``).

Per region and replay it reports, over the decisions (and over those inside the region's
conflict zone, where the hidden hazard is met): the mean largest change of a Q-value,
max_a |Q_own(s, a) - Q(s, a)|; the mean action gap of the own-data Q-values over the same
decisions (best minus second best, the scale a change must reach to matter); and the
share of decisions whose
greedy action changes. For the other region's data also each local statistic's mean
largest change over the lane nodes in view (``seen_stat_change``; in the zone
``zone_seen_stat_change``; the encoder's normalised units): whether the statistics that
tell the regions apart reach the observation where the hazard is met. A policy whose
Q-values do not move is one whose local data cannot help it, whatever the data holds.

An LM_oracle run (``oracle``) is probed the same way on its one-hot instead: the same
states with its region's one-hot, the next region's and all zeros (told nothing). Its
context is not part of the env's observation, so these need no replay: the Q-values are
read again on the first run's states. Whether the oracle's Q-values move with what it is
told says whether its training ever taught it to use the region, where the oracle fails
to close a context gap that the scripted rules show.
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from dle_sumo import spec
from dle_sumo.agents.context import OracleAgent, with_context
from dle_sumo.agents.dqn import q_values
from dle_sumo.errors import DLEError, positive_int, region_list, writable_file
from dle_sumo.experiments.common.metrics import shares_of
from dle_sumo.experiments.common.setup import make_env, set_threads
from dle_sumo.experiments.evaluate import EVAL_SEED_BASE, env_regions, load_policy, region_ids
from dle_sumo.experiments.study.runs import swapped
from dle_sumo.files.atomic import write_text_atomic
from dle_sumo.local.schema import N_STATS, STAT_NAMES

REPLAYS = {"other": "another region's local data", "none": "no local data"}
TOLD = {"other": "another region's one-hot", "none": "no region (zeros)"}  # an oracle's


@dataclass
class Trace:
    """One replay's observations and, per decision, whether it was in the conflict zone."""

    obs: list[dict] = field(default_factory=list)
    in_zone: list[bool] = field(default_factory=list)


def drive(env, agent, seed: int, options: dict, zone, actions: list[int] | None) -> tuple:
    """One episode: greedy (``actions`` None) or the given actions replayed; returns the
    trace and the actions taken."""
    obs, info = env.reset(seed=seed, options=options)
    trace, taken = Trace(), list[int]()
    done = False
    while not done and (actions is None or len(taken) < len(actions)):
        trace.obs.append(obs)
        trace.in_zone.append(zone[0] <= info["ego_route_pos"] <= zone[1])
        action = agent.act(obs, info, 0.0, None) if actions is None else actions[len(taken)]
        taken.append(int(action))
        obs, _, terminated, truncated, info = env.step(action)
        done = terminated or truncated
    return trace, taken


def same_states(first: Trace, replay: Trace) -> int:
    """Decisions until the replay's vehicles first differ from the first run's."""
    for i, (a, b) in enumerate(zip(first.obs, replay.obs, strict=False)):
        if not np.array_equal(a["vehicles"], b["vehicles"]):
            return i
    return min(len(first.obs), len(replay.obs))


def q_batch(agent, observations: list) -> np.ndarray:
    """The Q-values the agent's greedy act reads, for a list of observations."""
    batch = {k: np.stack([np.asarray(o[k]) for o in observations]) for k in observations[0]}
    return q_values(agent.policy, batch, agent.device, single=False).numpy().astype(np.float64)


def summarise(own: np.ndarray, other: np.ndarray, zone: np.ndarray) -> dict:
    """A replay's Q-values against the own-data ones at the same states."""
    change = np.abs(own - other).max(axis=1)
    flipped = own.argmax(axis=1) != other.argmax(axis=1)

    def mean(x, where):
        return float(x[where].mean()) if where.any() else None

    everywhere = np.ones(len(own), dtype=bool)
    return {
        "decisions": int(len(own)),
        # which way the changes go: each action's share of the greedy ones, both ways
        "own_greedy_share": action_shares(own),
        "greedy_share": action_shares(other),
        "mean_q_change": mean(change, everywhere),
        "greedy_changed": mean(flipped.astype(float), everywhere),
        "zone_decisions": int(zone.sum()),
        "zone_mean_q_change": mean(change, zone),
        "zone_greedy_changed": mean(flipped.astype(float), zone),
        "zone_own_greedy_share": action_shares(own[zone]),
        "zone_greedy_share": action_shares(other[zone]),
    }


def action_gaps(q_own: np.ndarray, in_zone: np.ndarray) -> dict:
    """The mean action gap (best minus second best Q-value) of the own Q-values, over all
    decisions and over those in the conflict zone: the size a change must reach to matter."""
    top = np.sort(q_own, axis=1)
    gap = top[:, -1] - top[:, -2]
    return {
        "mean_action_gap": float(gap.mean()),
        "zone_mean_action_gap": float(gap[in_zone].mean()) if in_zone.any() else None,
    }


def action_shares(q: np.ndarray) -> dict[str, float] | None:
    """Each action's share of the greedy actions of a batch of Q-values (None if empty)."""
    return shares_of(q.argmax(axis=1))


def probe(
    run_dir: Path,
    regions: list[str] | None,
    episodes: int,
    seed_base: int = EVAL_SEED_BASE,
    which: str = "best",
) -> dict:
    """The run's policy on each region's test seeds, its Q-values replayed (module doc);
    ``regions`` None: the ones it trained on."""
    if episodes < 1:
        raise DLEError(f"--episodes must be >= 1, got {episodes}")
    set_threads(1)
    agent, saved = load_policy(run_dir, which=which)
    oracle = type(agent) is OracleAgent  # a latent_oracle's parameter is no region swap
    if not (agent.use_local or oracle):
        raise DLEError(
            f"{run_dir}: agent {saved['agent']!r} reads no local data and no region one-hot; "
            "nothing to probe"
        )
    regions = list(saved["regions"]) if regions is None else regions
    if len(regions) < 2:
        raise DLEError("--regions: name at least two (each replay takes the next one's data)")
    donors = swapped(regions)
    env = make_env(regions, saved["env_config"])
    try:
        known = env_regions(env)
        ids = dict(zip(regions, region_ids(env, regions), strict=True))
        untold = [name for name, i in ids.items() if oracle and i not in agent.ids]
        if untold:
            raise DLEError(f"--regions: the oracle did not train on {', '.join(untold)}")
        out = {}
        for name, region_id in ids.items():
            zone = known[region_id].ego.conflict_zone
            donor = donors[name]
            if oracle:
                told = (region_id, ids[donor])
                found = _probe_told(env, agent, name, told, zone, episodes, seed_base)
            else:
                found = _probe_region(env, agent, name, donor, zone, episodes, seed_base)
            out[name] = {"local_data_from": donor, **found}
    finally:
        env.close()
    return {
        "run": str(run_dir),
        "model": saved["model"],
        "swapped": "region one-hot" if oracle else "local data",
        "episodes": episodes,
        "seeds": [seed_base, seed_base + episodes - 1],
        "regions": out,
    }


def _probe_told(env, agent, name, told, zone, episodes, seed_base) -> dict:
    """An oracle's Q-values on its greedy run's states, told its region (``told[0]``'s
    one-hot), the next one (``told[1]``'s) and nothing (zeros)."""
    contexts = {
        "own": agent.one_hot(told[0]),
        "other": agent.one_hot(told[1]),
        "none": np.zeros(agent.width, dtype=np.float32),
    }
    q: dict[str, list] = {k: [] for k in contexts}
    zones = []
    for i in range(episodes):
        first, _ = drive(env, agent, seed_base + i, {"region": name}, zone, None)
        for key, one_hot in contexts.items():
            q[key].append(q_batch(agent, [with_context(o, one_hot) for o in first.obs]))
        zones.append(np.asarray(first.in_zone, dtype=bool))
    own, in_zone = np.concatenate(q["own"]), np.concatenate(zones)
    result = action_gaps(own, in_zone)
    for key in REPLAYS:
        found = summarise(own, np.concatenate(q[key]), in_zone)
        result[key] = {**found, "diverged_episodes": 0}
    return result


def _probe_region(env, agent, name, donor, zone, episodes, seed_base) -> dict:
    options = {
        "other": {"region": name, "local_data": True, "local_data_from": donor},
        "none": {"region": name, "local_data": False},
    }
    own_q: dict[str, list] = {k: [] for k in REPLAYS}
    replay_q: dict[str, list] = {k: [] for k in REPLAYS}
    zones: dict[str, list] = {k: [] for k in REPLAYS}
    firsts, first_zones, diverged = [], [], {k: 0 for k in REPLAYS}
    seen: list[np.ndarray] = []  # per decision: each statistic's largest change in view
    for i in range(episodes):
        seed = seed_base + i
        first, actions = drive(env, agent, seed, {"region": name, "local_data": True}, zone, None)
        q_own = q_batch(agent, first.obs)
        firsts.append(q_own)
        first_zones.append(np.asarray(first.in_zone, dtype=bool))
        for key, opts in options.items():
            replay, _ = drive(env, agent, seed, opts, zone, actions)
            n = same_states(first, replay)
            diverged[key] += int(n < len(first.obs))
            own_q[key].append(q_own[:n])
            replay_q[key].append(q_batch(agent, replay.obs[:n]) if n else q_own[:0])
            zones[key].append(np.asarray(first.in_zone[:n], dtype=bool))
            if key == "other":
                seen.extend(seen_change(first.obs[:n], replay.obs[:n]))
    result = action_gaps(np.concatenate(firsts), np.concatenate(first_zones))
    for key in REPLAYS:
        found = summarise(
            np.concatenate(own_q[key]), np.concatenate(replay_q[key]), np.concatenate(zones[key])
        )
        result[key] = {**found, "diverged_episodes": diverged[key]}
    in_zone = np.concatenate(zones["other"])
    changes = np.asarray(seen).reshape(-1, N_STATS)
    for label, where in (("seen", np.ones(len(in_zone), dtype=bool)), ("zone_seen", in_zone)):
        result["other"][f"{label}_stat_change"] = {
            stat: float(changes[where, j].mean()) if where.any() else None
            for j, stat in enumerate(STAT_NAMES)
        }
    return result


def seen_change(own: list[dict], other: list[dict]) -> list[np.ndarray]:
    """Per decision, each local statistic's largest change over the lane nodes in the
    observation (normalised units, as the encoder reads them): what swapping the data
    puts in front of the network."""
    stats = slice(spec.NODE_GEOMETRY, spec.NODE_GEOMETRY + N_STATS)
    out = []
    for a, b in zip(own, other, strict=True):
        mask = np.asarray(a["node_mask"], dtype=bool)
        diff = np.abs(np.asarray(a["nodes"])[mask, stats] - np.asarray(b["nodes"])[mask, stats])
        out.append(diff.max(axis=0) if len(diff) else np.zeros(N_STATS))
    return out


def markdown(result: dict) -> str:
    rows = [
        "| region | replay | decisions | action gap | Q change | greedy changed | in the zone: "
        "decisions | action gap | Q change | greedy changed |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    labels = TOLD if result.get("swapped") == "region one-hot" else REPLAYS
    for name, r in result["regions"].items():
        for key, what in labels.items():
            s = r[key]
            what = f"{what} ({r['local_data_from']})" if key == "other" else what
            cells = [
                r["mean_action_gap"], s["mean_q_change"], s["greedy_changed"],
                s["zone_decisions"], r["zone_mean_action_gap"], s["zone_mean_q_change"],
                s["zone_greedy_changed"],
            ]  # fmt: skip
            shown = ["-" if c is None else f"{c:.3g}" for c in cells]
            rows.append(f"| {name} | {what} | {s['decisions']} | " + " | ".join(shown) + " |")
    return "\n".join(rows)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "run", type=Path, help="a training run directory of a policy with local data, or an oracle"
    )
    p.add_argument(
        "--regions",
        type=region_list,
        default=None,
        help="regions to drive (default: the run's training regions; two at least)",
    )
    p.add_argument(
        "--episodes", type=positive_int, default=20, help="test seeds per region (default 20)"
    )
    p.add_argument("--model", choices=("best", "final"), default="best", help="which weights")
    p.add_argument("--out", type=Path, default=None, help="also write the JSON here")


def main(args: argparse.Namespace) -> int:
    out = writable_file(args.out) if args.out is not None else None
    result = probe(Path(args.run), args.regions, args.episodes, which=args.model)
    text = json.dumps(result, indent=2)
    if out is not None:
        write_text_atomic(out, text)
    print(text)
    print(markdown(result), file=sys.stderr)
    return 0
