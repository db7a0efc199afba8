"""The ego's route when a region gives only its origin and destination edges."""

from __future__ import annotations

from dataclasses import replace

from dle_sumo.errors import DLEError
from dle_sumo.regions import Region


def routed(region: Region, net) -> Region:
    """The region with ``ego.route`` filled in: the shortest path by length (sumolib) from
    ``ego.origin`` to ``ego.destination`` for a passenger car, on the region's net."""
    ego = region.ego
    manifest = region.folder / "region.toml"
    for key, edge_id in (("origin", ego.origin), ("destination", ego.destination)):
        if not net.hasEdge(edge_id):
            raise DLEError(f"{manifest}: field 'ego.{key}' = {edge_id!r} is not an edge of "
                           f"{region.net_file.name}")  # fmt: skip
    path, _cost = net.getShortestPath(
        net.getEdge(ego.origin), net.getEdge(ego.destination), vClass="passenger"
    )
    if not path:
        raise DLEError(
            f"{manifest}: no route for a passenger car from ego.origin '{ego.origin}' to "
            f"ego.destination '{ego.destination}' in {region.net_file.name}"
        )
    return replace(region, ego=replace(ego, route=tuple(edge.getID() for edge in path)))
