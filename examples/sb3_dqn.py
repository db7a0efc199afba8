"""Stable-Baselines3's DQN on one dle-sumo region, its observation given the shapes SB3
takes by ``dle_sumo.env.wrappers.IndexedFeatures`` (docs/rl_libraries.md).

One wrapped observation is 6,452 bytes, and SB3's replay buffer keeps it twice per
transition (obs and next_obs): 12,924 bytes with the action, reward and flags. SB3's
default buffer of 1,000,000 would need 12.9 GB; the default here, 500,000, takes 6.5 GB
and fits in 8 GB.

usage: python examples/sb3_dqn.py [--region merge_1] [--steps 20000] [--buffer 500000]
                                  [--seed 0] [--out sb3_dqn.zip]
(pip install -e '.[rl]' -c constraints.txt first)
"""

from __future__ import annotations

import argparse
from pathlib import Path

import gymnasium as gym
from stable_baselines3 import DQN

from dle_sumo.env import ENV_ID
from dle_sumo.env.wrappers import IndexedFeatures
from dle_sumo.files.atomic import write_atomic


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--region", default="merge_1", help="a shipped region or a folder")
    parser.add_argument("--steps", type=int, default=20_000, help="env steps of training")
    parser.add_argument("--buffer", type=int, default=500_000, help="replay transitions")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=Path("sb3_dqn.zip"))
    args = parser.parse_args(argv)
    env = IndexedFeatures(gym.make(ENV_ID, region=args.region))
    try:
        model = DQN(
            "MultiInputPolicy", env, buffer_size=min(args.buffer, args.steps),
            learning_starts=min(1_000, args.steps // 2), seed=args.seed, verbose=1,
        )  # fmt: skip
        model.learn(total_timesteps=args.steps, log_interval=10)
    finally:
        env.close()
    write_atomic(args.out, model.save)  # complete or not at all
    print(f"saved {args.out} ({args.steps} steps on {args.region})")


if __name__ == "__main__":
    main()
