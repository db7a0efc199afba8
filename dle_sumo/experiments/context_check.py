"""``dle-sumo check-context``: does one observation tell the two regions of a pair apart,
and does it with the local data (issue 24 item 2)?

A hidden-context pair is meant to look the same to a policy that sees one observation
(the same roads, the same traffic demand) and to differ in how its drivers behave, which
the local data records. This check drives each region with the scripted rules of
``region_check`` (the manifest's ``rules``, the hidden pair's A and C, or ``--rules``)
on seeds S..S+N-1, records the observation of every decision, and fits a classifier
(``common.probe``: logistic regression, and an MLP of two 64-unit layers) to name the
region from one observation, in two versions of it:

- *observation*: as the env gives it without local data (``local_data=False``: the lane
  nodes' statistics channels, their valid channel and ``local_mask`` zero);
- *observation + local data*: as the env gives it with local data.

Both come from one run per episode: the env is run with local data and the first version
is that observation with the local channels zeroed (``withhold_local``), which is the
env's own observation without local data to the bit (the rules do not read the
observation, and local data draws no random number; a test checks it).

The observation is flattened as the flat-Box agents see it (``env.wrappers.IndexedFeatures``'
float part: every float key, masks included, in the Dict's sorted key order); the integer
keys (window indices of the edges and the vehicles' nodes) are left out, as their one-hot
form would be 17k columns repeating the window's geometry.

Split by episode, not by observation: the seeds S, S+2, ... train, S+1, S+3, ... are held
out, for every region and rule alike, so no starting state is on both sides. The interval
of a held-out accuracy is Wilson's at ``CI_LEVEL`` with n = the held-out episodes (each
episode counted as one trial: conservative, as its observations are correlated).
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium
import libsumo
import numpy as np
from tqdm import tqdm

from dle_sumo import spec
from dle_sumo.env import ENV_ID
from dle_sumo.errors import DLEError, cli_number, nonneg_int
from dle_sumo.experiments.common.metrics import CI_LEVEL
from dle_sumo.experiments.common.probe import LOGISTIC, MLP, ProbeConfig, fit, score
from dle_sumo.experiments.region_check import (
    DEFAULT_RULES,
    RULES,
    add_rules_argument,
    rules_named,
    run_policy,
)
from dle_sumo.files.atomic import write_text_atomic
from dle_sumo.regions import Region, distinct_regions, regions_of_pair

# the float keys of the observation in the Dict's (sorted) key order, as IndexedFeatures
# flattens them
FLOAT_KEYS = tuple(k for k in spec.observation_space() if k not in spec.INDEX_KEYS)
VERSIONS = ("observation", "observation + local data")
MODELS = {"logistic": LOGISTIC, "mlp": MLP}


def flatten(obs) -> np.ndarray:
    """The observation's float keys as one float32 vector."""
    return np.concatenate([np.asarray(obs[k], dtype=np.float32).ravel() for k in FLOAT_KEYS])


def _local_columns() -> np.ndarray:
    """Where ``flatten`` puts what local data fills: the lane nodes' statistics and valid
    channels and ``local_mask``."""
    marker = {k: np.zeros(box.shape or ()) for k, box in spec.observation_space().items()}
    marker["nodes"][:, spec.NODE_GEOMETRY :] = 1.0
    marker["local_mask"][:] = 1.0
    return flatten(marker) > 0


LOCAL_COLUMNS = _local_columns()


def withhold_local(features: np.ndarray) -> np.ndarray:
    """Flattened observations with local data as the env gives them without it."""
    return np.where(LOCAL_COLUMNS, np.float32(0.0), features)


@dataclass
class Recorded:
    """Every decision's flattened observation (with local data) and its episode."""

    features: np.ndarray  # (observations, F) float32
    episode: np.ndarray  # (observations,) index into the lists below
    labels: list[int]  # per episode: the region's index (0, 1)
    rules: list[str]
    seeds: list[int]

    @property
    def label(self) -> np.ndarray:
        return np.asarray(self.labels)[self.episode]


def record(
    regions: list[Region],
    rules: tuple[str, str],
    episodes: int,
    seed: int,
    progress: bool = False,
) -> Recorded:
    """Each region driven by each rule on seeds seed..seed+episodes-1, with local data."""
    env: Any = gymnasium.make(ENV_ID, region=[str(r.folder) for r in regions], local_data=True)
    rows: list[np.ndarray] = []
    chunks: list[np.ndarray] = []
    meta: list[tuple[int, str, int]] = []
    bar = tqdm(total=len(regions) * len(rules) * episodes, desc="check-context",
               unit="episode", disable=not progress, leave=None)  # fmt: skip
    try:
        env.unwrapped.load_local_data()  # a missing container refused before any episode
        for label, region in enumerate(regions):
            for name in rules:
                rule = RULES[name]

                def policy(obs, info, sumo=libsumo, region=None, rule=rule):
                    rows.append(flatten(obs))
                    return rule(obs, info, sumo, region)

                def done(k: int, label=label, name=name) -> None:
                    chunks.append(np.stack(rows))
                    rows.clear()
                    meta.append((label, name, seed + k))
                    bar.update()

                bar.set_postfix_str(f"{region.id} {name}")
                run_policy(env, region, policy, episodes, seed, done)
    finally:
        bar.close()
        env.close()
    episode = np.concatenate([np.full(len(c), i) for i, c in enumerate(chunks)])
    labels, names, seeds = (list(column) for column in zip(*meta, strict=True))
    return Recorded(np.concatenate(chunks), episode, labels, names, seeds)


def held_out(seeds, first: int) -> np.ndarray:
    """Per episode: held out (seed first + 1, first + 3, ...) or trained on (the others);
    every region's and rule's episode of one seed on the same side."""
    return (np.asarray(seeds) - first) % 2 == 1


def probe(data: Recorded, first_seed: int, models: dict[str, ProbeConfig]) -> dict:
    """Each model's held-out score per version of the observation, and its train accuracy."""
    test = held_out(data.seeds, first_seed)[data.episode]
    y = data.label
    results: dict = {}
    for model, config in models.items():
        results[model] = {}
        for version in VERSIONS:
            x = data.features if version == VERSIONS[1] else withhold_local(data.features)
            fitted = fit(x[~test], y[~test], config)
            found = score(fitted.prob(x[test]), y[test], data.episode[test])
            train = (fitted.prob(x[~test]) > 0.5) == (y[~test] == 1)
            results[model][version] = {**found, "train_accuracy": float(train.mean())}
    return results


def regions_given(names: list[str]) -> list[Region]:
    """A shipped pair's regions, or two regions named (names or folders)."""
    if len(names) == 1:
        try:
            regions = regions_of_pair(names[0])
        except DLEError as exc:
            raise DLEError(f"check-context: {exc}; or give two regions") from None
    else:
        regions = distinct_regions(names, "check-context")
    if len(regions) != 2:
        ids = ", ".join(r.id for r in regions)
        raise DLEError(f"check-context: tells two regions apart, got {len(regions)} ({ids})")
    return regions


def check_context(
    regions: list[Region],
    episodes: int,
    seed: int = 0,
    rules: tuple[str, str] = DEFAULT_RULES,
    models: dict[str, ProbeConfig] | None = None,
    progress: bool = False,
) -> dict:
    """The whole check: record, split, fit, score. A plain dict (the JSON written)."""
    if episodes < 2:
        raise DLEError(f"--episodes: at least 2 (a seed to train on, one held out), got {episodes}")
    models = MODELS if models is None else models
    start = time.perf_counter()
    data = record(regions, rules, episodes, seed, progress)
    recorded = time.perf_counter() - start
    results = probe(data, seed, models)
    test = held_out(data.seeds, seed)
    y_test = data.label[test[data.episode]]
    return {
        "regions": [r.id for r in regions],
        "rules": list(rules),
        "seeds": [seed, seed + episodes - 1],
        "split": "by seed: first + 0, 2, ... train; first + 1, 3, ... held out",
        "interval": f"Wilson {int(100 * CI_LEVEL)} %, n = held-out episodes",
        "features": int(data.features.shape[1]),
        "episodes": {"train": int((~test).sum()), "held_out": int(test.sum())},
        "observations": {"train": int((~test[data.episode]).sum()), "held_out": len(y_test)},
        "majority_share": float(max(y_test.mean(), 1 - y_test.mean())),
        "models": {name: config.to_dict() for name, config in models.items()},
        "results": results,
        "seconds": {"record": recorded, "total": time.perf_counter() - start},
    }


def summary(found: dict) -> str:
    """One screen: the held-out accuracies per model and version."""
    a, b = found["regions"]
    rules = " and ".join(found["rules"])
    first, last = found["seeds"]
    lines = [
        f"check-context {a} vs {b}: rules {rules}, seeds {first}..{last} "
        f"(even offsets train, odd held out)",
        f"{found['observations']['train']} observations train, "
        f"{found['observations']['held_out']} held out ({found['episodes']['held_out']} "
        f"episodes); the majority region is {found['majority_share']:.1%} of the held out",
        "",
        f"| model | input | held-out accuracy | {found['interval']} | train | episode vote |",
        "|---|---|---|---|---|---|",
    ]
    for model, versions in found["results"].items():
        for version, s in versions.items():
            low, high = s["ci"]
            lines.append(
                f"| {model} | {version} | {s['accuracy']:.3f} | [{low:.3f}, {high:.3f}] "
                f"| {s['train_accuracy']:.3f} | {s['episode_vote']:.3f} |"
            )
    lines.append(
        f"\n(one observation each; episode vote: held-out episodes whose mean probability "
        f"names their region; {found['seconds']['total']:.0f} s, "
        f"{found['seconds']['record']:.0f} s of it driving)"
    )
    return "\n".join(lines)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "regions",
        nargs="+",
        metavar="PAIR_OR_REGION",
        help="a shipped pair (tjunction, tjunction_hidden) or two regions (names or folders)",
    )
    p.add_argument(
        "--episodes",
        type=cli_number(int, 2),
        default=40,
        help="seeds per region and rule, at least 2 (half train, half held out; default 40)",
    )
    p.add_argument("--seed", type=nonneg_int, default=0, help="first seed; episode k uses seed + k")
    add_rules_argument(p, "that drive", "the first region's manifest's 'rules', A B unless it says")
    p.add_argument(
        "--mlp",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="fit the MLP besides the logistic regression (default on)",
    )
    p.add_argument("--out", type=Path, help="write the result as JSON here")
    p.add_argument(
        "--progress",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="a progress bar (default on; --no-progress hides it)",
    )


def main(args: argparse.Namespace) -> int:
    regions = regions_given(args.regions)  # bad input fails before any episode
    rules = rules_named(args.rules or regions[0].rules)
    models = MODELS if args.mlp else {"logistic": LOGISTIC}
    found = check_context(regions, args.episodes, args.seed, rules, models, args.progress)
    print(summary(found))
    if args.out is not None:
        try:
            write_text_atomic(args.out, json.dumps(found, indent=2))
        except OSError as exc:
            raise DLEError(f"{args.out}: cannot write the result ({exc.strerror})") from None
    return 0
