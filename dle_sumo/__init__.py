"""dle-sumo: the Dynamically Local-Enhancement planner on Eclipse SUMO.

Importing the package loads nothing; ``import dle_sumo.env`` registers the Gymnasium env
(``dle_sumo.env.ENV_ID``, "DLESumo-v0"), and ``gym.make("dle_sumo.env:DLESumo-v0")``
imports and registers it in one call.
"""

__version__ = "0.1.0"
