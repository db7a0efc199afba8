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
            f"'dle-sumo collect {region.id}'"
        )
    container = load_container(region.local_data_file, region, graph)
    return normalised(container)
