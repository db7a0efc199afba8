"""The env's observation in the shapes general RL libraries take (Stable-Baselines3,
CleanRL): docs/rl_libraries.md.

The env's own observation (``spec.observation_space()``) is a Dict of 2-D arrays for the
package's graph models; SB3's ``check_env`` warns that five of its keys have an
unconventional shape, and SB3 and CleanRL feed its integer keys (window indices) to the
network as floats. ``IndexedFeatures`` gives two 1-D keys instead: every float key in
one Box, the integer keys in one MultiDiscrete, which SB3's ``MultiInputPolicy``
one-hot encodes, so an index is a category, never a magnitude. ``flat`` makes that one
float32 Box (gymnasium's ``spaces.flatten``, the indices one-hot) for CleanRL's scripts,
which read ``observation_space.shape``.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from dle_sumo import spec

FEATURES, INDICES = "features", "indices"
# a window index is < N_NODES = 64; int32 halves int64's bytes, and a narrower type makes
# SB3 overflow (it sums the MultiDiscrete's nvec in that dtype to size its network input)
INDEX_DTYPE = np.int32


class IndexedFeatures(gym.ObservationWrapper):
    """``{"features": Box float32 (F,), "indices": MultiDiscrete (I,)}``: the float keys
    (masks included) and the integer keys (``spec.INDEX_KEYS``) of the env's observation,
    each flattened by gymnasium in its Dict's (sorted) key order."""

    def __init__(self, env: gym.Env):
        super().__init__(env)
        source = env.observation_space
        assert isinstance(source, spaces.Dict)
        self._floats = spaces.Dict(
            {k: s for k, s in source.spaces.items() if k not in spec.INDEX_KEYS}
        )
        self._ints = spaces.Dict({k: source[k] for k in spec.INDEX_KEYS})
        index_box = spaces.flatten_space(self._ints)
        assert isinstance(index_box, spaces.Box) and np.all(index_box.low == 0)
        high = int(index_box.high.max())
        assert high <= np.iinfo(INDEX_DTYPE).max, "window indices outgrew INDEX_DTYPE"
        nvec = index_box.high.astype(np.int64) + 1
        self.observation_space = spaces.Dict(
            {
                FEATURES: spaces.flatten_space(self._floats),
                INDICES: spaces.MultiDiscrete(nvec, dtype=INDEX_DTYPE),
            }
        )

    def observation(self, observation):
        floats = {k: observation[k] for k in self._floats.spaces}
        ints = {k: observation[k] for k in self._ints.spaces}
        return {
            FEATURES: spaces.flatten(self._floats, floats).astype(np.float32, copy=False),
            INDICES: spaces.flatten(self._ints, ints).astype(INDEX_DTYPE),
        }


class Float32Flat(gym.ObservationWrapper):
    """gymnasium's flattening (``spaces.flatten``: a MultiDiscrete one-hot) into float32.
    ``FlattenObservation`` of float32 and int32 parts gives float64, twice the bytes, and
    ``DtypeObservation`` after it warns that its float64 bounds lose precision; 0/1 and
    the features are exact in float32."""

    def __init__(self, env: gym.Env):
        super().__init__(env)
        box = spaces.flatten_space(env.observation_space)
        assert isinstance(box, spaces.Box)
        low, high = (bound.astype(np.float32) for bound in (box.low, box.high))
        self.observation_space = spaces.Box(low, high, dtype=np.float32)

    def observation(self, observation):
        return spaces.flatten(self.env.observation_space, observation).astype(np.float32)


def flat(env: gym.Env) -> Float32Flat:
    """One float32 Box (the float features, then the indices one-hot) for libraries
    that take only a flat Box, such as CleanRL's single-file scripts."""
    return Float32Flat(IndexedFeatures(env))


def observation_bytes(space: spaces.Space) -> int:
    """Bytes one observation of ``space`` takes in a replay buffer that stores it in the
    space's own dtypes (SB3's and CleanRL's buffers do)."""
    if isinstance(space, spaces.Dict):
        return sum(observation_bytes(s) for s in space.spaces.values())
    assert space.shape is not None and space.dtype is not None
    return int(np.prod(space.shape)) * np.dtype(space.dtype).itemsize
