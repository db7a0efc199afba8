"""The LCS and the observations on the shipped regions, recorded to prove a rewrite
changes nothing, on any x86-64 CPU.

``python tests/lcs_reference.py`` writes ``tests/data/lcs_reference.npz``: per shipped
region, the (n, n) tables of LCS offsets (s and l, float32, NaN where unlinked) over the
node pairs within LCS_RADIUS of each other in a straight line (the LCS's reach; beyond
it the old tables held zigzag walks the rewrite no longer takes), and every observation
of a few seeded episodes with fixed actions, with and without local data.

The committed file was written by the dense-table lane graph of commit d9a80f2 (before
the lazy rows), with one line changed: the observation window's stable sort, which
made the window the same on every CPU (docs/environment.md, "Reproducibility across
machines"), as

    git archive d9a80f2 dle_sumo networks | tar -x -C /tmp/old
    # in /tmp/old/dle_sumo/env/observation.py, ObservationBuilder.window: the two lines
    # that pick the window's nodes become  nodes = np.argsort(dist, kind="stable")[:k]
    PYTHONPATH=/tmp/old python tests/lcs_reference.py

``test_lcs_reference.py`` recomputes the same arrays with the current code and compares
them: which pairs the LCS links, integer arrays and masks exactly; floats to within
``FLOAT_TOL``. Earlier references held sha256 digests of the floats: a digest recorded
on an AVX-512 machine failed on an AVX2 one (issue 25), so floats are compared with a
tolerance and nothing here depends on the CPU it was recorded on.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

REFERENCE = Path(__file__).parent / "data" / "lcs_reference.npz"
SEEDS = (0, 1, 2, 3)
STEPS = 60  # the shipped horizon: whole episodes
# absolute, on features clipped to [-5, 5] and LCS offsets of at most a few hundred
# metres: about 100 float32 ulps at 1.0, 10 at 100 m; a wrong offset or window is off by
# far more (a node's step is metres, its scaled feature 0.01 or more)
FLOAT_TOL = 1e-4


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


def table_arrays(graph) -> dict[str, np.ndarray]:
    """The tables as the reference stores them: the linked pairs, and their offsets."""
    s, lat = dense_tables(graph)
    linked = ~np.isnan(s)
    return {"linked": linked, "s": s[linked], "l": lat[linked]}


def episodes(env, region_id: str) -> dict[str, np.ndarray]:
    """Every observation of each seeded episode (actions fixed per seed), stacked per key:
    ``"<seed>/<local>/<key>"`` of shape (observations, ...)."""
    out = {}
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
            for key in sorted(obs):
                out[f"{seed}/{int(local)}/{key}"] = np.stack([f[key] for f in frames])
    return out


def compare(got: dict[str, np.ndarray], want: dict[str, np.ndarray]) -> list[str]:
    """What differs: integer, boolean and mask arrays exactly, floats within FLOAT_TOL."""
    problems = [f"{k}: missing" for k in sorted(set(want) - set(got))]
    problems += [f"{k}: not in the reference" for k in sorted(set(got) - set(want))]
    for key in sorted(set(got) & set(want)):
        a, b = got[key], want[key]
        if a.shape != b.shape or a.dtype != b.dtype:
            problems.append(f"{key}: {a.dtype}{a.shape} against {b.dtype}{b.shape}")
        elif a.dtype.kind != "f" or key.endswith("mask"):
            if not np.array_equal(a, b):
                problems.append(f"{key}: {int(np.sum(a != b))} entries differ")
        elif not np.allclose(a, b, rtol=0.0, atol=FLOAT_TOL, equal_nan=True):
            worst = float(np.nanmax(np.abs(a.astype(np.float64) - b)))
            problems.append(f"{key}: off by up to {worst:.3g} (tolerance {FLOAT_TOL})")
    return problems


def record() -> dict[str, np.ndarray]:
    import gymnasium as gym

    from dle_sumo.env import ENV_ID
    from dle_sumo.regions import shipped_regions
    from dle_sumo.road.lane_graph import build_lane_graph

    regions = [r for r in shipped_regions() if r.study]  # the paper's pairs, not urban_1
    result = {}
    for region in regions:
        tables = table_arrays(build_lane_graph(region.net_file))
        result.update({f"{region.id}/tables/{k}": v for k, v in tables.items()})
    env = gym.make(ENV_ID, region=[str(r.folder) for r in regions])
    try:
        for region in regions:
            obs = episodes(env.unwrapped, region.id)
            result.update({f"{region.id}/episodes/{k}": v for k, v in obs.items()})
    finally:
        env.close()
    return result


if __name__ == "__main__":
    REFERENCE.parent.mkdir(exist_ok=True)
    np.savez_compressed(REFERENCE, **record())
    print(f"wrote {REFERENCE}", file=sys.stderr)
