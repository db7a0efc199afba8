"""``make_agent("dle" | "lm" | "gm" | "oracle" | "latent_oracle" | "hist", ...)``: the one
place agent names map to classes."""

from __future__ import annotations

import torch

from dle_sumo.agents.base import Agent
from dle_sumo.agents.config import AgentConfig
from dle_sumo.agents.context import HistoryAgent, LatentOracleAgent, OracleAgent
from dle_sumo.agents.dle import DLEAgent
from dle_sumo.agents.dqn import DQNAgent
from dle_sumo.agents.gm import GMAgent
from dle_sumo.errors import DLEError

AGENTS: dict[str, type[Agent]] = {
    "dle": DLEAgent,
    "lm": DQNAgent,
    "gm": GMAgent,
    "oracle": OracleAgent,  # LM_oracle: LM told its training region (agents/context.py)
    # LM_oracle of a continuum: LM told the region's behaviour probabilities (info["latent"])
    "latent_oracle": LatentOracleAgent,
    "hist": HistoryAgent,  # LM_hist: LM on its last AgentConfig.history observations
}


def make_agent(
    kind: str, cfg: AgentConfig, regions: list[str], device: str = "cpu", seed: int = 0
) -> Agent:
    """A fresh agent; its weights come from torch's RNG, seeded here from ``seed``.

    :param kind: a key of ``AGENTS``.
    :param cfg: the learner's hyperparameters.
    :param regions: the regions it trains on (GM: one expert each).
    :param device: ``"cpu"`` or ``"cuda[:N]"``.
    :param seed: seeds torch's global RNG and the agent's own streams.
    """
    if kind not in AGENTS:
        raise DLEError(f"--agent: unknown agent '{kind}' (choose from {', '.join(AGENTS)})")
    if not regions:
        raise DLEError("--regions: at least one region is needed")
    torch.manual_seed(seed)
    agent = AGENTS[kind](cfg, regions, torch.device(device))  # type: ignore[call-arg]
    agent.seed(seed)
    return agent
