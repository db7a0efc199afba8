"""Regions: a folder of plain SUMO inputs and a manifest (``manifest``), listed by
``dle-sumo regions`` (``cli``) and rebuilt by ``dle-sumo build-net`` (``build``)."""

from dle_sumo.regions.manifest import (
    MANIFEST,
    NETWORKS_DIR,
    EgoSpec,
    Region,
    check_unique_ids,
    distinct_regions,
    load_region,
    regions_of_pair,
    resolve_folder,
    shipped_pairs,
    shipped_region_folders,
    shipped_regions,
)

__all__ = [
    "MANIFEST",
    "NETWORKS_DIR",
    "EgoSpec",
    "Region",
    "check_unique_ids",
    "distinct_regions",
    "load_region",
    "regions_of_pair",
    "resolve_folder",
    "shipped_pairs",
    "shipped_region_folders",
    "shipped_regions",
]
