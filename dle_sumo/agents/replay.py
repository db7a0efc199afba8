"""The replay buffer: a preallocated numpy ring that stores each observation once.

Slot k holds obs_k and, once the step is taken, a_k, r_k and the termination flag; the
next observation is slot k + 1. An episode's final observation sits in a slot that is
never sampled itself, so a transition costs one observation (~3 KB: lane-node features in
float16, indices and masks in uint8, as ``spec.storage_dtype`` derives them from the
observation space) instead of two. Slot k also knows its step within the episode, which
gives DLE the trajectory window y ending at s_k without a second copy of the states.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypedDict, cast

import numpy as np
import torch
from gymnasium import spaces

from dle_sumo import spec
from dle_sumo.errors import DLEError

SLOT_FIELDS = ("action", "reward", "terminated", "has_step", "ep_step", "priority")  # + obs
PRIORITY_EPS = 1e-3  # added to |TD error|: no stored transition's priority is ever 0


class Batch(TypedDict):
    """Sampled transitions with n-step returns (``ReplayBuffer.batch``)."""

    obs: dict[str, np.ndarray]  # s_k, batched: the keys asked for (spec.Observation's)
    next_obs: dict[str, np.ndarray]  # the state to bootstrap from, s_{k+m}
    action: np.ndarray  # (n,) int64, a_k
    reward: np.ndarray  # (n,) float32, sum_i gamma^i r_{k+i} over the m steps summed
    discount: np.ndarray  # (n,) float32, gamma^m; 0 after a termination


class ReplayBuffer:
    def __init__(self, capacity: int, space: spaces.Dict, alpha: float = 0.0):
        """``space``: the env's observation space; each key is stored in the most compact
        dtype its box allows (``spec.storage_dtype``) and sampled back in the box's own.
        ``alpha``: prioritized replay's exponent (``sample_prioritized``)."""
        self.capacity, self.alpha = capacity, alpha
        boxes = {key: cast(spaces.Box, box) for key, box in space.spaces.items()}
        self.dtypes = {key: box.dtype for key, box in boxes.items()}
        self.obs = {
            key: np.zeros((capacity, *box.shape), dtype=spec.storage_dtype(key, box))
            for key, box in boxes.items()
        }
        self.action = np.zeros(capacity, dtype=np.int64)
        self.reward = np.zeros(capacity, dtype=np.float32)
        self.terminated = np.zeros(capacity, dtype=np.uint8)
        self.has_step = np.zeros(capacity, dtype=bool)  # slot holds a full transition
        self.ep_step = np.zeros(capacity, dtype=np.int64)
        # prioritized replay: (|TD error| + eps)^alpha of a transition when last sampled
        # (new ones get the largest seen, so each is sampled soon; 0: no transition);
        # unused under uniform sampling
        self.priority = np.zeros(capacity, dtype=np.float64)
        self.max_priority = 1.0
        self.head = 0  # the slot of the current (pending) observation
        self.written = 0  # observations ever written
        self.started = False

    def _write_obs(self, obs: Mapping[str, Any], ep_step: int) -> None:
        if self.started:
            self.head = (self.head + 1) % self.capacity
        self.started = True
        for key, array in self.obs.items():
            array[self.head] = obs[key]
        self.has_step[self.head] = False
        self.priority[self.head] = 0.0  # the pending slot holds no transition yet
        self.ep_step[self.head] = ep_step
        self.written += 1

    def start_episode(self, obs: spec.Observation) -> None:
        self._write_obs(obs, 0)

    def add(self, action: int, reward: float, terminated: bool, next_obs: spec.Observation) -> None:
        """Completes the pending slot with the step taken from it, then stores next_obs."""
        k = self.head
        self.action[k], self.reward[k], self.terminated[k] = action, reward, terminated
        self.has_step[k] = True
        self.priority[k] = self.max_priority
        self._write_obs(next_obs, int(self.ep_step[k]) + 1)

    def __len__(self) -> int:
        return int(self.has_step.sum())

    def sample_indices(self, n: int, rng: np.random.Generator, window: int | None = None):
        """n slots holding transitions, uniformly with replacement; with ``window`` only
        slots whose trajectory window of that length is intact. The pending slot never
        counts, so every next_obs is intact. Rejection sampling: nearly every slot is
        valid, and this avoids scanning the whole ring per batch."""
        filled = min(self.written, self.capacity)
        if not self.has_step[:filled].any():
            return np.zeros(0, dtype=np.int64)
        chosen = np.zeros(0, dtype=np.int64)
        for _ in range(100):
            draw = rng.integers(0, filled, size=2 * n)
            chosen = np.concatenate([chosen, draw[self.valid(draw, window)]])
            if chosen.size >= n:
                return chosen[:n]
        # almost nothing valid (a tiny buffer): fall back to any stored transition
        candidates = np.flatnonzero(self.has_step)
        return candidates[rng.integers(0, candidates.size, size=n)]

    def sample_prioritized(
        self, n: int, rng: np.random.Generator, beta: float, window: int | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """n transitions drawn with probability P(i) ~ (|TD error_i| + eps)^alpha
        (Schaul et al. 2016, proportional variant), and their importance-sampling weights
        (N P(i))^-beta, divided by their largest. A cumulative sum and a binary search per
        batch, no sum tree (60,000 slots: ~0.15 ms). With ``window``, draws whose window
        the ring no longer holds (the few oldest slots) are drawn again."""
        filled = min(self.written, self.capacity)
        p = self.priority[:filled]
        cdf = np.cumsum(p)
        if filled == 0 or cdf[-1] <= 0:
            return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.float32)
        last = int(np.searchsorted(cdf, cdf[-1]))  # the last transition: where a draw
        # rounded up to the total lands
        idx = np.minimum(np.searchsorted(cdf, rng.random(n) * cdf[-1], side="right"), last)
        for _ in range(100):
            redo = ~self.valid(idx, window)
            if not redo.any():
                break
            draw = rng.random(int(redo.sum())) * cdf[-1]
            idx[redo] = np.minimum(np.searchsorted(cdf, draw, side="right"), last)
        weights = (np.count_nonzero(p) * p[idx] / cdf[-1]) ** -beta
        return idx, (weights / weights.max()).astype(np.float32)

    def update_priorities(self, idx: np.ndarray, td_error: np.ndarray) -> None:
        priority = (np.abs(td_error).astype(np.float64) + PRIORITY_EPS) ** self.alpha
        self.priority[idx] = priority
        self.max_priority = max(self.max_priority, float(priority.max()))

    def valid(self, idx: np.ndarray, window: int | None = None) -> np.ndarray:
        ok = self.has_step[idx]
        if window is not None:
            age = (self.head - idx) % self.capacity  # 0 = newest
            room = np.minimum(self.written - 1 - age, self.capacity - 1 - age)
            ok &= np.minimum(self.ep_step[idx], window) <= room
        return ok

    def observations(self, idx: np.ndarray, keys=None, frames: int = 1) -> dict[str, np.ndarray]:
        """The observations of the slots ``idx``: every key, or only ``keys``. With
        ``frames`` > 1 each key gets a frame axis after the batch one: the slot's
        ``frames - 1`` predecessors in its episode and itself, oldest first, the
        episode's first observation repeated before its start (LM_hist's stack, read
        off the ring: no second copy of any state)."""
        keys = self.obs if keys is None else keys
        if frames == 1:
            return {key: self.obs[key][idx].astype(self.dtypes[key]) for key in keys}
        back = np.arange(frames - 1, -1, -1)  # (frames,): how far each frame lies back
        offset = np.minimum(back[None, :], self.ep_step[idx][:, None])
        slots = (idx[:, None] - offset) % self.capacity  # (n, frames)
        return {key: self.obs[key][slots].astype(self.dtypes[key]) for key in keys}

    def batch(
        self, idx: np.ndarray, n_step: int = 1, gamma: float = 1.0, keys=None, frames: int = 1
    ) -> Batch:
        """Transitions from the slots ``idx`` with n-step returns: ``reward`` is
        sum_i gamma^i r_{k+i} over up to ``n_step`` steps, cut short where the episode
        ends; ``next_obs`` is the state to bootstrap from and ``discount`` its factor
        gamma^m, 0 after a termination (a truncated episode still bootstraps).
        ``keys``: the observation keys to return (default all): a network that reads
        only the vehicles need not pay for converting the lane-node block; ``frames``:
        stacked observations for s and s' (``observations``)."""
        ret = np.zeros(len(idx), dtype=np.float64)
        discount = np.ones(len(idx), dtype=np.float64)  # gamma^m, m the steps summed
        last = idx.copy()  # the last slot whose step is summed
        live = np.ones(len(idx), dtype=bool)
        for i in range(n_step):
            ret[live] += discount[live] * self.reward[last[live]]
            discount[live] *= gamma
            ended = live & (self.terminated[last] > 0)
            discount[ended] = 0.0
            live &= ~ended
            if i + 1 < n_step:  # walk on while the next slot's step was taken
                nxt = (last + 1) % self.capacity
                live &= self.has_step[nxt]
                last = np.where(live, nxt, last)
        boot = (last + 1) % self.capacity
        return {
            "obs": self.observations(idx, keys, frames),
            "next_obs": self.observations(boot, keys, frames),
            "action": self.action[idx],
            "reward": ret.astype(np.float32),
            "discount": discount.astype(np.float32),
        }

    def windows(self, idx: np.ndarray, h: int) -> np.ndarray:
        """y = [s_{k-h}, a_{k-h}, ..., s_k] for each slot (flat float32, (n, Y_DIM(h))).

        s is the masked vehicle block; actions are one-hot. Before the episode's start
        the window repeats s_0 with a zero action, so every window has the same length.
        """
        n_actions = len(spec.ACTIONS)
        parts = []
        for back in range(h, -1, -1):
            offset = np.minimum(back, self.ep_step[idx])
            slot = (idx - offset) % self.capacity
            s = self.obs["vehicles"][slot] * self.obs["vehicle_mask"][slot][..., None]
            parts.append(s.reshape(len(idx), -1))
            if back > 0:
                onehot = np.zeros((len(idx), n_actions), dtype=np.float32)
                real = offset == back  # a genuine earlier step, not padding
                onehot[real, self.action[slot[real]]] = 1.0
                parts.append(onehot)
        return np.concatenate(parts, axis=1).astype(np.float32)

    def _slot_arrays(self) -> dict[str, np.ndarray]:
        """Every per-slot array, by its name in a saved state."""
        named = {f"obs/{k}": v for k, v in self.obs.items()}
        named.update({k: getattr(self, k) for k in SLOT_FIELDS})
        return named

    def state_dict(self) -> dict:
        """The filled slots only: a checkpoint of a young run's buffer is as large as
        what it holds, not as the preallocated ring (60,000 slots, 196 MB). The arrays
        go in as tensors (sharing their memory), so the file needs no pickled numpy."""
        n = min(self.written, self.capacity)
        state: dict[str, Any] = {k: torch.from_numpy(v[:n]) for k, v in self._slot_arrays().items()}
        state.update(head=int(self.head), written=int(self.written), started=self.started)
        state["max_priority"] = float(self.max_priority)
        return state

    def load_state_dict(self, state: dict) -> None:
        """The saved slots; the ones it did not hold are empty again. Slots of another
        shape or dtype are refused (a foreign file), never cast."""
        arrays = self._slot_arrays()
        n = len(state["action"])
        if n > self.capacity:
            raise DLEError(
                f"replay buffer state holds {n} slots, more than this buffer's {self.capacity}"
            )
        saved = {key: _array(state[key], key) for key in arrays}
        for key, array in arrays.items():
            if saved[key].shape != (n, *array.shape[1:]) or saved[key].dtype != array.dtype:
                raise DLEError(
                    f"replay buffer {key} is {saved[key].dtype}{list(saved[key].shape)}, "
                    f"not {array.dtype}{[n, *array.shape[1:]]}"
                )
        for key, array in arrays.items():
            array[:n] = saved[key]
            array[n:] = 0
        head, written = state["head"], state["written"]
        if not (isinstance(head, int) and isinstance(written, int) and 0 <= head < self.capacity):
            raise DLEError(f"replay buffer head {head!r} / written {written!r} out of range")
        self.head, self.written, self.started = head, written, bool(state["started"])
        self.max_priority = float(state["max_priority"])


def _array(value, key: str) -> np.ndarray:
    """A saved slot array as numpy (saved as a tensor; CPU wherever a load mapped it)."""
    if not torch.is_tensor(value):
        raise DLEError(f"replay buffer {key} is a {type(value).__name__}, not a tensor")
    return value.cpu().numpy()


def y_dim(h: int) -> int:
    return (h + 1) * spec.N_VEHICLES * spec.VEHICLE_FEATURES + h * len(spec.ACTIONS)
