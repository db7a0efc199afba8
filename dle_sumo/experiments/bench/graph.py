"""``dle-sumo bench graph NET``: what the lane graph of a net costs, as one JSON line.

Build time and peak memory of ``build_lane_graph``, and the time to a reference node's
first LCS row (walked on first use) and first lane-node window (the row plus the
observation's node features), over reference nodes drawn with the seed. Peak memory is
the process's (ru_maxrss: interpreter and imports included, measured before the build
too) and the build's own Python allocations (tracemalloc, in a second build so that its
overhead stays out of the timed one).
"""

from __future__ import annotations

import resource
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np

from dle_sumo.env.observation import ObservationBuilder
from dle_sumo.road.lane_graph import build_lane_graph


def _rss_mb() -> float:
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # kB on Linux, B on macOS
    return peak / (2**20 if sys.platform == "darwin" else 2**10)


def _ms(seconds: list[float]) -> dict:
    ms = 1000 * np.array(seconds)
    return {
        "median": round(float(np.median(ms)), 3),
        "p95": round(float(np.percentile(ms, 95)), 3),
        "max": round(float(ms.max()), 3),
    }


def bench_graph(net_file: str | Path, refs: int = 200, seed: int = 0) -> dict:
    rss_before = _rss_mb()
    start = time.perf_counter()
    graph = build_lane_graph(net_file)
    build_s = time.perf_counter() - start
    rss_after = _rss_mb()
    tracemalloc.start()
    build_lane_graph(net_file)
    traced_peak = tracemalloc.get_traced_memory()[1] / 2**20
    tracemalloc.stop()

    internal = np.array([lane_id.startswith(":") for lane_id in graph.lane_ids])
    lengths = graph.lane_length
    picked = np.random.default_rng(seed).choice(graph.n_nodes, min(refs, graph.n_nodes), False)
    row_s, window_s, reached = [], [], []
    for ref in picked.tolist():
        t0 = time.perf_counter()
        nodes, _, _ = graph.lcs.row(ref)
        row_s.append(time.perf_counter() - t0)
        reached.append(len(nodes))
    builder = ObservationBuilder(build_lane_graph(net_file))  # a fresh graph: no rows yet
    for ref in picked.tolist():
        t0 = time.perf_counter()
        builder.window(ref)
        window_s.append(time.perf_counter() - t0)
    return {
        "net": str(net_file),
        "lanes": len(graph.lane_ids),
        "lane_km": round(float(lengths[~internal].sum()) / 1000, 1),
        "lane_km_internal": round(float(lengths[internal].sum()) / 1000, 1),
        "nodes": graph.n_nodes,
        "links": len(graph.edges),
        "lcs_steps": graph.lcs.n_steps,
        "build_s": round(build_s, 3),
        "rss_before_build_mb": round(rss_before, 1),
        "peak_rss_mb": round(rss_after, 1),
        "build_traced_peak_mb": round(traced_peak, 1),
        "refs": len(picked),
        "first_lcs_row_ms": _ms(row_s),
        "first_window_ms": _ms(window_s),
        "lcs_row_nodes": {"median": int(np.median(reached)), "max": int(max(reached))},
    }
