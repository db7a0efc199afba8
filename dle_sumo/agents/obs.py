"""Observation dicts (numpy, single or batched) to torch tensors of the dtypes models use."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import torch

from dle_sumo import spec
from dle_sumo.errors import DLEError
from dle_sumo.spec import INDEX_KEYS, Observation, StepInfo

# where an agent that masks its actions (AgentConfig.mask_actions) keeps the env's
# info["action_mask"] beside each stored observation; no network reads it
MASK_KEY = "action_mask"


def action_mask(info: StepInfo | None) -> np.ndarray:
    """The env's open actions at this decision, checked: a bool per action, idle open."""
    mask = None if info is None else info.get("action_mask")
    if mask is None:
        raise DLEError("mask_actions: the env's info has no 'action_mask' (the open actions)")
    mask = np.asarray(mask)
    if mask.shape != (len(spec.ACTIONS),) or mask.dtype != bool or not mask[spec.IDLE]:
        raise DLEError(
            f"mask_actions: info['action_mask'] must be {len(spec.ACTIONS)} bools with idle "
            f"open, got {mask!r}"
        )
    return mask


def open_actions(info: StepInfo | None, masking: bool) -> np.ndarray | None:
    """The actions an agent may choose: info's mask when it masks them
    (``AgentConfig.mask_actions``), else None (all five)."""
    return action_mask(info) if masking else None


def buffered(obs: Observation, info: StepInfo | None, masking: bool) -> Observation:
    """What a replay buffer keeps of an observation: when masking, a copy of the dict with
    the env's open actions under ``MASK_KEY``; else ``obs`` itself."""
    if not masking:
        return obs
    out: dict[str, Any] = dict(obs)
    out[MASK_KEY] = action_mask(info).astype(np.float32)
    return out  # type: ignore[return-value]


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
