"""``make_agent("dle" | "lm" | "gm", ...)``: the one place agent names map to classes."""

from __future__ import annotations

import torch

from dle_sumo.agents.config import AgentConfig
from dle_sumo.agents.dle import DLEAgent
from dle_sumo.agents.dqn import DQNAgent
from dle_sumo.agents.gm import GMAgent
from dle_sumo.errors import DLEError

AGENTS = {"dle": DLEAgent, "lm": DQNAgent, "gm": GMAgent}


def make_agent(kind: str, cfg: AgentConfig, regions: list[str], device="cpu", seed: int = 0):
    """A fresh agent; its weights come from torch's RNG, seeded here from ``seed``."""
    if kind not in AGENTS:
        raise DLEError(f"--agent: unknown agent '{kind}' (choose from {', '.join(AGENTS)})")
    if not regions:
        raise DLEError("--regions: at least one region is needed")
    torch.manual_seed(seed)
    agent = AGENTS[kind](cfg, regions, torch.device(device))
    if hasattr(agent, "seed"):
        agent.seed(seed)
    return agent
