"""dle-sumo: the Dynamically Local-Enhancement planner on Eclipse SUMO."""

from dle_sumo.env import ENV_ID

__all__ = ["ENV_ID"]
__version__ = "0.1.0"
