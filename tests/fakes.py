"""Stand-in environments with the real env's observation layout and info keys (no SUMO).

``FakeDLEEnv`` mimics DLESumo-v0's interface (region per episode through reset options,
local data on request, info fields); ``ChainEnv`` is a tiny MDP with a known optimum for
checking that DQN learns.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from dle_sumo import spec
from dle_sumo.env.reward import TERMS, RewardConfig, weighted

WEIGHTS = RewardConfig(mode="raw")  # the real weighting, unmapped

POSITIONS = {"fake_1": (0.0, 0.0), "fake_2": (1000.0, 0.0)}


def blank_obs() -> dict[str, np.ndarray]:
    return {k: np.zeros(b.shape, dtype=b.dtype) for k, b in spec.observation_space().items()}


def random_obs(rng: np.random.Generator, local: bool) -> dict[str, np.ndarray]:
    obs = blank_obs()
    n_veh = int(rng.integers(1, spec.N_VEHICLES + 1))
    n_nodes = int(rng.integers(8, spec.N_NODES + 1))
    n_edges = int(rng.integers(1, spec.N_EDGES + 1))
    obs["vehicles"][:n_veh] = rng.uniform(-1, 1, (n_veh, spec.VEHICLE_FEATURES))
    obs["vehicles"][0, -1] = 1.0
    obs["vehicle_mask"][:n_veh] = 1.0
    geometry = rng.uniform(-1, 1, (n_nodes, spec.NODE_GEOMETRY))
    obs["nodes"][:n_nodes, : spec.NODE_GEOMETRY] = geometry
    if local:
        stats = rng.uniform(0, 1, (n_nodes, spec.NODE_FEATURES - spec.NODE_GEOMETRY - 1))
        obs["nodes"][:n_nodes, spec.NODE_GEOMETRY : -1] = stats
        obs["nodes"][:n_nodes, -1] = 1.0
    obs["node_mask"][:n_nodes] = 1.0
    obs["edges"][:n_edges] = rng.integers(0, n_nodes, (n_edges, 2))
    obs["edge_mask"][:n_edges] = 1.0
    obs["vehicle_nodes"][:n_veh] = rng.integers(0, n_nodes, (n_veh, spec.LINKS_PER_VEHICLE))
    obs["vehicle_node_mask"][:n_veh] = 1.0
    obs["local_mask"][0] = float(local)
    return obs


class FakeDLEEnv(gym.Env):
    """Random observations; the reward favours FASTER unless vehicle 1 is close ahead
    (vehicles[1, 0] in [0, 0.3]), where FASTER crashes and ends the episode."""

    metadata: dict = {"render_modes": []}

    def __init__(self, region="fake_1", local_data: bool = False, length: int = 20):
        self.regions = [region] if isinstance(region, str) else list(region)
        self.local_data, self.length = local_data, length
        self.observation_space = spec.observation_space()
        self.action_space = gym.spaces.Discrete(len(spec.ACTIONS))
        self.resets = 0

    def load_local_data(self) -> None:
        """The real env's up-front container check; the fake's local data is made up."""

    def _info(self, rewards=None, crashed=False, speed=0.0, changed=False):
        return {
            "region": self.region,
            "global_position": POSITIONS.get(self.region, (0.0, 0.0)),
            "rewards": rewards or dict.fromkeys(TERMS, 0.0),
            "crashed": crashed,
            "speed": speed,
            "lane_changed": changed,
            "local_data": self.local,
            # a two-lane road on its right lane: lane_right does nothing (as the real env)
            "action_mask": np.array([True, True, False, True, True]),
        }

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        options = options or {}
        self.resets += 1
        self.region = (
            options.get("region") or self.regions[self.np_random.integers(len(self.regions))]
        )
        self.local = bool(options.get("local_data", self.local_data))
        self.t = 0
        self.obs = random_obs(self.np_random, self.local)
        return self.obs, self._info()

    def step(self, action):
        self.t += 1
        close = 0.0 <= self.obs["vehicles"][1, 0] <= 0.3 and self.obs["vehicle_mask"][1] > 0
        crashed = bool(action == spec.FASTER and close)
        speed_term = {spec.FASTER: 1.0, spec.IDLE: 0.5, spec.SLOWER: 0.0}.get(int(action), 0.4)
        changed = int(action) in (spec.LANE_LEFT, spec.LANE_RIGHT)
        rewards = dict.fromkeys(TERMS, 0.0)
        rewards.update(collision=float(crashed), speed=speed_term, lane_change=float(changed))
        reward = weighted(rewards, WEIGHTS)
        self.obs = random_obs(self.np_random, self.local)
        info = self._info(rewards, crashed, 10.0 + 5 * speed_term, changed)
        return self.obs, reward, crashed, self.t >= self.length, info


class ChainEnv(gym.Env):
    """A corridor of ``n`` cells; FASTER moves right, SLOWER left, others stay. Reaching
    the last cell pays 1 and ends the episode; every other step costs 0.02. The start is
    cell 0, 1 or 2, written into the ego's first feature. Optimal: always FASTER, return
    1 - 0.02 * (n - 2 - start)."""

    metadata: dict = {"render_modes": []}

    def __init__(self, n: int = 6, limit: int = 20):
        self.n, self.limit = n, limit
        self.observation_space = spec.observation_space()
        self.action_space = gym.spaces.Discrete(len(spec.ACTIONS))

    def _obs(self):
        obs = blank_obs()
        obs["vehicles"][0, 0] = self.pos / (self.n - 1)
        obs["vehicles"][0, -1] = 1.0
        obs["vehicle_mask"][0] = 1.0
        return obs

    def _info(self):
        zero = dict.fromkeys(TERMS, 0.0)
        return {
            "region": "chain",
            "global_position": (0.0, 0.0),
            "rewards": zero,
            "crashed": False,
            "speed": float(self.pos),
            "lane_changed": False,
            "local_data": False,
        }

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        start = (options or {}).get("start")
        self.pos = int(self.np_random.integers(3)) if start is None else int(start)
        self.t = 0
        return self._obs(), self._info()

    def step(self, action):
        self.t += 1
        if action == spec.FASTER:
            self.pos = min(self.n - 1, self.pos + 1)
        elif action == spec.SLOWER:
            self.pos = max(0, self.pos - 1)
        done = self.pos == self.n - 1
        reward = 1.0 if done else -0.02
        return self._obs(), reward, done, self.t >= self.limit, self._info()

    def optimum(self, start: int) -> float:
        return 1.0 - 0.02 * (self.n - 2 - start)
