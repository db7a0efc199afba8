"""``dle-sumo collect``: build a region's local-data container (docs/method.md §6).

Either runs the region's own traffic headlessly through libsumo (no ego, ``--runs``
seeded runs of ``--seconds`` simulated seconds after the region's warm-up, with the SUMO
options the env uses) or reads SUMO FCD files (``--from-fcd``). Both feed one aggregator,
and the container is written atomically beside the region's net.
"""

from __future__ import annotations

import argparse
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import libsumo
import numpy as np
from tqdm import tqdm

from dle_sumo.errors import (
    DLEError,
    cli_number,
    describe,
    in_range,
    nonneg_int,
    positive_int,
    writable_file,
)
from dle_sumo.files.paths import real, written_at
from dle_sumo.local.aggregate import Aggregator, Snapshot
from dle_sumo.local.container import FORMAT, VERSION, Container, node_keys, save_container
from dle_sumo.local.fcd import aggregate_fcd, check_fcd_files
from dle_sumo.regions import MANIFEST, Region, load_region
from dle_sumo.regions.routes import check_routes
from dle_sumo.road.lane_graph import LaneGraph, build_lane_graph
from dle_sumo.sim.behaviours import BehaviourRunner
from dle_sumo.sim.session import sumo_args, sumo_reported

DEFAULT_RUNS = 8
DEFAULT_SECONDS = 900.0
DEFAULT_SEED = 1
MAX_SECONDS = 86_400.0  # simulated s per run: a day
# SUMO steps over all runs (the shipped 8 x 900 s at 0.1 s: 72,000): each bound alone
# allowed a day of 1 ms steps, 86 million a run
MAX_TOTAL_STEPS = 10_000_000


def _container(region: Region, graph: LaneGraph, agg: Aggregator, source: dict) -> Container:
    meta = {
        "format": FORMAT,
        "version": VERSION,
        "region": region.id,
        "net_file": region.net_file.name,
        "net_sha256": region.net_checksum(),
        "n_nodes": graph.n_nodes,
        "sumo_version": libsumo.getVersion()[1],
        "vehicle_seconds": round(agg.vehicle_seconds, 3),
        "snapshots": agg.snapshots,
        **source,
    }
    return Container(meta=meta, node_keys=node_keys(graph), sums=agg.sums)


def _portable_args(region: Region) -> list[str]:
    """The env's SUMO options without file paths and seed, so meta is machine-independent."""
    args = [str(a) for a in sumo_args(region, 0)]
    out = []
    skip = False
    for a in args:
        if skip:
            skip = False
            continue
        if a in ("-n", "-r", "--seed"):
            skip = True
            continue
        out.append(a)
    return out


def collect_sumo(
    region: Region,
    graph: LaneGraph | None = None,
    runs: int = DEFAULT_RUNS,
    seconds: float = DEFAULT_SECONDS,
    seed: int = DEFAULT_SEED,
    every: int = 1,
    warmup: float | None = None,
    extra_sumo: tuple[str, ...] = (),
    progress: bool = True,
) -> tuple[Container, dict]:
    """Runs ``runs`` seeded simulations (seeds seed, seed+1, ...) and aggregates them;
    returns the container and timing figures (vehicle-seconds per wall second)."""
    _check_collection(region, runs, seconds, seed, every)
    # what SUMO would refuse mid-run (a disconnected route), first
    check_routes(region.route_file, region.net_file)
    graph = graph or build_lane_graph(region.net_file)
    agg = Aggregator(region.net_file, graph)
    warmup = region.warmup if warmup is None else float(warmup)
    steps = int(round(seconds / region.step_length))
    seeds = [seed + r for r in range(runs)]
    behaviour = BehaviourRunner(region) if region.behaviours else None
    wall = 0.0
    # leave=None: the bar stays when it is the only one, goes when nested (make-regions)
    bar = tqdm(
        total=runs * steps, unit="step", desc=f"collect {region.id}", disable=not progress,
        leave=None,
    )  # fmt: skip
    try:
        for run, s in enumerate(seeds, 1):
            bar.set_postfix_str(f"run {run}/{runs} (seed {s})")
            with sumo_reported(region):
                libsumo.start(["sumo", *sumo_args(region, s), *extra_sumo])
            try:
                if warmup > 0:
                    libsumo.simulationStep(region.begin + warmup)
                agg.new_run()
                if behaviour is not None:
                    behaviour.new_run(s, libsumo)
                wall += _run(agg, steps, every, region, bar, behaviour)
            finally:
                libsumo.close()
    finally:
        bar.close()
    if agg.vehicle_seconds == 0:
        raise DLEError(
            f"{region.route_file}: no vehicle was on a lane of {region.net_file} in "
            f"{runs} run(s) of {seconds:g} s; nothing to collect (the container is left as is)"
        )
    settings = {
        "runs": runs, "seconds": seconds, "seed": seed, "every": every, "warmup": warmup,
        "step_length": region.step_length, "sumo_args": _portable_args(region),
        "extra_sumo": list(extra_sumo),
    }  # fmt: skip
    return _container(region, graph, agg, _sumo_source(region, seeds, settings)), _timing(
        agg, wall, runs * seconds
    )


def _sumo_source(region: Region, seeds: list[int], settings: dict) -> dict:
    """What a container collected from SUMO runs records of them."""
    return {
        "source": "sumo", "routes_sha256": region.route_checksum(), "seeds": seeds,
        "settings": settings,
    }  # fmt: skip


def _timing(agg: Aggregator, wall: float, sim_seconds: float) -> dict:
    """How fast the collection ran: vehicle-seconds and simulated seconds per wall second."""
    return {
        "wall_s": wall,
        "vehicle_seconds": agg.vehicle_seconds,
        "vehicle_seconds_per_wall_s": agg.vehicle_seconds / wall if wall else 0.0,
        "sim_seconds_per_wall_s": sim_seconds / wall if wall else 0.0,
    }


def _check_collection(region: Region, runs: int, seconds: float, seed: int, every: int) -> None:
    """Settings that finish and make sense, and a process free for libsumo."""
    if runs < 1 or every < 1 or not in_range(seconds, 0.0, MAX_SECONDS, lo_open=True):
        raise DLEError(
            f"--runs ({runs}) and --every ({every}) must be >= 1, --seconds ({seconds}) "
            f"finite and {describe(0.0, MAX_SECONDS, True)}"
        )
    if seed < 0:
        raise DLEError(f"--seed must be >= 0 (SUMO's seeds are unsigned), got {seed}")
    total = runs * seconds / region.step_length
    if total > MAX_TOTAL_STEPS:
        raise DLEError(
            f"--runs x --seconds / step_length = {runs} x {seconds:g} / {region.step_length:g}"
            f" = {total:,.0f} SUMO steps must be <= {MAX_TOTAL_STEPS:,}"
        )
    if every * region.step_length > seconds:  # each snapshot stands for every steps
        raise DLEError(
            f"--every {every}: a snapshot every {every * region.step_length:g} s is longer "
            f"than the {seconds:g} s collected (--seconds); at most "
            f"{max(1, int(seconds / region.step_length))}"
        )
    check_traffic(region)
    if libsumo.simulation.isLoaded():
        raise DLEError(
            "a libsumo simulation is already running in this process (an env?); libsumo holds "
            "one per process, so collect in a process of its own"
        )


def _run(agg: Aggregator, steps: int, every: int, region: Region, bar, behaviour=None) -> float:
    """One started simulation's ``steps``, every ``every``-th a snapshot, the region's
    declared behaviours applied once a decision period as in the env; its wall time."""
    veh = libsumo.vehicle
    dt = region.step_length * every
    period = max(1, int(round(region.decision_period / region.step_length)))
    start = time.perf_counter()
    for step in range(steps):
        if behaviour is not None and step % period == 0:
            behaviour.apply(libsumo)
        libsumo.simulationStep()
        if step % every == 0:
            ids = veh.getIDList()
            agg.add(
                Snapshot(
                    dt=dt,
                    ids=list(ids),
                    lanes=[veh.getLaneID(v) for v in ids],
                    pos=np.array([veh.getLanePosition(v) for v in ids]),
                    speed=np.array([veh.getSpeed(v) for v in ids]),
                    angle=np.array([veh.getAngle(v) for v in ids]),
                )
            )
        if step % 100 == 99:
            bar.update(100)
    wall = time.perf_counter() - start
    bar.update(steps % 100)
    return wall


TRAFFIC_TAGS = ("vehicle", "flow", "trip", "personFlow", "person", "container")


def check_traffic(region: Region) -> None:
    """Refuses a route file that defines no traffic: collecting it would write an empty
    container over the region's own. (sumo_options may name no route or additional file:
    the route file is all the traffic.)"""
    try:
        for _event, elem in ET.iterparse(region.route_file, events=("start",)):
            if elem.tag in TRAFFIC_TAGS:
                return
    except ET.ParseError as exc:
        raise DLEError(f"{region.route_file}: malformed route file ({exc})") from None
    raise DLEError(
        f"{region.route_file}: defines no traffic (no <vehicle>, <flow> or <trip>); "
        f"nothing to collect, {region.local_data_file.name} is left as is"
    )


def collect_fcd(
    region: Region, paths: list[Path], graph: LaneGraph | None = None, begin: float = 0.0
) -> Container:
    """The same container from FCD files logged on this region's net."""
    graph = graph or build_lane_graph(region.net_file)
    agg = Aggregator(region.net_file, graph)
    source = {"source": "fcd", "seeds": [], "settings": aggregate_fcd(agg, paths, begin)}
    if agg.vehicle_seconds == 0:
        raise DLEError(
            f"{paths[0]}: no vehicle in the FCD files is on a lane of {region.net_file} "
            f"(FCD from another net?)"
        )
    return _container(region, graph, agg, source)


SUMO_RUN_OPTIONS = {
    "runs": DEFAULT_RUNS,
    "seconds": DEFAULT_SECONDS,
    "seed": DEFAULT_SEED,
    "every": 1,
}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("region", help="region name under networks/ or a region folder")
    parser.add_argument("--runs", type=positive_int, help=f"seeded runs (default {DEFAULT_RUNS})")
    parser.add_argument(
        "--seconds",
        type=cli_number(float, 0.0, MAX_SECONDS, lo_open=True),
        help=f"simulated s logged per run (default {DEFAULT_SECONDS:g})",
    )
    parser.add_argument(
        "--seed", type=nonneg_int, help=f"seed of the first run (default {DEFAULT_SEED})"
    )
    parser.add_argument("--every", type=positive_int, help="log every k-th SUMO step (default 1)")
    parser.add_argument(
        "--from-fcd", nargs="+", type=Path, metavar="FILE", help="build from SUMO FCD files"
    )
    parser.add_argument(
        "--begin",
        type=cli_number(float, 0.0),
        help="with --from-fcd: skip timesteps before this (default 0)",
    )
    parser.add_argument(
        "--out", type=Path, help="container file (default: the region's local_data.npz)"
    )
    parser.add_argument("--quiet", action="store_true", help="no progress bar")


def _source_options(args: argparse.Namespace) -> dict:
    """The options of the chosen source, refusing those of the other (silently ignored)."""
    if args.from_fcd:
        given = [f"--{n}" for n in SUMO_RUN_OPTIONS if getattr(args, n) is not None]
        if given:
            raise DLEError(f"{', '.join(given)} cannot be used with --from-fcd (no SUMO runs)")
        return {"begin": 0.0 if args.begin is None else args.begin}
    if args.begin is not None:
        raise DLEError("--begin applies only with --from-fcd")
    return {
        n: d if getattr(args, n) is None else getattr(args, n) for n, d in SUMO_RUN_OPTIONS.items()
    }


def _region_folder_of(path: Path) -> Path | None:
    """The region folder (one holding a manifest) that ``path`` lies in, if any."""
    return next((d for d in path.parents if (d / MANIFEST).is_file()), None)


def output_file(out: Path | None, region: Region, inputs: list[Path]) -> Path:
    """Where the container goes: not over an input, and in a region folder only as that
    region's own local_data.npz (its other files, and other regions', are theirs). Checked
    where the atomic write lands: a symlink at the name is replaced, not followed."""
    path = Path(out or region.local_data_file)
    lands = written_at(path)
    for file in inputs:
        if lands in (real(file), written_at(file)):
            raise DLEError(f"--out {path}: is the input {file}, which the container would replace")
    folder = _region_folder_of(lands)
    if folder is not None and lands != written_at(region.local_data_file):
        raise DLEError(
            f"--out {path}: lies in the region folder {folder}, whose files are its own; "
            f"write the container to {region.local_data_file.name} of its own region (the "
            f"default) or outside region folders"
        )
    return writable_file(path)


def main(args: argparse.Namespace) -> int:
    region = load_region(args.region)
    options = _source_options(args)
    fcd = check_fcd_files(args.from_fcd) if args.from_fcd else []
    out = output_file(args.out, region, fcd)
    if fcd:
        container = collect_fcd(region, fcd, **options)
        timing = None
    else:
        container, timing = collect_sumo(region, progress=not args.quiet, **options)
    try:
        save_container(container, out)
    except OSError as exc:  # a full disk (ENOSPC), a quota: the atomic write left nothing
        raise DLEError(
            f"{out}: cannot write the container ({exc.strerror or exc}); nothing was "
            f"written, an earlier container there is left as is"
        ) from None
    valid = int(container.valid.sum())
    line = (
        f"{out}: {container.n_nodes} lane nodes ({valid} with data), "
        f"{container.meta['vehicle_seconds']:.0f} vehicle-s, {out.stat().st_size} bytes"
    )
    if timing:
        line += (
            f"; {timing['vehicle_seconds_per_wall_s']:.0f} vehicle-s per wall s "
            f"({timing['sim_seconds_per_wall_s']:.0f} sim s per wall s)"
        )
    print(line)
    return 0
