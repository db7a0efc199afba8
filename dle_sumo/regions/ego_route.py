"""The manifest's ego route checked against the region's net: the checks that need both.

``load_region`` checks the manifest alone and ``routes.check_route_file`` the route file;
what only the net can tell (the route's edges exist and connect, the depart lanes exist,
the depart window and conflict zone fit the route) is checked here, once, where the env
loads the region.
"""

from __future__ import annotations

from dle_sumo.errors import DLEError
from dle_sumo.regions.manifest import MANIFEST, Region


def ego_route_on_net(region: Region, net) -> tuple[dict[str, tuple[int, ...]], float]:
    """Per route edge, the lanes that lead on along the route (all lanes of the last), and
    the route's length; a route the net does not carry is a one-line DLEError."""
    manifest, route = region.folder / MANIFEST, region.ego.route
    allowed: dict[str, tuple[int, ...]] = {}
    length = 0.0
    for edge_id in route:
        if not net.hasEdge(edge_id):
            raise DLEError(f"{manifest}: ego route edge '{edge_id}' is not in {region.net_file}")
    for i, edge_id in enumerate(route):
        edge = net.getEdge(edge_id)
        length += edge.getLength()
        if i + 1 == len(route):
            allowed[edge_id] = tuple(lane.getIndex() for lane in edge.getLanes())
            continue
        nxt = net.getEdge(route[i + 1])
        lanes = tuple(
            lane.getIndex()
            for lane in edge.getLanes()
            if any(c.getTo() == nxt for c in lane.getOutgoing())
        )
        if not lanes:
            raise DLEError(
                f"{manifest}: ego route is not connected: no lane of '{edge_id}' "
                f"leads to '{route[i + 1]}'"
            )
        allowed[edge_id] = lanes
    _check_fits(region, net, length)
    return allowed, length


def _check_fits(region: Region, net, length: float) -> None:
    """The depart lanes exist; the depart window and the conflict zone lie on the route."""
    manifest, first = region.folder / MANIFEST, region.ego.route[0]
    for lane in region.ego.depart_lanes:
        if lane >= net.getEdge(first).getLaneNumber():
            raise DLEError(f"{manifest}: ego depart lane {lane} does not exist on {first}")
    for key, (lo, hi), limit, where in (
        ("depart_pos", region.ego.depart_pos, net.getEdge(first).getLength(),
         f"the length of edge '{first}'"),
        ("conflict_zone", region.ego.conflict_zone, length, "the ego route's length"),
    ):  # fmt: skip
        if hi > limit:  # load_region checked finite, >= 0 and ordered
            raise DLEError(
                f"{manifest}: field 'ego.{key}' = {[lo, hi]} must lie in [0, {limit:.2f}] ({where})"
            )
