"""Fingerprints of the LCS on the shipped regions, to prove a rewrite changes nothing.

``python tests/lcs_reference.py`` writes ``tests/data/lcs_reference.json``: per shipped
region, the sha256 of the (n, n) tables of LCS offsets (s and l, float32, NaN where
unlinked) over the node pairs within LCS_RADIUS of each other in a straight line (the
LCS's reach; beyond it the old tables held zigzag walks the rewrite no longer takes),
and of every observation of a few seeded episodes with fixed actions, with and
without local data. The committed file was written by the dense-table lane graph of
commit d9a80f2 (before the lazy rows), as

    git archive d9a80f2 dle_sumo networks | tar -x -C /tmp/old
    PYTHONPATH=/tmp/old python tests/lcs_reference.py

and ``test_lcs_reference.py`` recomputes the same fingerprints with the current code and
asserts they match to the bit.
"""

from __future__ import annotations

import hashlib
import json
import sys
from pathlib import Path

import numpy as np

REFERENCE = Path(__file__).parent / "data" / "lcs_reference.json"
SEEDS = (0, 1, 2, 3)
STEPS = 60  # the shipped horizon: whole episodes


def dense_tables(graph) -> tuple[np.ndarray, np.ndarray]:
    """The (n, n) s and l tables, NaN where the graph links no offset or the nodes lie
    further than LCS_RADIUS apart."""
    from dle_sumo.road.lane_graph import LCS_RADIUS

    d = graph.position[:, None, :] - graph.position[None, :, :]
    far = np.hypot(d[..., 0], d[..., 1]) > LCS_RADIUS
    if hasattr(graph, "s_between"):  # the dense-table code the reference was made with
        s, lat = graph.s_between.copy(), graph.l_between.copy()
        s[far] = lat[far] = np.nan
        return s, lat
    n = graph.n_nodes
    s = np.full((n, n), np.nan, dtype=np.float32)
    lat = np.full((n, n), np.nan, dtype=np.float32)
    for ref in range(n):
        nodes, s_row, l_row = graph.lcs.row(ref)
        s[ref, nodes] = s_row
        lat[ref, nodes] = l_row
    s[far] = lat[far] = np.nan
    return s, lat


def digest(*arrays: np.ndarray) -> str:
    h = hashlib.sha256()
    for a in arrays:
        a = np.ascontiguousarray(a)
        h.update(f"{a.dtype.str}{a.shape}".encode())
        h.update(a.tobytes())
    return h.hexdigest()


def observation_digests(env, region_id: str) -> list[str]:
    """One digest per seeded episode (actions fixed per seed) over all its observations,
    with the number of observations."""
    out = []
    for seed in SEEDS:
        actions = np.random.default_rng(100 + seed).integers(0, 5, size=STEPS)
        for local in (False, True):
            obs, _ = env.reset(seed=seed, options={"region": region_id, "local_data": local})
            frames = [obs]
            for a in actions:
                obs, _, terminated, truncated, _ = env.step(int(a))
                frames.append(obs)
                if terminated or truncated:
                    break
            arrays = [o[k] for o in frames for k in sorted(o)]
            out.append(f"{len(frames)}:{digest(*arrays)}")
    return out


def record() -> dict:
    import gymnasium as gym

    from dle_sumo.env import ENV_ID
    from dle_sumo.regions import shipped_regions
    from dle_sumo.road.lane_graph import build_lane_graph

    regions = shipped_regions()
    result = {}
    for region in regions:
        graph = build_lane_graph(region.net_file)
        result[region.id] = {"tables": digest(*dense_tables(graph))}
    env = gym.make(ENV_ID, region=[str(r.folder) for r in regions])
    try:
        for region in regions:
            result[region.id]["observations"] = observation_digests(env.unwrapped, region.id)
    finally:
        env.close()
    return result


if __name__ == "__main__":
    REFERENCE.parent.mkdir(exist_ok=True)
    REFERENCE.write_text(json.dumps(record(), indent=1) + "\n")
    print(f"wrote {REFERENCE}", file=sys.stderr)
