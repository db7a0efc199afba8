"""The Gymnasium environment over libsumo; registered as ``ENV_ID`` on import."""

import gymnasium as gym

ENV_ID = "DLESumo-v0"

if ENV_ID not in gym.registry:
    gym.register(id=ENV_ID, entry_point="dle_sumo.env.dle_env:DLESumoEnv")
