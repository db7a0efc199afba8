"""``dle-sumo build-net REGION``: rebuild the net from the folder's plain XML inputs.

The command is the manifest's ``netconvert`` field, run with the netconvert of the
installed eclipse-sumo wheel, in the region's folder.
"""

from __future__ import annotations

import argparse
import shlex
import subprocess

from dle_sumo.errors import DLEError
from dle_sumo.regions import load_region
from dle_sumo.sim.binaries import sumo_binary


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("region", help="region name or folder")


def main(args: argparse.Namespace) -> int:
    region = load_region(args.region)
    if not region.netconvert:
        raise DLEError(f"{region.folder / 'region.toml'}: no 'netconvert' field to rebuild from")
    words = shlex.split(region.netconvert)
    words[0] = sumo_binary(words[0])
    done = subprocess.run(words, cwd=region.folder, capture_output=True, text=True)
    if done.returncode != 0:
        last = (done.stderr.strip().splitlines() or ["(no message)"])[-1]
        raise DLEError(f"netconvert failed for {region.folder}: {last}")
    print(f"rebuilt {region.net_file}")
    return 0
