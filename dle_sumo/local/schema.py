"""The statistics a regional data container holds per lane node, and how they are scaled.

The env copies these channels, divided by their scale and clipped to [-1, 1], onto each
observed lane node (``samples`` is log1p-compressed first). ``STAT_NAMES`` fixes the
order of the channels; its length fixes the observation shape. How each is measured is
in dle_sumo/local/aggregate.py and docs/local_data.md.
"""

from __future__ import annotations

# name -> (unit and meaning, scale used to normalise into the observation)
STATS: dict[str, tuple[str, float]] = {
    "samples": ("vehicle-seconds observed on the node (normalised as log1p(x) / scale)", 10.0),
    "speed_mean": ("m/s, time-weighted mean speed", 20.0),
    "speed_std": ("m/s, time-weighted standard deviation of speed", 10.0),
    "lat_speed_mean": ("m/s, signed mean lateral speed, + is left", 2.0),
    "lc_out_left_rate": ("lane changes out to the left per vehicle per 100 m driven", 1.0),
    "lc_out_right_rate": ("lane changes out to the right per vehicle per 100 m driven", 1.0),
    "lc_in_rate": ("lane changes into the node's lane per vehicle per 100 m driven", 1.0),
    "accepted_gap_mean": ("s, mean gap accepted at a lane change or junction entry", 10.0),
    "accepted_gap_min": ("s, smallest such gap (10 = the cap, also where none)", 10.0),
    "non_yield_share": ("share of minor-link entries made without stopping (0..1)", 1.0),
    "headway_mean": ("s, time-weighted mean time headway to the leader, capped at 10", 10.0),
}
STAT_NAMES: tuple[str, ...] = tuple(STATS)
N_STATS = len(STAT_NAMES)
