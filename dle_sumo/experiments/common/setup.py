"""What training, evaluation, the benchmarks and the study set up the same way: torch
threads, the device, the env (one per process: libsumo's limit) and episode seeds.

It sits below ``train`` and ``evaluate`` so that neither imports the other's helpers.
"""

from __future__ import annotations

import re

import gymnasium
import numpy as np
import torch

from dle_sumo.env import ENV_ID
from dle_sumo.env.config import EnvConfig, differences
from dle_sumo.errors import DLEError


def set_threads(n: int) -> None:
    torch.set_num_threads(max(1, n))


def check_device(device: str) -> str:
    if not re.fullmatch(r"cpu|cuda(:\d+)?", device):
        raise DLEError(f"--device: expected cpu or cuda[:N], got '{device}'")
    if device.startswith("cuda") and not torch.cuda.is_available():
        raise DLEError(f"--device: '{device}' requested but CUDA is not available here")
    return device


def make_env(regions, config: EnvConfig | None = None, render_mode: str | None = None):
    """The real env over the given regions (one per process: libsumo's limit); a region
    whose timing under ``config`` would not finish is refused before SUMO starts (by the
    env, ``EnvConfig.check_region``)."""
    regions, config = list(regions), config or EnvConfig()
    try:
        return gymnasium.make(ENV_ID, region=regions, config=config, render_mode=render_mode)
    except gymnasium.error.Error as exc:
        raise DLEError(f"cannot make env {ENV_ID}: {exc}") from None


def check_env_config(env, wanted: EnvConfig, what: str) -> None:
    """Refuses an env whose settings are not the ones ``what`` was made with."""
    have = getattr(env.unwrapped, "config", None)
    if isinstance(have, EnvConfig):
        diff = differences(wanted.to_dict(), have.to_dict())
        if diff:
            raise DLEError(f"{what} was made with other env settings: {', '.join(diff)}")


def episode_seed(seed: int, episode: int) -> int:
    """The env seed of a training episode: a function of (run seed, episode index)."""
    return int(np.random.SeedSequence([seed, episode]).generate_state(1)[0])
