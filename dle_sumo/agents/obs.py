"""Observation dicts (numpy, single or batched) to torch tensors of the dtypes models use."""

from __future__ import annotations

import numpy as np
import torch

from dle_sumo.spec import INDEX_KEYS


def to_torch(obs: dict[str, np.ndarray], device: torch.device, single: bool = False):
    out = {}
    for key, value in obs.items():
        dtype = torch.int64 if key in INDEX_KEYS else torch.float32
        t = torch.as_tensor(np.asarray(value), dtype=dtype, device=device)
        out[key] = t.unsqueeze(0) if single else t
    return out
