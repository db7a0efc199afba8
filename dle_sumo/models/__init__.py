"""Torch models: encoders, GraphSAGE, the Q-network, the mixture of experts and MINE."""
