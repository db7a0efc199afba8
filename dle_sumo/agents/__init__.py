"""Agents: replay, DQN (LM), DLE (DQN + MINE), GM (mixture of experts), their factory."""
