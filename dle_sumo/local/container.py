"""The regional data container: one ``local_data.npz`` per region, beside its net.

Format (docs/local_data.md): a zip of ``.npy`` arrays that ``numpy.load`` reads,
written with fixed member timestamps so the same settings and seeds give the same bytes.

- ``meta``: 0-d unicode array, JSON: format version, region id, net file name and
  sha256, n_nodes, settings and seeds (or FCD files and their sha256).
- ``node_keys`` (n,): ``"<lane id>:<k>"``, the k-th node of that lane.
- one float64 array (n,) per raw sum in ``aggregate.SUMS``; the statistics derive from them,
  so containers can be merged and the derivation changed without re-collecting.
- ``stats`` (n, N_STATS) float32: the statistics of ``schema.STAT_NAMES`` in their units.
- ``valid`` (n,) float32: 1 where the node has at least ``MIN_TIME`` of observation.

Loading checks the net checksum and node count and refuses a stale or foreign container.
"""

from __future__ import annotations

import io
import json
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from dle_sumo.errors import DLEError
from dle_sumo.files.atomic import write_atomic
from dle_sumo.files.paths import sealed
from dle_sumo.local.aggregate import GAP_CAP, SUMS
from dle_sumo.local.schema import N_STATS, STAT_NAMES, STATS
from dle_sumo.regions import Region
from dle_sumo.road.lane_graph import LaneGraph

FORMAT = "dle-sumo-local-data"
VERSION = 1
MIN_TIME = 1.0  # vehicle-seconds a node needs before its statistics count as valid
_ZIP_TIME = (1980, 1, 1, 0, 0, 0)


@dataclass
class Container:
    meta: dict
    node_keys: np.ndarray
    sums: dict[str, np.ndarray]
    stats: np.ndarray = field(default=None)  # type: ignore[arg-type]
    valid: np.ndarray = field(default=None)  # type: ignore[arg-type]

    def __post_init__(self) -> None:
        if self.stats is None or self.valid is None:
            self.stats, self.valid = derive_stats(self.sums)

    @property
    def n_nodes(self) -> int:
        return len(self.node_keys)

    def stat(self, name: str) -> np.ndarray:
        return self.stats[:, STAT_NAMES.index(name)]


def node_keys(graph: LaneGraph) -> np.ndarray:
    keys = [f"{lane}:{k}" for lane, n in zip(graph.lane_ids, graph.lane_count, strict=True)
            for k in range(int(n))]  # fmt: skip
    return np.array(keys)


def derive_stats(sums: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """The statistics (schema order, physical units) and validity from the raw sums."""
    t = sums["time"]
    n = len(t)
    valid = t >= MIN_TIME
    with np.errstate(divide="ignore", invalid="ignore"):
        per_t = np.where(t > 0, 1.0 / t, 0.0)
        per_100m = np.where(sums["distance"] > 0, 100.0 / sums["distance"], 0.0)
        mean = sums["speed_sum"] * per_t
        var = np.maximum(sums["speed_sq_sum"] * per_t - mean * mean, 0.0)
        gaps = sums["gap_count"]
        gap_mean = np.where(gaps > 0, sums["gap_sum"] / np.maximum(gaps, 1), GAP_CAP)
        share = np.where(sums["entries"] > 0, sums["non_yield"] / np.maximum(sums["entries"], 1), 0)
    values = {
        "samples": t,
        "speed_mean": mean,
        "speed_std": np.sqrt(var),
        "lat_speed_mean": sums["lat_sum"] * per_t,
        "lc_out_left_rate": sums["lc_out_left"] * per_100m,
        "lc_out_right_rate": sums["lc_out_right"] * per_100m,
        "lc_in_rate": sums["lc_in"] * per_100m,
        "accepted_gap_mean": gap_mean,
        "accepted_gap_min": sums["gap_min"],
        "non_yield_share": share,
        "headway_mean": np.where(t > 0, sums["headway_sum"] * per_t, GAP_CAP),
    }
    stats = np.zeros((n, N_STATS), dtype=np.float32)
    for j, name in enumerate(STAT_NAMES):
        stats[:, j] = np.where(valid, values[name], 0.0)
    return stats, valid.astype(np.float32)


def normalised(container: Container) -> tuple[np.ndarray, np.ndarray]:
    """(stats (n, N_STATS) float32 in [-1, 1], valid (n,) float32): the env's node channels."""
    out = container.stats.astype(np.float64).copy()
    out[:, 0] = np.log1p(np.maximum(out[:, 0], 0.0))
    scales = np.array([STATS[name][1] for name in STAT_NAMES])
    out = np.clip(out / scales, -1.0, 1.0) * container.valid[:, None]
    return out.astype(np.float32), container.valid.astype(np.float32)


def lane_totals(container: Container, lane_ids) -> dict[str, float]:
    """Raw sums over every node of the given lanes (for region-level comparisons)."""
    prefixes = tuple(f"{lane}:" for lane in lane_ids)
    mask = np.array([str(k).startswith(prefixes) for k in container.node_keys])
    return {name: float(values[mask].sum()) for name, values in container.sums.items()}


def lane_rate(container: Container, lane_ids, event: str) -> float:
    """Events of one kind on these lanes per vehicle per 100 m driven on them."""
    totals = lane_totals(container, lane_ids)
    return 100.0 * totals[event] / totals["distance"] if totals["distance"] > 0 else 0.0


def non_yield_share(container: Container) -> tuple[float, int]:
    """Region-wide share of minor-link entries made without stopping, and the entry count."""
    entries = float(container.sums["entries"].sum())
    share = float(container.sums["non_yield"].sum()) / entries if entries else 0.0
    return share, int(entries)


# -- storing ------------------------------------------------------------------------------
def save_container(container: Container, path: str | Path) -> Path:
    """Writes atomically (``files.atomic``): a temp file in the same folder, then renamed."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    arrays: dict[str, np.ndarray] = {
        "meta": np.array(json.dumps(container.meta, sort_keys=True)),
        "node_keys": np.asarray(container.node_keys).astype(str),
        "stats": container.stats.astype(np.float32),
        "valid": container.valid.astype(np.float32),
    }
    arrays.update({name: np.asarray(v, dtype=np.float64) for name, v in container.sums.items()})
    check_values(path, arrays, "not written")  # never store what loading would refuse

    def write(raw) -> None:
        with zipfile.ZipFile(raw, "w", zipfile.ZIP_DEFLATED) as zf:
            for name in sorted(arrays):
                buf = io.BytesIO()
                np.lib.format.write_array(buf, arrays[name], allow_pickle=False)
                info = zipfile.ZipInfo(f"{name}.npy", date_time=_ZIP_TIME)
                info.compress_type = zipfile.ZIP_DEFLATED
                info.external_attr = 0o644 << 16
                zf.writestr(info, buf.getvalue(), compresslevel=9)

    write_atomic(path, write)
    return path


def read_container(path: str | Path) -> Container:
    """Reads a container without checking it against a net (analysis, tests)."""
    path = Path(path)
    rebuild = "rebuild it with 'dle-sumo collect <region>'"
    if not path.is_file():
        raise DLEError(f"{path}: local-data container not found; {rebuild}")
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {name: data[name] for name in data.files}
    except Exception as exc:  # zipfile.BadZipFile, ValueError, EOFError, OSError ...
        raise DLEError(f"{path}: malformed or truncated container ({exc}); {rebuild}") from None
    missing = [n for n in ("meta", "node_keys", "stats", "valid", *SUMS) if n not in arrays]
    if missing:
        raise DLEError(f"{path}: container lacks {', '.join(missing)}; {rebuild}")
    try:
        meta = json.loads(str(arrays["meta"]))
    except json.JSONDecodeError as exc:
        raise DLEError(f"{path}: field 'meta' is not JSON ({exc}); {rebuild}") from None
    if not isinstance(meta, dict) or meta.get("format") != FORMAT:
        raise DLEError(f"{path}: field 'meta' is not a {FORMAT} header; {rebuild}")
    if meta.get("version") != VERSION:
        raise DLEError(
            f"{path}: container format version {meta.get('version')!r}, expected {VERSION}; "
            f"{rebuild}"
        )
    keys = arrays["node_keys"]
    if keys.ndim != 1 or keys.dtype.kind != "U":
        raise DLEError(
            f"{path}: array 'node_keys' must be 1-d strings, got {keys.dtype} of shape "
            f"{keys.shape}; {rebuild}"
        )
    n = len(keys)
    bad = [k for k in SUMS if arrays[k].shape != (n,)]
    if arrays["stats"].shape != (n, N_STATS):
        bad.append("stats")
    if arrays["valid"].shape != (n,):
        bad.append("valid")
    if bad:
        raise DLEError(f"{path}: arrays {', '.join(bad)} do not match {n} nodes; {rebuild}")
    check_values(path, arrays, rebuild)
    return Container(
        meta=meta,
        node_keys=arrays["node_keys"],
        sums={k: arrays[k] for k in SUMS},
        stats=arrays["stats"],
        valid=arrays["valid"],
    )


# what each raw sum can hold: (lowest value, whether it counts events); gaps and headways
# may dip below 0 where FCD positions are rounded past a lane's end
_SUM_RANGE: dict[str, tuple[float | None, bool]] = {
    "time": (0.0, False), "distance": (0.0, False), "speed_sum": (0.0, False),
    "speed_sq_sum": (0.0, False), "lat_sum": (None, False), "headway_sum": (None, False),
    "lc_out_left": (0.0, True), "lc_out_right": (0.0, True), "lc_in": (0.0, True),
    "gap_count": (0.0, True), "gap_sum": (None, False), "gap_min": (None, False),
    "entries": (0.0, True), "non_yield": (0.0, True),
}  # fmt: skip
_DTYPES = {**dict.fromkeys(SUMS, np.float64), "stats": np.float32, "valid": np.float32}


def check_values(path: Path, arrays: dict[str, np.ndarray], rebuild: str) -> None:
    """Refuses arrays of the wrong dtype, non-finite or out-of-range values, and statistics
    that do not follow from the stored sums: NaN here would reach the model unseen."""
    for name, dtype in _DTYPES.items():
        if arrays[name].dtype != dtype:
            raise DLEError(
                f"{path}: array '{name}' has dtype {arrays[name].dtype}, expected "
                f"{np.dtype(dtype)}; {rebuild}"
            )
        if not np.isfinite(arrays[name]).all():
            i = np.flatnonzero(~np.isfinite(arrays[name]).reshape(len(arrays[name]), -1).all(1))
            raise DLEError(
                f"{path}: array '{name}' holds non-finite values (node {int(i[0])}: "
                f"{arrays[name][i[0]].tolist()!r}); {rebuild}"
            )
    for name, (lo, count) in _SUM_RANGE.items():
        values = arrays[name]
        bad = np.zeros(len(values), dtype=bool) if lo is None else values < lo
        if count:
            bad |= values != np.round(values)
        if name == "gap_min":
            bad |= values > GAP_CAP
        if name == "non_yield":
            bad |= values > arrays["entries"]
        if bad.any():
            first = int(np.flatnonzero(bad)[0])
            rule = _rule(name, lo, count)
            raise DLEError(
                f"{path}: array '{name}' must hold {rule}, node {first} has "
                f"{float(values[first])!r}; {rebuild}"
            )
    stats, valid = derive_stats({k: arrays[k] for k in SUMS})
    for name, derived in (("valid", valid), ("stats", stats)):
        stored = arrays[name]
        close = np.isclose(stored, derived, rtol=1e-4, atol=1e-5)
        if not close.all():
            at = tuple(np.argwhere(~close)[0])
            which = f"'{STAT_NAMES[at[1]]}' of node {at[0]}" if len(at) > 1 else f"node {at[0]}"
            raise DLEError(
                f"{path}: array '{name}' is inconsistent with the stored sums ({which} is "
                f"{float(stored[at])!r}, the sums give {float(derived[at])!r}); {rebuild}"
            )


def _rule(name: str, lo: float | None, count: bool) -> str:
    if name == "gap_min":
        return f"values <= {GAP_CAP:g}"
    if name == "non_yield":
        return "whole counts >= 0, at most 'entries'"
    return "whole counts >= 0" if count else f"values >= {lo:g}"


def load_container(path: str | Path, region: Region, graph: LaneGraph) -> Container:
    """Reads a container and refuses one that was not built from this region's net, or
    one in the region's folder that a symlink leads out of (the folder is untrusted)."""
    if Path(path).absolute().parent == region.folder:
        sealed(Path(path), region.folder, "local-data container")
    container = read_container(path)
    meta = container.meta
    rebuild = f"rebuild it with 'dle-sumo collect {region.cli_name}'"
    if meta.get("net_sha256") != region.net_checksum():
        raise DLEError(
            f"{path}: stale container, built from a different {region.net_file.name} "
            f"(region '{meta.get('region')}', sha256 {str(meta.get('net_sha256'))[:12]}...); "
            f"{rebuild}"
        )
    if meta.get("region") != region.id:
        raise DLEError(
            f"{path}: container belongs to region '{meta.get('region')}', not '{region.id}' "
            f"(a copied folder keeps its old data); {rebuild}"
        )
    routes = meta.get("routes_sha256")  # only containers collected from SUMO runs know them
    if routes is not None and routes != region.route_checksum():
        raise DLEError(
            f"{path}: stale container, built from a different {region.route_file.name}; {rebuild}"
        )
    if container.n_nodes != graph.n_nodes or meta.get("n_nodes") != graph.n_nodes:
        raise DLEError(
            f"{path}: container has {container.n_nodes} lane nodes, the net has "
            f"{graph.n_nodes}; {rebuild}"
        )
    if not np.array_equal(container.node_keys, node_keys(graph)):
        raise DLEError(f"{path}: container's lane nodes differ from the net's; {rebuild}")
    return container
