"""``dle-sumo build-net REGION``: rebuild the net from the folder's plain XML inputs.

The manifest's ``netconvert`` field is a netconvert command line, parsed without a shell
and run with the netconvert of the installed eclipse-sumo wheel, in the region's folder.
A region folder is untrusted input (copying one is how a region is added), so the line
may run nothing but netconvert and may name no file outside the folder.
"""

from __future__ import annotations

import argparse
import re
import shlex
import subprocess
from pathlib import Path

from dle_sumo.errors import DLEError
from dle_sumo.regions import MANIFEST, load_region
from dle_sumo.sim.binaries import sumo_binary

PROGRAM = "netconvert"
# options that make netconvert read further options (which could name any file)
REFUSED = frozenset({"--configuration-file", "--configuration"})
# short options are refused altogether: they cluster and take glued values (-vc f, -cf),
# so a short -c hides too easily; every netconvert option has a long name
_SHORT = re.compile(r"^-[A-Za-z]")
TIMEOUT_S = 600


def netconvert_words(line: str, folder: Path, manifest: Path) -> list[str]:
    """The netconvert arguments of a manifest line, every path-like value inside ``folder``."""
    try:
        words = shlex.split(line)
    except ValueError as exc:
        raise DLEError(f"{manifest}: field 'netconvert' cannot be parsed ({exc})") from None
    if not words or words[0] != PROGRAM:
        first = words[0] if words else ""
        raise DLEError(
            f"{manifest}: field 'netconvert' must start with '{PROGRAM}' (the only program "
            f"build-net runs), got {first!r}"
        )
    for word in words[1:]:
        option, eq, value = word.partition("=") if word.startswith("-") else ("", "", word)
        if _SHORT.match(option):
            raise DLEError(
                f"{manifest}: field 'netconvert' may not use the short option {option} "
                f"(short options can hide -c, a configuration file naming files outside "
                f"{folder}): write the long name (e.g. --node-files for -n)"
            )
        if option in REFUSED:
            raise DLEError(
                f"{manifest}: field 'netconvert' may not use {option} (a configuration file "
                f"could name files outside {folder}); put the options on the line"
            )
        if option and not eq:
            if "/" in option or "\\" in option:  # a path where an option name belongs
                _check_inside("/", folder, manifest, shown=option)
            continue  # a bare option name (or a negative number)
        for part in value.split(","):  # netconvert takes comma-separated file lists
            _check_inside(part, folder, manifest)
    return words[1:]


def _check_inside(value: str, folder: Path, manifest: Path, shown: str = "") -> None:
    """Refuses a value that, read as a path, leaves the folder (absolute, '..', symlink)."""
    if not value:
        return
    root = folder.resolve()
    target = (root / value).resolve()
    if Path(value).is_absolute() or ".." in Path(value).parts or not target.is_relative_to(root):
        raise DLEError(
            f"{manifest}: field 'netconvert' names {shown or value!r}, outside the region folder "
            f"{folder}; inputs and output must be files inside it"
        )


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("region", help="region name or folder")


def run_netconvert(folder: Path, line: str, manifest: Path) -> None:
    """Runs a manifest's netconvert line in ``folder`` (checked by netconvert_words)."""
    words = [sumo_binary(PROGRAM), *netconvert_words(line, folder, manifest)]
    try:
        done = subprocess.run(words, cwd=folder, capture_output=True, text=True, timeout=TIMEOUT_S)
    except subprocess.TimeoutExpired:
        raise DLEError(f"netconvert for {folder} ran past {TIMEOUT_S} s") from None
    except OSError as exc:
        raise DLEError(f"cannot run {words[0]} for {folder}: {exc}") from None
    if done.returncode != 0:
        last = (done.stderr.strip().splitlines() or ["(no message)"])[-1]
        raise DLEError(f"netconvert failed for {folder}: {last}")


def main(args: argparse.Namespace) -> int:
    region = load_region(args.region)
    manifest = region.folder / MANIFEST
    if not region.netconvert:
        raise DLEError(f"{manifest}: no 'netconvert' field to rebuild from")
    run_netconvert(region.folder, region.netconvert, manifest)
    print(f"rebuilt {region.net_file}")
    return 0
