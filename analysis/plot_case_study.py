"""The paper's Fig. "Test results in a specific region", as a reader can read it: one
episode of two policies from the same traffic state, side by side.

Top: space-time diagrams (position along the ego's route against time) of the ego and the
vehicles near its route, coloured by where they came from, the region's conflict zone
shaded, each decision of the ego marked and a collision crossed. Below: the scene at the
three moments the two episodes differ most, for both policies (rendered as the env's
video frames are). "Differ most": the largest gaps between the two egos' distances to
their nearest vehicle (how close traffic is to each), at least MIN_APART s apart, the
collision (if one) among them.

Each policy (A, B) is a trace written by ``dle-sumo play --trace FILE.json``, a training
run directory or a scripted policy of the region check (keep_lane, anticipate); the ones
not given as traces are played here (one greedy episode each, no training) and their
traces written beside the figure (OUT/NAME_<policy>.json), so it can be redrawn from them.
The figure is OUT/NAME.png and OUT/NAME.pdf; each file written is printed once.

usage: python analysis/plot_case_study.py A B --region R [--seed S] [--out DIR] [--name N]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
from _common import plt, save

from dle_sumo.env.render import COLOURS, UNKNOWN_COLOUR, draw_on, legend_handles
from dle_sumo.env.scene import Scene
from dle_sumo.errors import DLEError
from dle_sumo.files.atomic import write_text_atomic
from dle_sumo.regions import load_region
from dle_sumo.road.lane_graph import build_lane_graph

NEAR_ROUTE = 12.0  # m: vehicles this close to the ego's route line are in the diagram
MIN_APART = 4  # s between two snapshots
GAP_CAP = 60.0  # m: "no vehicle near" beyond this
SNAPSHOT_VIEW = 55.0  # m either side of the ego in a snapshot
LEFT_OF_LANE_0 = 1.6  # m: an ego further left of its route's right lane is in the next lane
MARKERS = {  # the ego's decisions in the diagram (idle: unmarked): marker, size, label
    "lane_left": ("^", 8, "lane left"),
    "lane_right": ("v", 8, "lane right"),
    "faster": ("P", 4.5, "faster"),
    "slower": ("o", 4.5, "slower"),
}


def trace_of(source: str, region: str, seed: int, target: Path) -> dict:
    """One episode's trace: read from a trace file, or played from a run or a rule (then
    written to ``target``)."""
    path = Path(source)
    if path.is_file():
        try:
            data = json.loads(path.read_text())
            seeds = [e["seed"] for e in data["episodes"]]
        except (json.JSONDecodeError, UnicodeDecodeError, KeyError, TypeError) as exc:
            raise DLEError(f"{path}: not a trace of 'dle-sumo play --trace' ({exc})") from None
        if data.get("region") != region:
            raise DLEError(f"{path}: a trace of {data.get('region')!r}, not of --region {region}")
        if seed not in seeds:
            raise DLEError(f"{path}: holds no episode of --seed {seed} (seeds {seeds})")
        return {**data, "episode": data["episodes"][seeds.index(seed)]}
    from dle_sumo.experiments import play
    from dle_sumo.experiments.common.setup import make_env

    if source in play.SCRIPTED:
        driver = play.scripted_driver(source)
    elif path.is_dir():
        driver = play.run_driver(path)
    else:
        raise DLEError(
            f"{source}: neither a trace file, a run directory nor a scripted policy "
            f"({', '.join(play.SCRIPTED)})"
        )
    env = make_env([region], driver.env_config)
    try:
        (episode,) = play.play(env, driver, region, [seed], trace=True)
    finally:
        env.close()
    data = {"policy": driver.label, "region": region, "local_data": driver.local}
    write_text_atomic(target, json.dumps({**data, "episodes": [episode]}))
    print(target)
    return {**data, "episode": episode}


def trace_names(sources: list[str], out: Path, name: str) -> list[Path]:
    """Where each played trace goes: OUT/NAME_<source>.json, the source a rule's name or a
    run's folder and seed (LM_12_seed_0: two runs' seed folders share the name seed_0)."""
    paths = [Path(s) for s in sources]
    tails = ["_".join(p.resolve().parts[-2:]) if p.is_dir() else p.name for p in paths]
    if len(set(tails)) < len(tails):  # one source given twice
        tails = [f"{t}_{letter}" for t, letter in zip(tails, "ab", strict=False)]
    return [out / f"{name}_{tail}.json" for tail in tails]


def nearest_gap(scene: Scene) -> float:
    if not scene.others:
        return GAP_CAP
    xy = np.array([(v.x, v.y) for v in scene.others])
    gap = np.hypot(*(xy - np.array([scene.ego.x, scene.ego.y])).T).min()
    return float(min(gap, GAP_CAP))


def moments(a: list[Scene], b: list[Scene], k: int = 3) -> list[int]:
    """The k steps the two episodes differ most in how near traffic is to the ego."""
    n = min(len(a), len(b))
    score = np.array([abs(nearest_gap(a[t]) - nearest_gap(b[t])) for t in range(n)])
    crashed = [t for t in range(n) if a[t].crash is not None or b[t].crash is not None]
    score[crashed] = np.inf  # a collision is the moment that differs most
    chosen: list[int] = []
    for t in np.argsort(-score, kind="stable"):
        if all(abs(int(t) - c) >= MIN_APART for c in chosen):
            chosen.append(int(t))
        if len(chosen) == k:
            break
    return sorted(chosen)


def space_time(ax, scenes: list[Scene], title: str, marks: list[int]) -> None:
    lo, hi = scenes[0].conflict_zone
    if hi > lo:
        ax.axhspan(lo, hi, color="gold", alpha=0.18, lw=0, label="conflict zone")
    tracks: dict[str, list[tuple[int, float, str]]] = {}
    for sc in scenes:
        for v in sc.others:
            oncoming = np.cos(v.heading - sc.ego.heading) < -0.5
            if abs(v.d) <= NEAR_ROUTE and not oncoming:
                tracks.setdefault(v.id, []).append((sc.step, v.s, v.origin))
    for points in tracks.values():
        t, s, origin = zip(*points, strict=True)
        colour = COLOURS.get(origin[0], UNKNOWN_COLOUR)
        ax.plot(t, s, "-", color=colour, lw=1.0, alpha=0.7, marker=".", ms=2.5)
    t = np.array([sc.step for sc in scenes])
    s = np.array([sc.ego.s for sc in scenes])
    left = np.array([sc.ego.d > LEFT_OF_LANE_0 for sc in scenes])
    for lane_left, style in ((False, "-"), (True, "--")):  # a segment per lane, its end kept
        keep = (left == lane_left) | np.r_[left[1:] == lane_left, False]
        ax.plot(t, np.where(keep, s, np.nan), style, color=COLOURS["ego"], lw=2.6, zorder=4)
    for action, (marker, size, _label) in MARKERS.items():
        hits = [(sc.step, sc.ego.s) for sc in scenes if sc.action == action]
        if hits:
            ax.plot(*zip(*hits, strict=True), marker, ls="", ms=size, mfc="white",
                    mec="black", mew=0.8, zorder=5)  # fmt: skip
    crash = [sc for sc in scenes if sc.crash is not None]
    if crash:
        ax.plot(crash[0].step, crash[0].ego.s, "X", ms=15, color="black", zorder=6)
    for letter, m in zip("abc", marks, strict=False):
        ax.axvline(m, color="0.3", ls=":", lw=1)
        ax.text(m, 1.0, f"({letter})", transform=ax.get_xaxis_transform(), ha="center",
                va="bottom", fontsize=9)  # fmt: skip
    ax.set_title(title, fontsize=10, pad=14)
    ax.set_xlabel("time (s)")
    ax.grid(alpha=0.3)


def title_of(trace: dict) -> str:
    stats = trace["episode"]["episode"]
    end = "collision" if stats["crashed"] else "no collision"
    return f"{trace['policy']}: return {stats['reward']:.1f}, {end}"


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("a", help="trace JSON, run directory, or keep_lane / anticipate")
    parser.add_argument("b", help="the same for the second policy")
    parser.add_argument("--region", required=True)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--out", type=Path, default=Path("."), help="folder of the figure and traces (made)"
    )
    parser.add_argument("--name", default="case_study")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    sources = [args.a, args.b]
    targets = trace_names(sources, args.out, args.name)
    try:
        traces = [
            trace_of(s, args.region, args.seed, t) for s, t in zip(sources, targets, strict=True)
        ]
    except DLEError as exc:
        sys.exit(f"error: {exc}")
    scenes = [[Scene.from_dict(d) for d in tr["episode"]["scenes"]] for tr in traces]
    if {tr["episode"]["seed"] for tr in traces} != {traces[0]["episode"]["seed"]}:
        sys.exit("error: the two traces are of different seeds, so of different traffic")
    region = load_region(args.region)  # a name or a folder, as the traces were played on
    graph = build_lane_graph(region.net_file)
    marks = moments(*scenes)

    fig = plt.figure(figsize=(8.0, 8.2))
    outer = fig.add_gridspec(2, 1, height_ratios=[3.3, 2.2], hspace=0.2, left=0.09,
                             right=0.99, top=0.87, bottom=0.01)  # fmt: skip
    upper = outer[0].subgridspec(1, 2, wspace=0.06)
    lower = outer[1].subgridspec(len(marks), 2, wspace=0.06, hspace=0.45)
    top = [fig.add_subplot(upper[0, 0])]
    top.append(fig.add_subplot(upper[0, 1], sharey=top[0], sharex=top[0]))
    for ax, tr, sc in zip(top, traces, scenes, strict=True):
        space_time(ax, sc, title_of(tr), marks)
    top[0].set_ylabel("position along the ego's route (m)")
    top[1].tick_params(labelleft=False)
    for row, (letter, t) in enumerate(zip("abc", marks, strict=False), start=1):
        for col, sc in enumerate(scenes):
            ax = fig.add_subplot(lower[row - 1, col])
            scene = sc[min(t, len(sc) - 1)]
            draw_on(ax, graph, scene, view=SNAPSHOT_VIEW, text=False)
            what = scene.action or "start"
            speed = scene.ego.speed * 3.6
            note = " COLLISION" if scene.crash is not None else ""
            ax.set_title(f"({letter}) t = {scene.step} s: {what}, {speed:.0f} km/h{note}",
                         fontsize=9, loc="left")  # fmt: skip
    decisions = [
        plt.Line2D([], [], marker=m, ls="", mfc="white", mec="black", label=label)
        for m, _size, label in MARKERS.values()
    ]
    lanes = [
        plt.Line2D([], [], ls=style, color=COLOURS["ego"], lw=2, label=f"ego, {lane}")
        for style, lane in (("-", "right lane"), ("--", "left lane"))
    ]
    zone = plt.Rectangle((0, 0), 1, 1, color="gold", alpha=0.3, label="conflict zone")
    crash = plt.Line2D([], [], marker="X", ls="", color="black", ms=9, label="collision")
    fig.legend(handles=[*legend_handles()[1:], *lanes, zone, *decisions, crash], loc="upper center",
               ncols=6, fontsize=8, frameon=False, bbox_to_anchor=(0.5, 0.975))  # fmt: skip
    seed = traces[0]["episode"]["seed"]
    fig.suptitle(f"{region.id}, seed {seed}: the same traffic, two policies", y=0.998,
                 fontsize=11)  # fmt: skip
    save(fig, args.out, args.name)


if __name__ == "__main__":
    main()
