"""The paper's Fig. "Test results in a specific region": one fixed-seed episode at the
T-junction, LM_12 above DLE: the ego's path on the road drawing, its speed, its steering
(heading change per decision) and its decisions over time.

usage: python analysis/plot_case_study.py RESULTS_DIR [PAIR]
"""

from __future__ import annotations

import json
import sys

import numpy as np
from _common import POLICY_COLOURS, plt, results_dir, run_dirs, save

from dle_sumo.regions import load_region
from dle_sumo.road.lane_graph import build_lane_graph
from dle_sumo.spec import ACTIONS


def main() -> None:
    path = results_dir(sys.argv)
    pair = sys.argv[2] if len(sys.argv) > 2 else "tjunction"
    cases = {}
    for policy in ("LM_12", "DLE"):
        runs = [r / "case_study.json" for r in run_dirs(path, pair, policy)]
        runs = [r for r in runs if r.is_file()]
        if not runs:
            sys.exit(f"error: no case_study.json for {policy} under {path / pair}")
        cases[policy] = json.loads(runs[0].read_text())
    region = load_region(cases["DLE"]["region"])
    graph = build_lane_graph(region.net_file)
    fig, axes = plt.subplots(2, 4, figsize=(18, 6), gridspec_kw={"width_ratios": [2, 1, 1, 1]})
    for row, (policy, case) in zip(axes, cases.items(), strict=True):
        steps = case["steps"]
        t = np.array([s["t"] for s in steps])
        x, y = np.array([s["x"] for s in steps]), np.array([s["y"] for s in steps])
        colour = POLICY_COLOURS[policy]
        ax = row[0]
        ax.scatter(graph.position[:, 0], graph.position[:, 1], s=1, c="0.75")
        ax.plot(x, y, "-", color=colour, lw=2)
        crashed = [s for s in steps if s["crashed"]]
        if crashed:
            ax.plot(crashed[0]["x"], crashed[0]["y"], "kx", ms=12, mew=3, label="collision")
            ax.legend()
        ax.set_aspect("equal")
        ax.set_title(f"{policy} on {case['region']}, seed {case['seed']}: path")
        row[1].plot(t, [s["speed"] for s in steps], color=colour)
        row[1].set_title("speed (m/s)")
        heading = np.unwrap(np.array([s["heading"] for s in steps]))
        row[2].plot(t[1:], np.degrees(np.diff(heading)), color=colour)
        row[2].set_title("steering: heading change (deg per step); lane dashed")
        # SUMO's LC2013 lane changes are instantaneous, so the heading barely moves: the
        # lane index shows the lateral decisions
        lane = row[2].twinx()
        lane.step(t, [s["lane"] for s in steps], where="post", color="0.4", ls="--")
        lane.set_ylabel("lane index (-1: on a junction)")
        actions = [s["action"] for s in steps[1:]]
        row[3].step(t[1:], actions, where="post", color=colour)
        row[3].set_yticks(range(len(ACTIONS)), ACTIONS)
        row[3].set_title("decisions")
        for ax in row[1:]:
            ax.set_xlabel("decision step (s)")
            ax.grid(alpha=0.3)
    fig.tight_layout()
    save(fig, path, f"case_study_{pair}")


if __name__ == "__main__":
    main()
