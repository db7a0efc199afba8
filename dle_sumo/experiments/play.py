"""``dle-sumo play``: watch a policy drive, greedily, in one region.

A trained run's policy (``RUN_DIR``) or one of the region check's scripted policies
(``--policy keep_lane|anticipate|park``, so a region's hazard can be shown without
training; park only slows down, the floor of the driving score D).
``--gui`` runs the episodes in sumo-gui through TraCI, the ego red and ringed and the view
following it; ``--video FILE.gif|FILE.mp4`` writes the env's rendering, a frame per
decision (vehicles coloured by origin, the decision and speed written on each, a collision
marked); ``--trace FILE.json`` records every decision's scene (``env/scene.py``), which the
case-study figure (``analysis/plot_case_study.py``) draws.
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import json
import os
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from dle_sumo.env.config import EnvConfig
from dle_sumo.errors import DLEError, cli_number, nonneg_int, positive_int, writable_file
from dle_sumo.experiments import region_check
from dle_sumo.experiments.common.runner import run_episode
from dle_sumo.experiments.common.setup import check_device, make_env, set_threads
from dle_sumo.experiments.common.video import VideoWriter, check_video_path
from dle_sumo.experiments.evaluate import MODELS, load_policy
from dle_sumo.files.atomic import write_text_atomic
from dle_sumo.regions import distinct_regions

# the region check's policies by their plain names ("A keep_lane" -> "keep_lane")
SCRIPTED = {name.split()[-1]: rule for name, rule in region_check.SCRIPTED.items()}
VIDEO_FPS = 2.0  # frames (decisions of 1 s) per second: twice real time


@dataclass(frozen=True)
class Driver:
    """A policy to play: its label, the env settings it needs and its decision function
    ``act(env, obs, info)`` (the env: scripted policies read the traffic through it)."""

    label: str
    env_config: EnvConfig
    local: bool
    act: Callable


def scripted_driver(name: str) -> Driver:
    rule = SCRIPTED[name]

    def act(env, obs, info):  # the env's region: a generated one's id names no shipped folder
        region = next(r for r in env.regions if r.id == info["region"])
        return rule(obs, info, env.sumo, region=region)

    return Driver(name, EnvConfig(), False, act)


def run_driver(
    run_dir: Path, local: bool | None = None, device: str = "cpu", which: str = "best"
) -> Driver:
    """A run's saved policy, greedy; ``load_policy`` refuses another observation layout."""
    if not Path(run_dir).is_dir():
        raise DLEError(f"{run_dir}: not a directory (expected a training run directory)")
    agent, saved = load_policy(Path(run_dir), device, which)
    local = agent.use_local if local is None else bool(local)
    label = f"{saved['agent']} ({Path(run_dir).name}, {saved['model']} weights)"
    return Driver(label, saved["env_config"], local, lambda env, o, i: agent.act(o, i, 0.0, None))


def check_display() -> None:
    """sumo-gui needs a display: say so before anything starts, not as a Qt crash."""
    if sys.platform.startswith("linux") and not (
        os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
    ):
        raise DLEError(
            "--gui: no display here (DISPLAY and WAYLAND_DISPLAY are unset), so sumo-gui "
            "cannot open; write a video instead with --video FILE.mp4 or FILE.gif"
        )


def play(
    env,
    driver: Driver,
    region: str,
    seeds: list[int],
    *,
    on_frame: Callable | None = None,
    trace: bool = False,
    delay_s: float = 0.0,
    max_steps: int | None = None,
) -> list[dict]:
    """Plays one episode per seed; per episode its stats and, with ``trace``, the scene
    after the reset and after every decision. ``on_frame`` gets each rendered frame."""
    base = env.unwrapped
    episodes = []
    for seed in seeds:
        scenes: list[dict] = []

        def look(*_, scenes=scenes):
            if trace:
                scenes.append(base.scene().to_dict())
            if on_frame is not None:
                on_frame(env.render())
            if delay_s:
                time.sleep(delay_s)

        stats = run_episode(
            env,
            lambda obs, info: driver.act(base, obs, info),
            seed=seed,
            options={"region": region, "local_data": driver.local},
            on_reset=look,
            on_step=look,
            max_steps=max_steps,
        )
        episodes.append({"seed": seed, "episode": stats.to_dict(), "scenes": scenes})
    return episodes


def outcome(stats: dict) -> str:
    crash = stats["crash"]
    if stats["crashed"]:
        kind = crash["kind"] if crash else "unrecorded"
        origin = (crash or {}).get("other_origin") or "unknown"
        return f"collision ({kind}, with a {origin} vehicle)"
    return "ended" if stats["complete"] else "stopped at --max-steps"


def add_arguments(parser) -> None:
    parser.add_argument("run_dir", type=Path, nargs="?", help="a training run directory")
    parser.add_argument(
        "--policy", choices=sorted(SCRIPTED), help="a scripted policy instead of a run"
    )
    parser.add_argument("--region", required=True, help="a region's name or folder")
    parser.add_argument("--seed", type=nonneg_int, default=0, help="episode k uses seed + k")
    parser.add_argument("--episodes", type=positive_int, default=1)
    parser.add_argument(
        "--local",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="give local data (default: the run's agent decides)",
    )
    parser.add_argument("--model", choices=sorted(MODELS), default="best")
    parser.add_argument("--gui", action="store_true", help="show sumo-gui (needs a display)")
    parser.add_argument("--video", type=Path, metavar="FILE", help="write FILE.mp4 or FILE.gif")
    parser.add_argument(
        "--delay",
        type=cli_number(float, 0.0, 60_000.0),
        default=0.0,
        metavar="MS",
        help="pause after each decision, in ms (to follow it in sumo-gui)",
    )
    parser.add_argument(
        "--max-steps", type=positive_int, metavar="N", help="at most N decisions per episode"
    )
    parser.add_argument("--trace", type=Path, metavar="FILE", help="write every scene as JSON")
    parser.add_argument("--device", default="cpu")


def main(args) -> int:
    if args.gui:
        check_display()
    if (args.run_dir is None) == (args.policy is None):
        raise DLEError("play: give a training run directory or --policy NAME (one of the two)")
    if args.policy is not None and args.local is not None:
        raise DLEError("--local/--no-local: a scripted policy reads no local data")
    video = check_video_path(args.video) if args.video is not None else None
    trace_path = writable_file(args.trace, "--trace") if args.trace is not None else None
    (region,) = distinct_regions([args.region], "--region")
    set_threads(1)
    if args.policy is not None:
        driver = scripted_driver(args.policy)
    else:
        driver = run_driver(args.run_dir, args.local, check_device(args.device), args.model)
    config = driver.env_config
    if args.gui:
        config = dataclasses.replace(config, sim=dataclasses.replace(config.sim, gui=True))
    seeds = [args.seed + k for k in range(args.episodes)]
    env = make_env([args.region], config, render_mode="rgb_array" if video else None)
    try:
        writer = VideoWriter(video, VIDEO_FPS) if video else None
        with writer or contextlib.nullcontext():
            episodes = play(
                env,
                driver,
                region.id,
                seeds,
                on_frame=writer.add if writer else None,
                trace=trace_path is not None,
                delay_s=args.delay / 1000.0,
                max_steps=args.max_steps,
            )
    finally:
        env.close()
    for e in episodes:
        s = e["episode"]
        print(
            f"{driver.label} on {region.id}, seed {e['seed']}: return {s['reward']:.2f} over "
            f"{s['steps']} decisions, {outcome(s)}"
        )
    if writer:
        print(f"{video}: {writer.frames} frames")
    if trace_path is not None:
        record = {"policy": driver.label, "region": region.id, "local_data": driver.local}
        write_text_atomic(trace_path, json.dumps({**record, "episodes": episodes}))
        print(trace_path)
    return 0
