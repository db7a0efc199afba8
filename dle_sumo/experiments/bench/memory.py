"""``dle-sumo bench memory --region R``: the env process's memory over many episodes.

Random actions (seeded) for ``--episodes`` episodes in one env; prints one JSON line with
the resident memory after chosen episodes, its growth from the 10th episode to the last,
and the sizes of the caches that could grow (LCS rows, lane-node windows, both bounded).
"""

from __future__ import annotations

import resource
import sys
from typing import Any

import gymnasium as gym
import numpy as np

from dle_sumo.env import ENV_ID

CHECKPOINTS = (1, 10, 50, 100, 200, 500, 1000)


def rss_mb() -> float:
    """Resident memory now (Linux /proc), else the peak (ru_maxrss)."""
    try:
        with open("/proc/self/statm") as f:
            pages = int(f.read().split()[1])
        return pages * resource.getpagesize() / 2**20
    except (OSError, ValueError, IndexError):
        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        return peak / (2**20 if sys.platform == "darwin" else 2**10)


def bench_memory(region: str, episodes: int, seed: int) -> dict:
    env = gym.make(ENV_ID, region=region)
    env.action_space.seed(seed)
    rng = np.random.default_rng(seed)
    marks, steps = {}, 0
    try:
        for k in range(1, episodes + 1):
            env.reset(seed=int(rng.integers(2**31 - 1)), options={"local_data": k % 2 == 0})
            done = False
            while not done:
                _, _, terminated, truncated, _ = env.step(env.action_space.sample())
                steps += 1
                done = terminated or truncated
            if k in CHECKPOINTS or k == episodes:
                marks[str(k)] = round(rss_mb(), 1)
        inner: Any = env.unwrapped  # the env's own caches, read for the report
        graph = inner._current.graph
        builder = inner._builder
        caches = {
            "lcs_rows": len(graph.lcs._rows),
            "lcs_row_limit": graph.lcs.cache,
            "windows": len(builder._windows),
            "nodes": graph.n_nodes,
        }
    finally:
        env.close()
    first = marks.get("10", next(iter(marks.values())))
    return {
        "region": inner.regions[0].id,
        "episodes": episodes,
        "decisions": steps,
        "rss_mb_after_episode": marks,
        "growth_mb_from_episode_10": round(marks[str(episodes)] - first, 1),
        **caches,
    }
