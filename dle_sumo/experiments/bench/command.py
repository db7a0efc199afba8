"""``dle-sumo bench env|train``: speed figures as ratios against a baseline run alongside.

``graph NET``: the lane graph of a net file (or a region's): build time, peak memory,
time to the first LCS row (``bench/graph.py``).

``memory``: the env process's resident memory over ``--episodes`` episodes
(``bench/memory.py``).

``env``: env decision steps per second under random actions (resets included) against
the bare SUMO loop the env drives (the same resets through the same session, the same
simulated seconds, no observation and no reward), and, when highway-env is installed
(the ``bench`` extra), against highway-env's ``merge-v0`` under the same random policy.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any, cast

import gymnasium as gym
import numpy as np

from dle_sumo.env import ENV_ID
from dle_sumo.errors import DLEError, nonneg_int, positive_int
from dle_sumo.experiments.bench.graph import bench_graph
from dle_sumo.experiments.bench.memory import bench_memory
from dle_sumo.regions import load_region, shipped_regions
from dle_sumo.sim.session import EGO


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("what", choices=["env", "train", "graph", "memory"], help="what to time")
    p.add_argument("net", nargs="?", help="for 'graph': a .net.xml file or a region")
    p.add_argument("--region", help="one region (default: every shipped region)")
    p.add_argument(
        "--steps", type=positive_int, default=3000, help="decision steps per measurement"
    )
    p.add_argument("--seed", type=nonneg_int, default=0)
    p.add_argument(
        "--agent",
        default="lm",
        help="for 'train': lm, dle or gm, or several (lm,dle): timed in alternating rounds, "
        "each against the first",
    )
    p.add_argument(
        "--rounds", type=positive_int, default=1, help="for 'train': rounds per agent (median)"
    )
    p.add_argument("--episodes", type=positive_int, default=200, help="for 'memory'")


def bare_loop(env, episodes: list[int], rng: np.random.Generator) -> tuple[float, float, list]:
    """The SUMO loop alone, through the env's session: the same number of resets and
    decisions per episode as the env run it is compared with. Returns the seconds in
    all, the seconds spent in resets, and the vehicle count at each decision (what the
    SUMO step's cost grows with)."""
    inner = env.unwrapped
    session = inner._session
    region = inner.regions[0]
    reset_time, vehicles = 0.0, []
    start = time.perf_counter()
    for decisions in episodes:
        t0 = time.perf_counter()
        session.reset(region, rng)
        reset_time += time.perf_counter() - t0
        vehicle = session.sumo.vehicle
        for _ in range(decisions):
            vehicle.setSpeed(EGO, float(rng.uniform(0, region.speed_limit)))
            session.advance(region.decision_period)
            vehicles.append(vehicle.getIDCount())
    return time.perf_counter() - start, reset_time, vehicles


def env_loop(env, steps: int, seed: int) -> tuple[float, list[int]]:
    """Seconds for ``steps`` random-action decisions of an env, resets included, and the
    decisions of each episode it started (the first one after ``env``'s own reset)."""
    env.action_space.seed(seed)
    episodes = [0]
    start = time.perf_counter()
    env.reset(seed=seed)
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        episodes[-1] += 1
        if terminated or truncated:
            env.reset(seed=seed + len(episodes))
            episodes.append(0)
    return time.perf_counter() - start, episodes


def highway_merge(steps: int, seed: int) -> float | None:
    try:
        import highway_env  # noqa: F401
    except ImportError:
        return None

    env = gym.make("merge-v0")
    return steps / env_loop(env, steps, seed)[0]


def bench_env(region_name: str, steps: int, seed: int, highway: float | None) -> dict:
    env = gym.make(ENV_ID, region=region_name)
    env.reset(seed=seed)  # builds the warm-state pool outside the timing
    # alternate short rounds of both loops so that load from other processes hits both alike
    rounds = 10
    per_round = max(steps // rounds, 1)
    rng = np.random.default_rng(seed)
    env_time = bare_time = reset_time = 0.0
    vehicles, n_resets, complete = [], 0, []
    for k in range(rounds):
        seconds, episodes = env_loop(env, per_round, seed + 1000 * k)
        env_time += seconds
        bare, resets, counts = bare_loop(env, episodes, rng)
        bare_time, reset_time = bare_time + bare, reset_time + resets
        vehicles += counts
        n_resets += len(episodes)
        complete += episodes[:-1]  # the round's last episode is cut off by the round's end
    env.close()
    steps = per_round * rounds
    env_rate, bare_rate = steps / env_time, steps / bare_time
    # the bare loop without its resets: a ceiling even for an env whose resets cost nothing
    stepping_rate = steps / max(bare_time - reset_time, 1e-9)
    result = {
        "region": cast(Any, env.unwrapped).regions[0].id,
        "steps": steps,
        "env_steps_per_s": round(env_rate, 1),
        "bare_steps_per_s": round(bare_rate, 1),
        "ratio": round(env_rate / bare_rate, 3),
        "bare_without_resets_steps_per_s": round(stepping_rate, 1),
        "reset_ms": round(1000 * reset_time / n_resets, 2),
        "decisions_per_episode": round(float(np.mean(complete)), 1) if complete else None,
        "vehicles_mean": round(float(np.mean(vehicles)), 1),  # the ego included
    }
    if highway is not None:
        result["highway_merge_v0_steps_per_s"] = round(highway, 1)
        result["ratio_to_highway_merge_v0"] = round(env_rate / highway, 1)
        result["bare_without_resets_to_highway_merge_v0"] = round(stepping_rate / highway, 1)
    return result


def main(args: argparse.Namespace) -> int:
    if args.steps <= 0:
        raise DLEError(f"--steps must be positive, got {args.steps}")
    if args.what == "graph":
        return _graph(args)
    if args.what == "memory":
        for name in names_of(args):
            print(json.dumps(bench_memory(name, args.episodes, args.seed)), flush=True)
        return 0
    names = names_of(args)
    if args.what == "train":
        # torch only here: 'bench env|graph|memory' and 'bench --help' do not load it
        from dle_sumo.agents.factory import AGENTS
        from dle_sumo.experiments.bench.train import compare

        agents = args.agent.split(",")
        unknown = [a for a in agents if a not in AGENTS]
        if unknown or len(set(agents)) < len(agents):
            raise DLEError(f"--agent: {args.agent!r}: distinct names of {', '.join(AGENTS)}")
        for name in names:
            for row in compare(agents, name, args.steps, args.rounds, args.seed):
                print(json.dumps(row), flush=True)
        return 0
    highway = highway_merge(min(args.steps, 1000), args.seed)
    for name in names:
        print(json.dumps(bench_env(name, args.steps, args.seed, highway)), flush=True)
    return 0


def names_of(args: argparse.Namespace) -> list[str]:
    return [args.region] if args.region else [r.id for r in shipped_regions()]


def _graph(args: argparse.Namespace) -> int:
    if not args.net:
        raise DLEError("bench graph: name a .net.xml file or a region (dle-sumo bench graph NET)")
    net = Path(args.net)
    is_net = net.is_file() or net.name.endswith((".xml", ".xml.gz"))  # else a region
    net_file = net if is_net else load_region(args.net).net_file
    print(json.dumps(bench_graph(net_file, seed=args.seed)), flush=True)
    return 0
