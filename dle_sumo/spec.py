"""The observation layout shared by the env (which fills it) and the models (which read it).

All arrays have fixed shapes; absent vehicles, nodes and links are zero and masked.

- ``vehicles`` (N_VEHICLES, VEHICLE_FEATURES): row 0 is the ego, then the nearest
  vehicles by distance; the columns, their scales and which are relative to the ego:
  ``VEHICLE_COLUMNS``. Features in the lane coordinate system (LCS) of the ego's
  reference lane node n^r_0. The ego row: s / S_SCALE, l / L_SCALE (its offset from
  n^r_0), v_long / V_SCALE, v_lat / VLAT_SCALE, heading relative to its lane / pi, 1.
  The other rows are relative to the ego row, as highway-env's Kinematics observation
  (the paper's) gives them: (s - s_ego) / S_SCALE, (l - l_ego) / L_SCALE,
  (v_long - v_ego) / DV_SCALE, v_lat / VLAT_SCALE, (heading - heading_ego) / pi, 0. So a
  gap and its closing speed are read off one row, whatever the row's place in the
  distance order, and a car crossing the ego's path shows by its heading.
- ``vehicle_mask`` (N_VEHICLES,): 1 where a vehicle is present.
- ``nodes`` (N_NODES, NODE_FEATURES): lane nodes nearest the ego. Channels
  0..NODE_GEOMETRY-1 are relative to n^r_0: ds, dl (LCS), dx, dy (in n^r_0's frame),
  sin and cos of the heading difference, speed limit, lane width; then N_STATS local
  statistics (zero without local data); the last channel is 1 where the node carries
  local statistics.
- ``node_mask`` (N_NODES,).
- ``edges`` (N_EDGES, 2) int64: predecessor -> successor links between window nodes;
  ``edge_mask`` (N_EDGES,).
- ``vehicle_nodes`` (N_VEHICLES, LINKS_PER_VEHICLE) int64: window indices of the lane
  nodes each vehicle is on or heading to; ``vehicle_node_mask`` the same shape.
- ``local_mask`` (1,): 1 when local data is given in this episode.

The ``*_mask`` keys (boxes over [0, 1]) hold only 0 and 1; integer boxes are window
indices.
The replay buffer derives its compact storage from these facts (``storage_dtype``).
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple, NotRequired, TypedDict, cast

import numpy as np
from gymnasium import spaces

from dle_sumo.local.schema import N_STATS

N_VEHICLES = 8  # the ego and its 7 nearest vehicles
N_NODES = 64
NODE_GEOMETRY = 8
NODE_FEATURES = NODE_GEOMETRY + N_STATS + 1
N_EDGES = 128
LINKS_PER_VEHICLE = 2

S_SCALE = 50.0  # m
L_SCALE = 10.0  # m
V_SCALE = 20.0  # m/s, the ego's own speed
DV_SCALE = 5.0  # m/s, other vehicles' speed relative to the ego's
VLAT_SCALE = 2.0  # m/s
POS_SCALE = 100.0  # m, node dx/dy and ds/dl
LIMIT_SCALE = 30.0  # m/s
WIDTH_SCALE = 5.0  # m
BOUND = 5.0  # every float feature is clipped to [-BOUND, BOUND]


class VehicleColumn(NamedTuple):
    """One column of a ``vehicles`` row."""

    name: str
    scale: float  # the value is divided by this (the other vehicles' rows)
    relative: bool  # the other rows hold their difference to the ego's value
    ego_scale: float | None = None  # the ego row's scale where it differs
    # an angle, wrapped to [-pi, pi); a relative one is taken against the ego's own
    # heading, which the ego row does not hold (it holds its heading against its lane)
    angle: bool = False


class VehicleLayout(NamedTuple):
    """What the builder and the models read off a column table (``vehicle_layout``)."""

    position: dict[str, int]  # column name -> its place in a row
    scales: np.ndarray  # (features,) float32, the other rows'
    ego_scales: np.ndarray  # (features,) float32, the ego row's
    relative: np.ndarray  # (features,) bool
    angles: np.ndarray  # positions of the angle columns
    against_ego_row: np.ndarray  # positions of the relative columns less the ego row's


def vehicle_layout(columns: tuple[VehicleColumn, ...]) -> VehicleLayout:
    relative = np.array([c.relative for c in columns], dtype=bool)
    angle = np.array([c.angle for c in columns], dtype=bool)
    return VehicleLayout(
        position={c.name: i for i, c in enumerate(columns)},
        scales=np.array([c.scale for c in columns], dtype=np.float32),
        ego_scales=np.array([c.ego_scale or c.scale for c in columns], dtype=np.float32),
        relative=relative,
        angles=np.flatnonzero(angle),
        against_ego_row=np.flatnonzero(relative & ~angle),
    )


# the columns of a ``vehicles`` row, in order: the indices, the count, the scales and the
# relative mask below all derive from this table (a new column: docs/extending.md)
VEHICLE_COLUMNS = (
    VehicleColumn("s", S_SCALE, relative=True),  # along the LCS of n^r_0
    VehicleColumn("l", L_SCALE, relative=True),  # across it
    VehicleColumn("speed", DV_SCALE, relative=True, ego_scale=V_SCALE),  # longitudinal
    VehicleColumn("lateral_speed", VLAT_SCALE, relative=False),
    VehicleColumn("heading", math.pi, relative=True, angle=True),  # the ego's: to its lane
    VehicleColumn("is_ego", 1.0, relative=False),  # 1 on the ego row
)
VEHICLE = vehicle_layout(VEHICLE_COLUMNS)
VEHICLE_FEATURES = len(VEHICLE_COLUMNS)
V_S, V_L, V_SPEED, V_LAT_SPEED, V_HEADING, V_IS_EGO = (
    VEHICLE.position[name] for name in ("s", "l", "speed", "lateral_speed", "heading", "is_ego")
)
VEHICLE_SCALES, VEHICLE_RELATIVE = VEHICLE.scales, VEHICLE.relative

# Changes whenever the meaning or shape of an observation changes: saved models record it
# and are refused under another layout.
LAYOUT_VERSION = 2  # 2: ego-relative vehicle rows (1: all rows relative to n^r_0)

ACTIONS = ("lane_left", "idle", "lane_right", "faster", "slower")
LANE_LEFT, IDLE, LANE_RIGHT, FASTER, SLOWER = range(5)


class Observation(TypedDict):
    """One observation (or a batch of them, each array with a leading batch axis): the
    keys and shapes of ``observation_space()``."""

    vehicles: np.ndarray  # (N_VEHICLES, VEHICLE_FEATURES) float32, VEHICLE_COLUMNS
    vehicle_mask: np.ndarray  # (N_VEHICLES,)
    nodes: np.ndarray  # (N_NODES, NODE_FEATURES) float32
    node_mask: np.ndarray  # (N_NODES,)
    edges: np.ndarray  # (N_EDGES, 2) int64, window indices
    edge_mask: np.ndarray  # (N_EDGES,)
    vehicle_nodes: np.ndarray  # (N_VEHICLES, LINKS_PER_VEHICLE) int64, window indices
    vehicle_node_mask: np.ndarray  # (N_VEHICLES, LINKS_PER_VEHICLE)
    local_mask: np.ndarray  # (1,)


def copy_observation(obs: Observation) -> Observation:
    """An observation with arrays of its own (the env reuses its last one's otherwise)."""
    arrays = cast(dict[str, np.ndarray], obs)
    return cast(Observation, {key: value.copy() for key, value in arrays.items()})


class StepInfo(TypedDict):
    """The env's ``info`` after reset and each step (reset: terms 0, no crash)."""

    region: str  # the episode's region id
    global_position: tuple[float, float]  # the region's g (manifest), GM's routing key
    rewards: dict[str, float]  # the reward's unweighted terms, by weight-field name
    crashed: bool
    passed: bool  # the ego reached the end of its route
    stalled: bool  # it stood on a free road too long (EnvConfig.stall): terminated
    lane_changed: bool
    speed: float  # m/s
    target_speed: float  # m/s, the chosen speed level
    ego_lane: int  # lane index on its edge, -1 inside a junction
    ego_lane_id: str
    ego_route_pos: float  # m along the ego's route
    ego_position: tuple[float, float]  # SUMO x, y
    ego_heading: float  # rad
    local_data: bool  # local data given this episode
    step: int  # decisions taken this episode
    # (len(ACTIONS),) bool: the actions that change anything now (highway-env's
    # get_available_actions): a lane change to a lane that leads on along the route,
    # faster below the top speed level, slower above the lowest; idle always
    action_mask: np.ndarray
    # behaviour kind (regions/behaviours.BEHAVIOURS) -> the probability the region's
    # manifest declares, 0 where none: its true parameter (Region.latent), for an oracle
    latent: dict[str, float]
    # present only on the step they happen (each key one type for the env's whole life)
    crash: NotRequired[dict[str, Any]]  # env.crashes.Crash.to_dict(), on the crashing step
    ego_lost: NotRequired[str]  # "teleported" / "removed", when SUMO took the ego away


def observation_space() -> spaces.Dict:
    def box(shape, low=-BOUND, high=BOUND):
        return spaces.Box(low, high, shape=shape, dtype=np.float32)

    def index(shape, high):
        return spaces.Box(0, high, shape=shape, dtype=np.int64)

    def mask(shape):
        return spaces.Box(0.0, 1.0, shape=shape, dtype=np.float32)

    return spaces.Dict(
        {
            "vehicles": box((N_VEHICLES, VEHICLE_FEATURES)),
            "vehicle_mask": mask((N_VEHICLES,)),
            "nodes": box((N_NODES, NODE_FEATURES)),
            "node_mask": mask((N_NODES,)),
            "edges": index((N_EDGES, 2), N_NODES - 1),
            "edge_mask": mask((N_EDGES,)),
            "vehicle_nodes": index((N_VEHICLES, LINKS_PER_VEHICLE), N_NODES - 1),
            "vehicle_node_mask": mask((N_VEHICLES, LINKS_PER_VEHICLE)),
            "local_mask": mask((1,)),
        }
    )


# keys whose float features the replay buffer may keep in float16: the lane-node block is
# most of an observation, and its ~1e-3 relative rounding is below the data's resolution
HALF_PRECISION = ("nodes",)


def storage_dtype(key: str, box: spaces.Box) -> np.dtype:
    """The most compact dtype that holds every value ``box`` allows for ``key``."""
    if np.issubdtype(box.dtype, np.integer):
        low, high = int(box.low.min()), int(box.high.max())
        return np.result_type(np.min_scalar_type(low), np.min_scalar_type(high))
    if key.endswith("_mask") and np.all(box.low == 0.0) and np.all(box.high == 1.0):
        return np.dtype(np.uint8)  # a mask holds 0 or 1
    return np.dtype(np.float16 if key in HALF_PRECISION else box.dtype)


INDEX_KEYS = tuple(
    key for key, box in observation_space().spaces.items() if np.issubdtype(box.dtype, np.integer)
)


def layout() -> dict:
    """What a saved model's inputs and outputs were: recorded with it, compared on load."""
    return {
        "version": LAYOUT_VERSION,
        "actions": list(ACTIONS),
        "shapes": {
            key: [int(n) for n in box.shape or ()]
            for key, box in observation_space().spaces.items()
        },
    }


def layout_differences(saved: dict | None) -> str:
    """'' when a saved layout is this code's; else what differs, for a one-line error."""
    current = layout()
    if not saved:
        return "it records no observation layout (saved by an older dle-sumo)"
    if not isinstance(saved, dict):
        return f"its observation layout is not a table ({type(saved).__name__})"
    if saved == current:
        return ""
    diff = [
        f"{k} {saved.get(k)!r} (now {current[k]!r})" for k in current if saved.get(k) != current[k]
    ]
    return "its observation layout differs: " + "; ".join(diff)
