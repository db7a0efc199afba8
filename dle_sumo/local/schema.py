"""The statistics a regional data container holds per lane node, and how they are scaled.

The env copies these channels, divided by their scale and clipped to [-1, 1] (counts and
rates are non-negative), onto each observed lane node. ``STAT_NAMES`` fixes the order of
the channels; its length fixes the observation shape.
"""

from __future__ import annotations

# name -> (unit, scale used to normalise into the observation)
STATS: dict[str, tuple[str, float]] = {
    "samples": ("vehicle-seconds observed on the node, log1p-scaled", 10.0),
    "speed_mean": ("m/s", 20.0),
    "speed_std": ("m/s", 10.0),
    "lat_speed_mean": ("m/s, signed, + is left", 2.0),
    "lc_out_left_rate": ("lane changes out to the left per vehicle passing", 1.0),
    "lc_out_right_rate": ("lane changes out to the right per vehicle passing", 1.0),
    "lc_in_rate": ("lane changes into the node's lane per vehicle passing", 1.0),
    "accepted_gap_mean": ("s, time gap to the new follower at a lane change or entry", 10.0),
    "accepted_gap_min": ("s, smallest such gap", 10.0),
    "non_yield_share": ("share of entering vehicles that did not stop before entering", 1.0),
    "headway_mean": ("s, time headway to the leader", 10.0),
}
STAT_NAMES: tuple[str, ...] = tuple(STATS)
N_STATS = len(STAT_NAMES)
