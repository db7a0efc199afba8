"""The lane-node channels the env takes from a region's local-data container."""

from __future__ import annotations

import numpy as np

from dle_sumo.errors import DLEError
from dle_sumo.regions import Region
from dle_sumo.road.lane_graph import LaneGraph


def load_node_features(region: Region, graph: LaneGraph) -> tuple[np.ndarray, np.ndarray]:
    """(stats (n, N_STATS) normalised to [-1, 1], valid (n,)) for every lane node."""
    from dle_sumo.local.container import load_container, normalised

    if not region.local_data_file.is_file():
        raise DLEError(
            f"{region.local_data_file}: no local-data container; build it with "
            f"'dle-sumo collect {region.cli_name}'"
        )
    container = load_container(region.local_data_file, region, graph)
    return normalised(container)


def transfer_node_features(
    source: LaneGraph, features: tuple[np.ndarray, np.ndarray], target: LaneGraph
) -> tuple[np.ndarray, np.ndarray]:
    """Another region's local data laid onto this region's lane nodes: each target node
    takes the statistics of the source node on the lane of the same id at the same
    fraction of the lane's length; nodes on lanes the source has not are invalid.

    Regions of one family share their edge ids (``make-regions``), so this is how the
    scaling study gives DLE "the wrong region's data": the same road, other drivers.
    """
    stats, valid = features
    out = np.zeros((target.n_nodes, stats.shape[1]), dtype=stats.dtype)
    out_valid = np.zeros(target.n_nodes, dtype=valid.dtype)
    for i, lane_id in enumerate(target.lane_ids):
        j = source.lanes_by_id.get(lane_id)
        if j is None:
            continue
        first, n = int(target.lane_first[i]), int(target.lane_count[i])
        fraction = target.offset[first : first + n] / max(float(target.lane_length[i]), 1e-9)
        k = np.rint(fraction * source.lane_length[j] / source.lane_spacing[j]).astype(np.int64)
        k = np.clip(k, 0, int(source.lane_count[j]) - 1) + int(source.lane_first[j])
        out[first : first + n] = stats[k]
        out_valid[first : first + n] = valid[k]
    return out, out_valid
