"""Observation dicts (numpy, single or batched) to torch tensors of the dtypes models use."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import torch

from dle_sumo.spec import INDEX_KEYS


def to_torch(obs: Mapping[str, Any], device: torch.device, single: bool = False):
    out = {}
    for key, value in obs.items():
        dtype = np.int64 if key in INDEX_KEYS else np.float32
        value = np.asarray(value)
        if value.dtype != dtype or not value.flags.writeable:
            value = value.astype(dtype)  # a copy torch may share (and own)
        t = torch.from_numpy(value).to(device)  # shares the array on the CPU: no copy
        out[key] = t.unsqueeze(0) if single else t
    return out
