"""The Gymnasium environment: an ego vehicle driven by meta-actions through a SUMO region.

Surrounding traffic is SUMO's (IDM, LC2013, junction models from the region's route
file); the ego obeys only its acceleration limits, so it can collide. One env may hold
several regions (one libsumo simulation per process): a region is sampled per episode
unless ``reset(options={"region": ...})`` names one. A second env in the same process is
refused until the first is closed; several envs run in subprocesses
(``gymnasium.vector.AsyncVectorEnv``).

An episode ends (``terminated``) on the ego's collision or arrival, or when it stood on a
free road too long (``EnvConfig.stall``, off by default), is ``truncated`` at the
region's horizon, and is truncated too when SUMO takes the ego away: teleported (stuck for
``--time-to-teleport`` s, or its route position jumped further than its speed allows) or
removed; ``info["ego_lost"]`` then says which ("teleported" / "removed"), and the
observation is the last one before. Truncated, not terminated: the loss is SUMO's
doing, not a state of the task, so learners bootstrap from it. ``step`` after the end
raises a DLEError until ``reset``.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass, field
from operator import itemgetter
from pathlib import Path

import gymnasium as gym
import numpy as np
import sumolib

from dle_sumo import spec
from dle_sumo.env import crashes, reward
from dle_sumo.env.config import EnvConfig
from dle_sumo.env.observation import ObservationBuilder, VehicleState
from dle_sumo.env.scene import Scene, SceneVehicle
from dle_sumo.env.stall import StallWatch
from dle_sumo.errors import DLEError
from dle_sumo.regions import Region, load_region, shipped_region_folders
from dle_sumo.regions.ego_route import ego_route_on_net
from dle_sumo.regions.routes import check_routes_on_net
from dle_sumo.road.lane_graph import LaneGraph, build_lane_graph
from dle_sumo.road.route_line import RouteLine
from dle_sumo.sim.routing import routed
from dle_sumo.sim.session import EGO, SumoSession, check_free, heading_from_sumo_angle

LEFT_BLINKER, RIGHT_BLINKER = 2, 1  # SUMO signal bits
STOP_SIGNALS = frozenset("ryu")  # SUMO link states whose light says stop: red, yellow, red-yellow
LEADER_RANGE = 100.0  # m: the ego's leader is tracked this far ahead (crash taxonomy)
SCENE_RADIUS = 160.0  # m: a scene holds the vehicles this close to the ego (render, traces)


@dataclass
class _RegionData:
    region: Region
    graph: LaneGraph
    allowed_lanes: dict[str, tuple[int, ...]]  # route edge -> lanes that lead on along the route
    route_length: float
    route_line: RouteLine
    local: tuple[np.ndarray, np.ndarray] | None = None


@dataclass
class _Episode:
    """One episode's state, made whole by ``reset``: nothing in it outlives the episode."""

    data: _RegionData
    local: tuple[np.ndarray, np.ndarray] | None  # the local data given (None: withheld)
    builder: ObservationBuilder
    levels: np.ndarray  # the target speeds, 0 .. the speed limit
    level: int  # the chosen one's index
    depart: float  # m: the route position at which the ego's odometer read 0
    ego: VehicleState  # as last observed
    obs: spec.Observation  # the last observation
    route_pos: float  # m along the ego's route, as last observed (a jump is a teleport)
    stall: StallWatch
    steps: int = 0
    origins: dict[str, str] = field(default_factory=dict)  # vehicle id -> crashes.origin
    leader: str = ""  # the ego's current leader (crash taxonomy), for how many decisions,
    leader_decisions: int = 0
    leader_by_ego: bool = False  # and whether the ego's own lane change made it the leader
    action: str | None = None  # the last decision and crash record, for the scene
    crash: dict | None = None


def nearest_others(
    vehicle, ego_xy: tuple[float, float], n: int = spec.N_VEHICLES - 1
) -> list[tuple[str, tuple[float, float]]]:
    """The ``n`` vehicles nearest the ego (id, position), nearest first by squared
    distance, ties in SUMO's id order (nsmallest is stable); plain Python: for a few
    dozen vehicles numpy's per-call cost dominates."""
    ex, ey = ego_xy
    position = vehicle.getPosition
    candidates = []
    for vid in vehicle.getIDList():
        if vid != EGO:
            x, y = xy = position(vid)
            candidates.append(((x - ex) * (x - ex) + (y - ey) * (y - ey), vid, xy))
    return [(vid, xy) for _, vid, xy in heapq.nsmallest(n, candidates, key=itemgetter(0))]


class DLESumoEnv(gym.Env):
    """An ego vehicle through one of the given SUMO regions per episode (``ENV_ID``).

    :param region: a shipped region's name, a region folder, or a list of them (one is
        drawn per episode); None: the first shipped region.
    :param local_data: whether episodes get the region's local data by default.
    :param render_mode: None or ``"rgb_array"`` (``env/render.py``'s top view).
    :param config: reward, SUMO and observation settings (``EnvConfig``); a run records
        them and evaluation rebuilds the env from them.

    Observations follow ``spec.observation_space()`` (the layout in ``dle_sumo/spec.py``),
    actions ``spec.ACTIONS``; ``info`` is a ``spec.StepInfo``.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(
        self,
        region: str | Path | list[str | Path] | None = None,
        local_data: bool = False,
        render_mode: str | None = None,
        config: EnvConfig | None = None,
    ):
        check_free()  # before the regions' loading: a second env is refused at once
        if config is not None and not isinstance(config, EnvConfig):  # a dict, a string
            raise DLEError(
                f"config must be an EnvConfig (EnvConfig.from_dict reads a saved one), got "
                f"{type(config).__name__}"
            )
        self.config = config or EnvConfig()
        if region is None:  # the first shipped region, so that a bare make() works
            shipped = shipped_region_folders()
            if not shipped:
                raise DLEError("no region given and no shipped regions found")
            region = shipped[0]
        names = region if isinstance(region, list | tuple) else [region]
        if not names:
            raise DLEError("no region given")
        self._folders: dict[str, Path] = {}  # region id -> its folder: one id, one folder
        self._regions = [self._load(name) for name in names]
        self._by_id = {d.region.id: d for d in self._regions}
        self.local_data = bool(local_data)
        if render_mode not in (None, "rgb_array"):
            raise DLEError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.render_mode = render_mode
        self.observation_space = spec.observation_space()
        self.action_space = gym.spaces.Discrete(len(spec.ACTIONS))
        self._session = SumoSession(self.config.sim)
        self._episode: _Episode | None = None  # made by reset
        self._ended = True  # no episode running: step() is refused until reset()
        self._builders: dict[str, ObservationBuilder] = {}
        self._transferred: dict[tuple[str, str], tuple[np.ndarray, np.ndarray]] = {}

    # -- set-up ----------------------------------------------------------------------
    def _load(self, name) -> _RegionData:
        region = load_region(name)
        self.config.check_region(region)  # a warm-up that finishes, before SUMO starts
        first = self._folders.setdefault(region.id, region.folder)
        if first != region.folder:  # one id, two folders: the later would shadow the first
            raise DLEError(f"region id '{region.id}' is used by both {first} and {region.folder}")
        graph = build_lane_graph(region.net_file)
        net = sumolib.net.readNet(str(region.net_file))
        check_routes_on_net(region.route_file, net)  # as `dle-sumo regions` does
        if not region.ego.route:  # given by origin and destination: routed on this net
            region = routed(region, net)
        allowed, length = ego_route_on_net(region, net)
        route = region.ego.route
        return _RegionData(region, graph, allowed, length, RouteLine.from_net(net, route))

    def load_local_data(self) -> None:
        """Loads every region's local-data container now, not on the first episode that
        uses it: a missing or stale one then fails before a training run starts."""
        for data in self._regions:
            self._local(data)

    def _local(self, data: _RegionData) -> tuple[np.ndarray, np.ndarray]:
        if data.local is None:
            from dle_sumo.local.features import load_node_features

            data.local = load_node_features(data.region, data.graph)
        return data.local

    def _local_from(self, source: _RegionData, target: _RegionData):
        """Another region's local data on this region's lane nodes (a control: does the
        policy use what the data says?)."""
        from dle_sumo.local.features import transfer_node_features

        key = (source.region.id, target.region.id)
        if key not in self._transferred:
            self._transferred[key] = transfer_node_features(
                source.graph, self._local(source), target.graph
            )
        return self._transferred[key]

    def _data_of(self, name) -> _RegionData:
        key = str(name)
        data = self._by_id.get(key)
        if data is None:  # a folder: the one this env loaded under its id, or refused
            named = load_region(key)
            data = self._by_id.get(named.id)
            if data is not None and data.region.folder != named.folder:
                raise DLEError(
                    f"region '{key}' has id '{named.id}', which this env loaded from "
                    f"another folder ({data.region.folder})"
                )
        if data is None:
            raise DLEError(f"region '{key}' is not one of this env's {list(self._by_id)}")
        return data

    @property
    def regions(self) -> list[Region]:
        return [d.region for d in self._regions]

    # -- gymnasium API ---------------------------------------------------------------
    def reset(  # type: ignore[override]  # a TypedDict is no dict[str, Any] to mypy
        self, *, seed: int | None = None, options: dict | None = None
    ) -> tuple[spec.Observation, spec.StepInfo]:
        """Starts an episode from a warmed-up traffic state of a region.

        :param seed: seeds the episode (its region draw, warm state and SUMO's own seed):
            the same seed gives the same episode.
        :param options: ``{"region": name or folder}`` picks the region (else one is drawn);
            ``{"local_data": bool}`` gives or withholds local data this episode (else the
            env's ``local_data``); ``{"local_data_from": region}`` gives another of the
            env's regions' data, laid onto this region's lane nodes by lane id.
        :return: the first observation and its ``StepInfo``.
        """
        super().reset(seed=seed)
        self._ended = True  # until this reset has worked
        options = options or {}
        if "region" in options and options["region"] is not None:
            data = self._data_of(options["region"])
        else:
            data = self._regions[int(self.np_random.integers(len(self._regions)))]
        local = self._episode_local(data, options)
        self._session.reset(data.region, self.np_random)
        levels = np.linspace(0.0, data.region.speed_limit, self.config.speed_levels)
        vehicle = self._session.sumo.vehicle
        level = int(np.argmin(np.abs(levels - vehicle.getSpeed(EGO))))
        vehicle.setSpeed(EGO, float(levels[level]))
        if data.region.id not in self._builders:
            self._builders[data.region.id] = ObservationBuilder(
                data.graph, self.config.window_ahead
            )
        builder = self._builders[data.region.id]
        ego, obs = self._observe(builder, local)
        # where the ego entered its first edge: the route position is this plus its odometer
        depart = vehicle.getLanePosition(EGO) - vehicle.getDistance(EGO)
        self._episode = _Episode(
            data, local, builder, levels, level, depart, ego, obs,
            route_pos=vehicle.getDistance(EGO) + depart, stall=StallWatch(self.config.stall),
        )  # fmt: skip
        self._track_leader(lane_changed=False)
        info = self._info(
            dict.fromkeys(reward.TERMS, 0.0),
            crashed=False,
            passed=False,
            lane_changed=False,
        )
        self._ended = False
        return obs, info

    def _episode_local(self, data: _RegionData, options: dict):
        """The local data this episode gets: none, its region's, or another region's laid
        onto its lane nodes (``options``: local_data, local_data_from)."""
        if not bool(options.get("local_data", self.local_data)):
            return None
        source = options.get("local_data_from")
        if source is not None:
            source_data = self._data_of(source)
            if source_data is not data:
                return self._local_from(source_data, data)
        return self._local(data)

    @property
    def _ep(self) -> _Episode:
        """The current episode (made by ``reset``; ``step`` checks it first)."""
        if self._episode is None:
            raise DLEError("the env has no episode yet: call reset() first")
        return self._episode

    @property
    def _now(self) -> _RegionData:
        """The current episode's region."""
        return self._ep.data

    def step(  # type: ignore[override]  # a TypedDict is no dict[str, Any] to mypy
        self, action: int | np.integer
    ) -> tuple[spec.Observation, float, bool, bool, spec.StepInfo]:
        if self._episode is None:
            raise DLEError("step() called before reset()")
        self._session.check_open()
        if self._ended:
            raise DLEError(
                "step() called after the episode ended (terminated or truncated, or a failed "
                "reset); call reset() to start a new one"
            )
        action = self._action_index(action)
        region = self._now.region
        ep = self._ep
        lane_changed, crashed, passed, lost = self._drive(action)
        ep.steps += 1
        crash = self._crash(lane_changed, lost) if crashed else None
        seen = not (passed or lost)  # the ego drove to where SUMO has it: observe it
        if seen:
            ep.ego, ep.obs = self._observe(ep.builder, ep.local)
            ep.route_pos = self._session.sumo.vehicle.getDistance(EGO) + ep.depart
        if seen and not crashed:
            self._track_leader(lane_changed)
        speed = ep.ego.speed  # on arrival or loss: the last state observed before it
        outcome = reward.StepOutcome(
            crashed=crashed,
            speed=speed,
            speed_limit=region.speed_limit,
            lane_changed=lane_changed,
            held_up=self._held_up() if seen else (),
        )
        terms = reward.terms(outcome, self.config.reward)
        value = reward.scalar(terms, self.config.reward)
        stalled = seen and not crashed and ep.stall.update(self._standing_free(speed))
        terminated = crashed or passed or stalled
        truncated = not terminated and (lost is not None or ep.steps >= region.horizon)
        info = self._info(terms, crashed, passed, lane_changed, stalled)
        # present only on the step they happen, so every key keeps one type for the env's
        # life (Gymnasium's vector envs stack info values by key)
        if crash is not None:
            info["crash"] = crash
        if lost is not None:
            info["ego_lost"] = lost
        ep.action, ep.crash = spec.ACTIONS[action], crash
        self._ended = terminated or truncated
        obs = ep.obs if seen else spec.copy_observation(ep.obs)  # new arrays each step
        return obs, float(value), terminated, truncated, info

    def _standing_free(self, speed: float) -> bool:
        """Standing (``env/stall.py``) with nothing within the stall gap to excuse it: no
        leader on the ego's lanes (SUMO's may lie beyond the distance asked for, hence the
        check), no red or yellow light ahead, and no vehicle crossing its path on the
        junction ahead (on an internal lane SUMO lists as a foe of the ego's own)."""
        if not self._ep.stall.standing(speed, self._now.region.speed_limit):
            return False
        gap, sumo = self.config.stall.gap, self._session.sumo
        found = sumo.vehicle.getLeader(EGO, gap)
        if found and found[0] and found[1] < gap:
            return False
        if not self.config.stall.junction_excuse:
            return True
        lights = sumo.vehicle.getNextTLS(EGO)
        if lights and lights[0][2] < gap and lights[0][3] in STOP_SIGNALS:
            return False
        return not any(sumo.lane.getLastStepVehicleNumber(foe) for foe in self._crossing_foes(gap))

    def _crossing_foes(self, gap: float) -> list[str]:
        """The internal lanes that cross the ego's way (along its route) through the
        junction it is on or that its lane ends in within ``gap`` m."""
        sumo = self._session.sumo
        lane = sumo.vehicle.getLaneID(EGO)
        if not lane:
            return []
        if lane.startswith(":"):
            way = lane
        elif sumo.lane.getLength(lane) - sumo.vehicle.getLanePosition(EGO) <= gap:
            ahead = sumo.vehicle.getNextLinks(EGO)  # the route's links; [4]: the internal lane
            way = ahead[0][4] if ahead else ""
        else:
            return []
        return list(sumo.lane.getInternalFoes(way)) if way else []

    def _action_index(self, action) -> int:
        """The action as an index; anything the action space does not contain (a float,
        NaN, a string, None, a list, a bool) is refused, naming the space."""
        if not isinstance(action, bool | np.bool_) and self.action_space.contains(action):
            return int(action)
        choices = ", ".join(f"{i} {name}" for i, name in enumerate(spec.ACTIONS))
        raise DLEError(
            f"action {action!r} is not in the action space {self.action_space} "
            f"(an integer: {choices})"
        )

    def _reach(self) -> float:
        """Metres the ego can cover in one decision, with a wide margin: a move further
        than this is no drive."""
        region = self._now.region
        return 2.0 * max(region.speed_limit, self._ep.ego.speed) * region.decision_period + 10.0

    def _drive(self, action: int) -> tuple[bool, bool, bool, str | None]:
        """Applies the action and runs the decision: (lane changed, crashed, arrived, lost)."""
        if not self._session.ego_present():  # removed between steps (by TraCI)
            return False, False, False, "removed"
        lane_changed = self._apply(action, self._session.sumo.vehicle)
        crashed, arrived = self._session.advance(self._now.region.decision_period)
        lost = self._lost(arrived)
        return lane_changed, crashed, arrived and lost is None, lost

    def _lost(self, arrived: bool) -> str | None:
        """Whether SUMO took the ego away during the decision: a teleport, an arrival
        far from the route's end (SUMO reports removed vehicles as arrived), the ego gone,
        or a move further than it can drive (a teleport by other means)."""
        if self._session.lost:
            return self._session.lost
        ep = self._ep
        if arrived:
            short = self._now.route_length - ep.route_pos > self._reach()
            return "removed" if short else None
        if not self._session.ego_present():
            return "removed"
        moved = self._session.sumo.vehicle.getDistance(EGO) + ep.depart - ep.route_pos
        return "teleported" if abs(moved) > self._reach() else None

    def _lane_target(self, action: int) -> int | None:
        """The lane a lane change would go to; None off the route (or in a junction)."""
        edge_id, _, index = self._ep.ego.lane_id.rpartition("_")
        target = int(index) + (1 if action == spec.LANE_LEFT else -1)
        return target if target in self._now.allowed_lanes.get(edge_id, ()) else None

    def _action_mask(self) -> np.ndarray:
        """``info["action_mask"]``: which actions would change anything (spec.StepInfo)."""
        ep = self._ep
        mask = np.ones(len(spec.ACTIONS), dtype=bool)
        for action in (spec.LANE_LEFT, spec.LANE_RIGHT):
            mask[action] = self._lane_target(action) is not None
        mask[spec.FASTER] = ep.level < len(ep.levels) - 1
        mask[spec.SLOWER] = ep.level > 0
        return mask

    def _apply(self, action: int, vehicle) -> bool:
        """Sends the meta-action to SUMO; a lane change off the route is a no-op."""
        ep = self._ep
        if action in (spec.LANE_LEFT, spec.LANE_RIGHT):
            target = self._lane_target(action)
            if target is not None:
                vehicle.changeLane(EGO, target, self._now.region.decision_period)
                return True
            return False
        if action == spec.FASTER:
            ep.level = min(ep.level + 1, len(ep.levels) - 1)
        elif action == spec.SLOWER:
            ep.level = max(ep.level - 1, 0)
        vehicle.setSpeed(EGO, float(ep.levels[ep.level]))
        return False

    # -- reading SUMO ----------------------------------------------------------------
    def _read(self, vehicle, vid: str, position=None) -> VehicleState:
        return VehicleState(
            lane_id=vehicle.getLaneID(vid),
            lane_pos=vehicle.getLanePosition(vid),
            lateral_pos=vehicle.getLateralLanePosition(vid),
            position=position or vehicle.getPosition(vid),
            speed=vehicle.getSpeed(vid),
            lateral_speed=vehicle.getLateralSpeed(vid),
            heading=heading_from_sumo_angle(vehicle.getAngle(vid)),
        )

    def _observe(
        self, builder: ObservationBuilder, local: tuple[np.ndarray, np.ndarray] | None
    ) -> tuple[VehicleState, spec.Observation]:
        """The ego as SUMO has it now, and the observation around it."""
        vehicle = self._session.sumo.vehicle
        ego = self._read(vehicle, EGO)
        nearest = nearest_others(vehicle, ego.position)
        others = [self._read(vehicle, vid, xy) for vid, xy in nearest]
        obs, _ref = builder.build(ego, others, local)
        return ego, obs

    def _track_leader(self, lane_changed: bool) -> None:
        """For how many decisions the ego's current leader has led it, and whether it
        became the leader through the ego's own lane change."""
        ep = self._ep
        found = self._session.sumo.vehicle.getLeader(EGO, LEADER_RANGE)
        leader = found[0] if found else ""
        if leader and leader == ep.leader:
            ep.leader_decisions += 1
        else:
            ep.leader, ep.leader_decisions = leader, 1 if leader else 0
            ep.leader_by_ego = lane_changed

    def _crash(self, lane_changed: bool, lost: str | None) -> dict:
        """The ego's collision classified (``crashes.py``) from SUMO's record."""
        record = self._session.collision
        vehicle = self._session.sumo.vehicle
        ep = self._ep
        route = list(ep.data.region.ego.route)
        if record is None:
            speed = ep.ego.speed if lost else vehicle.getSpeed(EGO)
            return crashes.Crash("unrecorded", "", "", "", "", "", speed, 0.0).to_dict()
        ego_is_collider = record.collider == EGO
        other = record.victim if ego_is_collider else record.collider
        try:
            other_route = list(vehicle.getRoute(other))
        except self._session.sumo.TraCIException:  # a person, or already removed
            other_route = []
        led = ep.leader_decisions if other == ep.leader else 0
        kind = crashes.classify(
            ego=EGO,
            collider=record.collider,
            victim=record.victim,
            sumo_type=record.type,
            ego_changed_lane=lane_changed
            or (other == ep.leader and ep.leader_by_ego and led < crashes.CUT_IN_DECISIONS),
            leader_decisions=led,
        )
        return crashes.Crash(
            kind=kind,
            other=other,
            other_origin=crashes.origin(other_route, route),
            entry_edge=other_route[0] if other_route else "",
            sumo_type=record.type,
            lane=record.lane,
            ego_speed=float(record.colliderSpeed if ego_is_collider else record.victimSpeed),
            other_speed=float(record.victimSpeed if ego_is_collider else record.colliderSpeed),
        ).to_dict()

    def _held_up(self) -> tuple[tuple[float, float], ...]:
        """(speed, desired speed) of the vehicles the ego holds up (r_p's input): its
        follower, side followers signalling into its lane, and junction foes that must
        yield to it."""
        vehicle = self._session.sumo.vehicle
        gap = self.config.reward.politeness_gap
        held = set()
        follower, dist = vehicle.getFollower(EGO, gap)
        if follower and 0 <= dist <= gap:
            held.add(follower)
        for mode, blinker in ((0, RIGHT_BLINKER), (1, LEFT_BLINKER)):
            for vid, dist in vehicle.getNeighbors(EGO, mode):
                if dist <= gap and vehicle.getSignals(vid) & blinker:
                    held.add(vid)
        reach = self.config.junction_foe_range
        first_in_line: dict[str, tuple[float, str]] = {}
        for (
            foe_id,
            ego_dist,
            foe_dist,
            *_rest,
            foe_lane,
            _ego_yields,
            foe_yields,
        ) in vehicle.getJunctionFoes(EGO, reach):
            # SUMO lists every vehicle on a conflicting link, however far up the side road:
            # only the first one on each foe lane near the junction waits for the ego itself
            if foe_yields and ego_dist <= reach and foe_dist <= reach:
                if foe_dist < first_in_line.get(foe_lane, (math.inf, ""))[0]:
                    first_in_line[foe_lane] = (foe_dist, foe_id)
        held.update(foe_id for _, foe_id in first_in_line.values())
        # sorted: a set's order depends on PYTHONHASHSEED, and float sums on their order
        return tuple((vehicle.getSpeed(v), vehicle.getAllowedSpeed(v)) for v in sorted(held))

    def _info(
        self,
        terms,
        crashed: bool,
        passed: bool,
        lane_changed: bool,
        stalled: bool = False,
    ) -> spec.StepInfo:
        ep = self._ep
        region, ego = ep.data.region, ep.ego
        edge_id, _, index = ego.lane_id.rpartition("_")
        return {
            "region": region.id,
            "global_position": region.global_position,
            "rewards": dict(terms),
            "crashed": bool(crashed),
            "passed": bool(passed),
            "stalled": bool(stalled),
            "lane_changed": bool(lane_changed),
            "speed": float(ego.speed),
            "target_speed": float(ep.levels[ep.level]),
            "ego_lane": int(index) if not edge_id.startswith(":") else -1,
            "ego_lane_id": ego.lane_id,
            "ego_route_pos": float(ep.route_pos),
            "ego_position": (float(ego.position[0]), float(ego.position[1])),
            "ego_heading": float(ego.heading),
            "local_data": ep.local is not None,
            "step": ep.steps,
            "latent": region.latent,
            "action_mask": self._action_mask(),
        }

    # -- rendering, closing ----------------------------------------------------------
    @property
    def sumo(self):
        """The running simulation's TraCI API: libsumo, or traci under sumo-gui
        (``SimConfig.gui``); scripted policies read the traffic through it."""
        return self._session.sumo

    def scene(self, radius: float = SCENE_RADIUS) -> Scene:
        """The ego and every vehicle within ``radius`` m of it, with their origins and
        positions along the ego's route, after the last reset or step."""
        if self._episode is None:
            raise DLEError("scene() called before reset()")
        ep, vehicle = self._episode, self._session.sumo.vehicle
        data, ego = ep.data, ep.ego
        route = list(data.region.ego.route)
        found = []
        for vid in vehicle.getIDList():
            if vid == EGO:
                continue
            x, y = vehicle.getPosition(vid)
            if abs(x - ego.position[0]) > radius or abs(y - ego.position[1]) > radius:
                continue
            if vid not in ep.origins:
                ep.origins[vid] = crashes.origin(list(vehicle.getRoute(vid)), route)
            heading = heading_from_sumo_angle(vehicle.getAngle(vid))
            found.append((vid, x, y, heading, vehicle.getSpeed(vid), ep.origins[vid]))
        xy = np.array([ego.position, *((f[1], f[2]) for f in found)])
        s, d = data.route_line.project(xy)
        ego_v = SceneVehicle(
            EGO, *ego.position, ego.heading, ego.speed, "ego", float(s[0]), float(d[0])
        )
        others = tuple(
            SceneVehicle(*f[:5], f[5], float(s[i + 1]), float(d[i + 1]))
            for i, f in enumerate(found)
        )
        return Scene(
            region=data.region.id,
            step=ep.steps,
            ego=ego_v,
            others=others,
            action=ep.action,
            target_speed=float(ep.levels[ep.level]),
            crash=ep.crash,
            conflict_zone=(data.region.ego.conflict_zone[0], data.region.ego.conflict_zone[1]),
        )

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        from dle_sumo.env.render import draw_scene

        return draw_scene(self._now.graph, self.scene())

    def close(self):
        self._session.close()
        super().close()
