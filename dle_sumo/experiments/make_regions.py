"""``dle-sumo make-regions``: N complete region folders of one family, sampled from ranges.

Each region's geometry and driver style are drawn from the family's ranges
(``ranges.py``) with a generator seeded by (seed, family, index), so region k is the same
for any ``--count`` above k and a fresh clone rebuilds the folders byte for byte. A folder
holds what a shipped one does: plain XML, the net (netconvert, its "generated on" date
stripped so the file is reproducible), routes, manifest, local data (``collect``), and
``sampled.json`` (the values drawn). ``--check-episodes`` runs check-regions' scripted
policies on every region and writes the ranking beside the folders. A family with a
latent field (``Family.latent``) can have it pinned on the last regions
(``--latent-last``: the scaling study's held-out values); those regions then depend on
``--count`` (they are the last ones), the others do not.

Everything is written into a temporary folder beside ``--out`` and renamed into place
when complete: a failure or a kill leaves ``--out`` as it was. ``--out`` must be new,
empty, or an earlier make-regions output (which is replaced).
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import re
import shutil
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
from tqdm import tqdm

from dle_sumo.errors import DLEError, cli_number, nonneg_int, number, positive_int, writable_dir
from dle_sumo.experiments.region_check import check_regions, markdown_table
from dle_sumo.files.atomic import is_temp, remove_stale_temps, temp_path
from dle_sumo.files.json_table import read_table
from dle_sumo.files.lock import claim
from dle_sumo.local.collect import collect_sumo
from dle_sumo.local.container import save_container
from dle_sumo.regions import MANIFEST, Region, load_region
from dle_sumo.regions.families import DECISION_PERIOD, DEPART_POS, HORIZON, RegionFiles
from dle_sumo.regions.ranges import FamilyRanges
from dle_sumo.regions.registry import FAMILIES
from dle_sumo.sim.netconvert import run_netconvert

MARKER = "generated.json"  # what make-regions wrote in --out; no marker, no replacing
SAMPLED = "sampled.json"  # in each region folder: the values drawn, as built
RANKING = ("ranking.json", "ranking.md")
NETCONVERT = (
    "netconvert --node-files plain.nod.xml --edge-files plain.edg.xml --connection-files "
    "plain.con.xml --output-file net.net.xml --no-turnarounds true "
    "--offset.disable-normalization true"
)
_NET_DATE = re.compile(rb"<!-- generated on \S+ by ")  # netconvert has no option to omit it
MIN_SPACING_KM = 1.0  # between two generated regions' global positions
MAX_COUNT = 10_000
# local data: collect's defaults, as the shipped regions (8 runs of 900 s, seeds 1..8)
COLLECT_RUNS, COLLECT_SECONDS, COLLECT_SEED = 8, 900.0, 1
CHECK_EPISODES, CHECK_SEED = 50, 0


@dataclass(frozen=True)
class GenerateConfig:
    """One make-regions run."""

    family: str
    count: int
    seed: int = 0
    ranges: FamilyRanges | None = None  # None: the family's defaults
    collect_runs: int = COLLECT_RUNS
    collect_seconds: float = COLLECT_SECONDS
    check_episodes: int = CHECK_EPISODES
    # the family's latent field on the last len(latent_last) regions, in order (a family
    # with a latent field only); empty: sampled on every region
    latent_last: tuple[float, ...] = ()
    ids: tuple[str, ...] = field(init=False)

    def __post_init__(self):
        if self.family not in FAMILIES:
            raise DLEError(f"--family must be one of {', '.join(FAMILIES)}, got {self.family!r}")
        if not 1 <= self.count <= MAX_COUNT:
            raise DLEError(f"--count must be in [1, {MAX_COUNT}], got {self.count}")
        if self.seed < 0:
            raise DLEError(f"--seed must be >= 0, got {self.seed}")
        if self.ranges is None:
            object.__setattr__(self, "ranges", FAMILIES[self.family].ranges())
        elif type(self.ranges) is not FAMILIES[self.family].ranges:
            raise DLEError(f"ranges of {type(self.ranges).__name__} for family {self.family}")
        pinned = latent_values(self.family, self.latent_last, "--latent-last")
        if len(pinned) > self.count:
            raise DLEError(f"--latent-last: {len(pinned)} values for {self.count} regions")
        object.__setattr__(self, "latent_last", pinned)
        width = max(3, len(str(self.count - 1)))
        ids = tuple(f"{self.family}_s{self.seed}_{k:0{width}d}" for k in range(self.count))
        object.__setattr__(self, "ids", ids)


def latent_values(family: str, values, where: str) -> tuple[float, ...]:
    """Values for the family's latent field, each finite and within its bounds; refused
    for a family without one (one line naming ``where``)."""
    if not isinstance(values, tuple | list):
        raise DLEError(f"{where} must be a list of numbers, got {values!r}")
    if not values:
        return ()
    latent = FAMILIES[family].latent
    if latent is None:
        raise DLEError(f"{where}: family {family} has no latent field to pin")
    lo, hi = FAMILIES[family].ranges.bounds()[latent]
    for v in values:
        if isinstance(v, bool) or not isinstance(v, int | float):
            raise DLEError(f"{where} ({latent}) must be numbers, got {v!r}")
        number(f"{where} ({latent})", v, lo, hi)
    return tuple(float(v) for v in values)


# -- one region -----------------------------------------------------------------------------
def sample_values(cfg: GenerateConfig, k: int, taken: list[tuple[float, float]]) -> dict:
    """Region k's values; its global position redrawn (same generator) while within
    MIN_SPACING_KM of an earlier region's; the latent field pinned on the last regions."""
    assert cfg.ranges is not None
    rng = np.random.default_rng([cfg.seed, FAMILIES[cfg.family].code, k])
    values = cfg.ranges.sample(rng)
    pin = k - (cfg.count - len(cfg.latent_last))
    if pin >= 0:
        values[str(FAMILIES[cfg.family].latent)] = cfg.latent_last[pin]
    for _ in range(1000):
        g = (values["global_x"], values["global_y"])
        if all(np.hypot(g[0] - x, g[1] - y) >= MIN_SPACING_KM for x, y in taken):
            return values
        again = cfg.ranges.sample(rng)
        values["global_x"], values["global_y"] = again["global_x"], again["global_y"]
    raise DLEError(
        f"global_x / global_y ranges too small for {cfg.count} regions {MIN_SPACING_KM:g} km apart"
    )


def pair_name(cfg: GenerateConfig) -> str:
    """The generated regions' own pair, ``<family>_s<seed>``: never a shipped pair's name,
    so a generated folder copied into networks/ does not join a shipped pair (it is also
    marked ``study = false``: kept out of ``reproduce`` and ``check-regions --pair all``)."""
    return f"{cfg.family}_s{cfg.seed}"


def manifest_text(region_id: str, family: str, pair: str, values: dict, files: RegionFiles) -> str:
    limit = values["speed_limit"]
    speeds = [round(0.72 * limit, 2), round(0.9 * limit, 2)]  # shipped: 12-15 of 16.67
    return "\n".join(
        [
            f'id = "{region_id}"',
            f'name = "Generated {family} region {region_id}"',
            f'pair = "{pair}"',
            "study = false",
            *files.manifest_fields,
            f"global_position = [{float(values['global_x'])!r}, {float(values['global_y'])!r}]",
            'net = "net.net.xml"',
            'routes = "routes.rou.xml"',
            f"speed_limit = {float(limit)!r}",
            f"horizon = {HORIZON}",
            f"decision_period = {DECISION_PERIOD!r}",
            "step_length = 0.1",
            "warmup = 60.0",
            f'netconvert = "{NETCONVERT}"',
            "",
            "[ego]",
            f"route = {json.dumps(list(files.ego_route))}",
            f"depart_pos = {list(DEPART_POS)}",
            f"depart_lanes = {list(files.depart_lanes)}",
            f"depart_speed = {speeds}",
            'vtype = "ego"',
            f"conflict_zone = {[float(z) for z in files.conflict_zone]}",
            "",
            *files.manifest_tables,
        ]
    )


def write_region(folder: Path, region_id: str, family: str, values: dict, pair: str) -> Region:
    """A region folder without local data: files, manifest, the net (reproducible)."""
    files = FAMILIES[family].writer(region_id, values)
    folder.mkdir()
    for name, text in files.files.items():
        (folder / name).write_text(text)
    (folder / MANIFEST).write_text(manifest_text(region_id, family, pair, files.values, files))
    (folder / SAMPLED).write_text(json.dumps(files.values, indent=1, sort_keys=True) + "\n")
    run_netconvert(folder, NETCONVERT, folder / MANIFEST)
    net = folder / "net.net.xml"
    net.write_bytes(_NET_DATE.sub(b"<!-- generated by ", net.read_bytes(), count=1))
    return load_region(folder)


def sampled_values(folder: str | Path) -> dict:
    """A generated region's values as built (its ``sampled.json``)."""
    return read_table(Path(folder) / SAMPLED, "the region's sampled values")


def collect_region(region: Region, cfg: GenerateConfig, progress: bool = False) -> None:
    container, _ = collect_sumo(
        region, runs=cfg.collect_runs, seconds=cfg.collect_seconds, seed=COLLECT_SEED,
        progress=progress,
    )  # fmt: skip
    save_container(container, region.local_data_file)


# -- the ranking ----------------------------------------------------------------------------
def rank_regions(regions: list[Region], episodes: int, progress: bool = False) -> list[dict]:
    """check-regions' scripted policies on every region (one env, paired seeds)."""
    return check_regions(regions, episodes, CHECK_SEED, progress=progress)


def ranking_summary(results: list[dict]) -> str:
    """Which rule wins where: a region's winner only where the paired difference lies
    outside its interval (check-regions' rule); the others have no clear winner."""
    wins: dict[str, list[str]] = {}
    for res in results:
        wins.setdefault(res["winner"] or "no clear winner", []).append(res["region"])
    parts = [f"{name} in {len(ids)} ({', '.join(ids)})" for name, ids in sorted(wins.items())]
    clear = {name for name in wins if name != "no clear winner"}
    verdict = "differs" if len(clear) > 1 else "does NOT clearly differ"
    return f"best scripted policy: {'; '.join(parts)}: it {verdict} between regions"


def write_ranking(folder: Path, results: list[dict], episodes: int) -> str:
    summary = ranking_summary(results)
    data = {"episodes": episodes, "seed": CHECK_SEED, "results": results, "summary": summary}
    (folder / RANKING[0]).write_text(json.dumps(data, indent=1, sort_keys=True) + "\n")
    text = f"{markdown_table(results)}\n\n{summary} (seeds {CHECK_SEED}..{episodes - 1})\n"
    (folder / RANKING[1]).write_text(text)
    return text


# -- --out: checked first, replaced last ------------------------------------------------------
def check_out(out: Path) -> None:
    """--out new, empty or an earlier make-regions output holding nothing else; named by
    its own name and no symbolic link, since it is replaced by renaming its parent's
    entry (a rename of '.' fails half-way, one of a link swaps the link, not the folder)."""
    if out.name in ("", ".", ".."):
        raise DLEError(f"--out {out}: name the folder itself ({out.resolve()}), not '.' or '..'")
    if out.is_symlink():
        raise DLEError(
            f"--out {out}: is a symbolic link; give the folder it points to, {out.resolve()}"
        )
    writable_dir(out)
    if not out.is_dir() or not any(out.iterdir()):
        return
    extra = next(unexpected_files(out, read_marker(out)), None)
    if extra is not None:
        raise DLEError(
            f"--out {out}: holds {extra!r}, which make-regions did not write (a rerun "
            f"replaces the folder); move it out, or give a new or empty folder"
        )


# what the generator writes in a region folder (an output whose marker lists none)
REGION_FILES = (
    "plain.nod.xml", "plain.edg.xml", "plain.con.xml", "net.net.xml", "routes.rou.xml",
    MANIFEST, SAMPLED, "local_data.npz",
)  # fmt: skip


def read_marker(out: Path) -> dict:
    """An output's generated.json ({} where missing or not one: nothing is known)."""
    try:
        marker = json.loads((out / MARKER).read_text())
    except (OSError, ValueError):
        return {}
    return marker if isinstance(marker, dict) else {}


def unexpected_files(out: Path, marker: dict):
    """Every path under ``out`` (relative, in order) that make-regions did not write: the
    whole tree is compared with the marker's ``written`` list (an older marker: the
    files a region folder gets), so a rerun never deletes a user's file."""
    top = marker.get("files")
    top = set(top) if isinstance(top, list) and all(isinstance(t, str) for t in top) else set()
    written = marker.get("written")
    if not isinstance(written, list):
        regions = [t for t in top if (out / t).is_dir()]
        written = [f"{r}/{name}" for r in regions for name in REGION_FILES]
    known = top | {w for w in written if isinstance(w, str)}
    for rel, is_folder in _tree(out):
        ours = rel in known or ("/" in rel and is_temp(Path(rel).name))  # a kill's leftover
        if not ours or (is_folder and "/" in rel):
            yield rel


def _tree(folder: Path):
    """(relative path, whether a real folder) of everything under ``folder``, in order,
    symlinks not followed (a link is an entry of its own)."""
    for root, dirs, files in os.walk(folder):
        dirs.sort()
        base = Path(root).relative_to(folder)
        real_dirs = [d for d in dirs if not (Path(root) / d).is_symlink()]
        entries = [(d, d in real_dirs) for d in dirs] + [(f, False) for f in files]
        for name, is_folder in sorted(entries):
            yield (base / name).as_posix(), is_folder
        dirs[:] = real_dirs


def written_files(folder: Path) -> list[str]:
    """The files under ``folder`` (relative), for the marker's ``written`` list."""
    return sorted(rel for rel, is_folder in _tree(folder) if not is_folder)


def _swap_in(tmp: Path, out: Path) -> None:
    """Renames the complete folder to --out, replacing an earlier output."""
    if out.exists():
        old = temp_path(out, "old")
        os.rename(out, old)
        os.rename(tmp, out)
        shutil.rmtree(old)
    else:
        os.rename(tmp, out)


def generate(cfg: GenerateConfig, out: Path, log=None, progress: bool = False) -> dict:
    """Writes cfg.count regions (and the ranking) to ``out``; returns timings and ranking.
    ``log`` gets a line per region (default: printed above the bars); ``progress`` shows
    a bar over the regions with the phase each is in, and the phases' own bars.
    The folder is filled as ``.OUT.dle-<hex>.tmp`` beside ``out``, flocked while it
    fills, so a rerun clears what a killed run left (and no live run's, nor a user's)."""
    out = Path(out)
    check_out(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    remove_stale_temps(out.parent, of=out.name)
    tmp = temp_path(out)
    tmp.mkdir()
    fd = os.open(tmp, os.O_RDONLY)
    try:
        with contextlib.suppress(OSError):  # a file system without flock: unmarked
            claim(fd)
        report = _fill(cfg, tmp, log, progress)
        _swap_in(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    finally:
        os.close(fd)
    return report


def _fill(cfg: GenerateConfig, tmp: Path, log, progress: bool) -> dict:
    log = log or tqdm.write
    regions: list[Region] = []
    taken: list[tuple[float, float]] = []
    timings: dict[str, dict] = {}
    bar = tqdm(total=cfg.count, desc="make-regions", unit="region", disable=not progress)
    with bar:
        for k, region_id in enumerate(cfg.ids):
            start = time.perf_counter()
            bar.set_postfix_str(f"{region_id}: files and net (netconvert)")
            values = sample_values(cfg, k, taken)
            taken.append((values["global_x"], values["global_y"]))
            region = write_region(tmp / region_id, region_id, cfg.family, values, pair_name(cfg))
            built = time.perf_counter()
            bar.set_postfix_str(f"{region_id}: local data ({cfg.collect_runs} SUMO runs)")
            collect_region(region, cfg, progress)
            done = time.perf_counter()
            timings[region_id] = {"files_net_s": built - start, "local_data_s": done - built}
            took = f"files and net {built - start:.1f} s, local data {done - built:.1f} s"
            log(f"{region_id}: {took}")
            regions.append(region)
            bar.update()
    results, ranking = [], ""
    files = [*cfg.ids, MARKER]
    if cfg.check_episodes > 0:
        start = time.perf_counter()
        log(f"ranking: the scripted policies, {cfg.check_episodes} episodes per region")
        results = rank_regions(regions, cfg.check_episodes, progress)
        ranking = write_ranking(tmp, results, cfg.check_episodes)
        files += RANKING
        log(f"ranking: {cfg.check_episodes} episodes per policy and region, "
            f"{time.perf_counter() - start:.0f} s")  # fmt: skip
    marker = {**settings(cfg), "files": sorted(files), "written": written_files(tmp)}
    (tmp / MARKER).write_text(json.dumps(marker, indent=1, sort_keys=True) + "\n")
    return {"timings": timings, "results": results, "ranking": ranking}


def settings(cfg: GenerateConfig) -> dict:
    """What made an output (its marker, less the file list): the same settings rewrite
    the same folders, so an output with them can be reused as it is."""
    return json.loads(json.dumps({
        "family": cfg.family,
        "count": cfg.count,
        "seed": cfg.seed,
        "ranges": asdict(cfg.ranges) if cfg.ranges else {},
        "collect": {"runs": cfg.collect_runs, "seconds": cfg.collect_seconds,
                    "seed": COLLECT_SEED},
        "check_episodes": cfg.check_episodes,
        "regions": list(cfg.ids),
        # a family with a latent field only: the others' markers stay as they were
        **({"latent_last": list(cfg.latent_last)} if FAMILIES[cfg.family].latent else {}),
    }))  # fmt: skip


# -- the command ----------------------------------------------------------------------------
def parse_range(text: str) -> tuple[str, tuple[float, float]]:
    """``NAME=LOW,HIGH``."""
    name, eq, rest = text.partition("=")
    parts = rest.split(",")
    try:
        if not eq or len(parts) != 2:
            raise ValueError
        return name.strip(), (float(parts[0]), float(parts[1]))
    except ValueError:
        raise DLEError(f"--range {text!r}: expected NAME=LOW,HIGH (two numbers)") from None


def parse_ranges(texts: list[str]) -> dict[str, tuple[float, float]]:
    """The ``--range`` options, each name once (a second would replace the first)."""
    overrides: dict[str, tuple[float, float]] = {}
    for text in texts:
        name, pair = parse_range(text)
        if name in overrides:
            low, high = overrides[name]
            raise DLEError(f"--range {name}: given twice ({name}={low:g},{high:g} and {text})")
        overrides[name] = pair
    return overrides


def parse_values(text: str, where: str) -> tuple[float, ...]:
    """``A,B,...``: numbers (checked further by ``latent_values``)."""
    try:
        return tuple(float(t) for t in text.split(","))
    except ValueError:
        raise DLEError(f"{where} {text!r}: expected numbers separated by commas") from None


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--family", required=True, choices=sorted(FAMILIES), help="region family")
    p.add_argument("--count", required=True, type=positive_int, help="regions to write")
    p.add_argument("--seed", type=nonneg_int, default=0, help="seed of the sampling (default 0)")
    p.add_argument("--out", required=True, type=Path, help="folder for the region folders")
    p.add_argument(
        "--range", action="append", default=[], metavar="NAME=LOW,HIGH",
        help="replace one sampling range (see dle_sumo/regions/ranges.py); repeatable",
    )  # fmt: skip
    p.add_argument(
        "--latent-last", default="", metavar="A,B",
        help="pin the family's latent field (a family with one: tjunction_hidden's "
        "pull_out_prob) on the last regions to these values, in order",
    )  # fmt: skip
    p.add_argument(
        "--check-episodes", type=nonneg_int, default=CHECK_EPISODES,
        help=f"scripted-policy episodes per policy and region for the ranking, 0 to skip "
        f"(default {CHECK_EPISODES})",
    )  # fmt: skip
    p.add_argument(
        "--collect-runs", type=positive_int, default=COLLECT_RUNS,
        help=f"local data: seeded runs per region (default {COLLECT_RUNS})",
    )  # fmt: skip
    p.add_argument(
        "--collect-seconds", type=cli_number(float, 0.0, 86_400.0, lo_open=True),
        default=COLLECT_SECONDS,
        help=f"local data: simulated s per run (default {COLLECT_SECONDS:g})",
    )  # fmt: skip


def main(args: argparse.Namespace) -> int:
    overrides = parse_ranges(args.range)
    ranges = FAMILIES[args.family].ranges().with_overrides(overrides)
    cfg = GenerateConfig(
        family=args.family, count=args.count, seed=args.seed, ranges=ranges,
        collect_runs=args.collect_runs, collect_seconds=args.collect_seconds,
        check_episodes=args.check_episodes,
        latent_last=parse_values(args.latent_last, "--latent-last") if args.latent_last else (),
    )  # fmt: skip
    start = time.perf_counter()
    report = generate(cfg, args.out, progress=True)
    if report["ranking"]:
        print()
        print(report["ranking"])
    took = time.perf_counter() - start
    print(
        f"wrote {cfg.count} {cfg.family} regions to {args.out} (pair {pair_name(cfg)}; "
        f"check them with: dle-sumo check-regions {args.out}/{pair_name(cfg)}_*) ({took:.0f} s)"
    )
    return 0
