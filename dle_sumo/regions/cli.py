"""``dle-sumo regions``: the regions found, one line each with their manifest fields, after
checking each one's route file against its net as the env will."""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import asdict

from dle_sumo.regions import check_unique_ids, load_region, shipped_region_folders
from dle_sumo.regions.routes import check_routes


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("folders", nargs="*", help="region folders (default: the shipped ones)")
    p.add_argument("--json", action="store_true", help="one JSON object per region")


def main(args: argparse.Namespace) -> int:
    folders = args.folders or shipped_region_folders()
    regions = [load_region(folder) for folder in folders]  # manifests, route files
    check_unique_ids(regions)
    for r in regions:
        check_routes(r.route_file, r.net_file)
    for r in regions:
        if args.json:
            print(json.dumps(asdict(r), default=str))
            continue
        route = ">".join(r.ego.route) or f"{r.ego.origin}..{r.ego.destination} (routed)"
        extra = (f" begin={r.begin:g}s" if r.begin else "") + ("" if r.study else " (not in study)")
        print(
            f"{r.id:<14} pair={r.pair:<10} g={r.global_position} horizon={r.horizon} "
            f"period={r.decision_period}s limit={r.speed_limit}m/s{extra} "
            f"ego_route={route}  {r.name}"
        )
    print(
        f"checked {len(regions)} region(s): manifest, and route file against the net (the "
        f"ego's vType, the vehicles' vTypes, routes, edges and depart lanes)",
        file=sys.stderr,
    )
    return 0
