"""GM: a mixture of experts, one Q-network per training region, routed by position.

The expert is the one whose region's global position is nearest the vehicle's
(``info["global_position"]``): a hard, location-gated choice, so each expert only ever
sees, and learns from, its own region.
"""

from __future__ import annotations

import math

from torch import nn

from dle_sumo.errors import DLEError
from dle_sumo.models.encoders import NetSize
from dle_sumo.models.qnet import QNetwork


class MixtureOfExperts(nn.Module):
    def __init__(self, size: NetSize, regions: list[str]):
        super().__init__()
        self.regions = list(regions)
        self.experts = nn.ModuleList(QNetwork(size, use_local=False) for _ in regions)
        self.positions: dict[str, tuple[float, float]] = {}

    def set_position(self, region: str, position) -> None:
        """Anchors a region's expert at the first global position seen there."""
        if region in self.regions and region not in self.positions:
            anchor = (float(position[0]), float(position[1]))
            for other, at in self.positions.items():
                if at == anchor:
                    raise DLEError(
                        f"GM routes by global position, and regions {other!r} and {region!r} "
                        f"share global_position {list(anchor)}: one expert would drive both "
                        f"(give them distinct positions in their region.toml)"
                    )
            self.positions[region] = anchor

    def route(self, position) -> int:
        """Index of the expert nearest ``position``; expert 0 until any anchor is known."""
        if not self.positions:
            return 0
        x, y = float(position[0]), float(position[1])
        region = min(self.positions, key=lambda r: math.dist((x, y), self.positions[r]))
        return self.regions.index(region)
