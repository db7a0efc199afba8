"""What the study runs: a policy set's policies (Table II's, or the hidden-style pairs'
with the context baselines) per region pair, seeds and budgets, as jobs; and how its
files are written (strict JSON, atomically)."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar

from dle_sumo.errors import Config, DLEError
from dle_sumo.experiments.study.executors import EXECUTORS
from dle_sumo.experiments.study.jobs import Job
from dle_sumo.experiments.study.policies import HIDDEN, STUDY, Policy
from dle_sumo.files.atomic import write_text_atomic
from dle_sumo.regions import MANIFEST, regions_of_pair

CASE_SEED = 3_000_000  # the case study's one fixed episode seed


# the policy sets a study runs, by name; a pair's manifests pick one (hidden_context)
POLICY_SETS = ("paper", "hidden")
TEST_WEIGHTS = ("final", "best")  # StudyConfig.test_weights: which saved policy is tested


@dataclass(frozen=True)
class StudyConfig(Config):
    """The full study's defaults; ``QUICK`` is the few-minutes preset."""

    pairs: tuple[str, ...] = ()  # region pairs to study, e.g. merge,tjunction; none: all
    seeds: int = 3  # training seeds per policy
    steps: int = 40_000  # env steps of training per run
    test_episodes: int = 100  # per policy, region and seed
    eval_every: int = 5_000  # env steps between training-curve / validation evaluations ...
    eval_episodes: int = 10  # ... of this many episodes per region (validation seeds) ...
    # the weights each run is tested with: "final" (the averaged policy at the end of
    # training), or "best" (best.pt: the best validation evaluation's, from half the run on)
    test_weights: str = "final"
    select_episodes: int = 0  # with "best": episodes per region of the selecting evaluations
    jobs: int = 0  # parallel processes; 0: one per CPU core
    executor: str = "pool"  # or "ray": each run a Ray task of one CPU (study/executors.py)
    address: str | None = None  # Ray: an existing cluster's address; none: a local Ray
    out: str = "results/study"  # results folder (results/quick with --quick)
    quick: bool = False  # the few-minutes preset (one seed, tiny budget: noise, not findings)
    # the policies: paper (Table II), hidden (Table II, LM_oracle, LM_hist, DLE also with
    # the other region's data; the context-gap table); auto: as the pairs' manifests say
    policies: str = "auto"

    RANGES: ClassVar[dict] = {
        "seeds": (1, None),
        "steps": (1, None),
        "test_episodes": (1, None),
        "eval_every": (1, None),
        "eval_episodes": (1, None),
        "select_episodes": (0, None),
        "jobs": (0, None),
    }
    ALIASES: ClassVar[dict] = {"pairs": ("--pair",), "test_episodes": ("--episodes",)}
    CHOICES: ClassVar[dict] = {
        "executor": EXECUTORS,
        "policies": ("auto", *POLICY_SETS),
        "test_weights": TEST_WEIGHTS,
    }
    # a study saved before: Table II's policies, tested with best.pt
    OLD_VALUES: ClassVar[dict] = {"policies": "paper", "test_weights": "best"}
    WHERE: ClassVar[str] = "study config"

    def __post_init__(self):
        super().__post_init__()
        if self.test_weights == "final" and self.select_episodes:
            raise DLEError(
                f"{self.WHERE}: select_episodes {self.select_episodes} picks best.pt, which "
                "test_weights 'final' does not test; give --test-weights best or drop it"
            )


QUICK: dict[str, Any] = {
    "seeds": 1,
    "steps": 3_000,
    "test_episodes": 10,
    "eval_every": 1_000,
    "eval_episodes": 3,
}


def pair_regions(pair: str) -> list[str]:
    regions = [r.id for r in regions_of_pair(pair)]
    if len(regions) != 2:
        raise DLEError(f"pair '{pair}' has {len(regions)} shipped regions; the study needs two")
    return regions


def policy_set_name(cfg: StudyConfig) -> str:
    """The study's policy set: as given, else (auto) the one its pairs' manifests ask for
    (``hidden_context``: the hidden set); pairs that ask for different sets are refused."""
    if cfg.policies != "auto":
        return cfg.policies
    asked: dict[str, list[str]] = {}
    for pair in cfg.pairs:
        for region in regions_of_pair(pair):
            name = "hidden" if region.hidden_context else "paper"
            asked.setdefault(name, []).append(str(region.folder / MANIFEST))
    if len(asked) > 1:
        named = "; ".join(f"{name}: {', '.join(files)}" for name, files in asked.items())
        raise DLEError(
            f"pairs {','.join(cfg.pairs)}: their manifests' hidden_context ask for different "
            f"policy sets ({named}); study them apart or give --policies"
        )
    return next(iter(asked), "paper")


def study_policies(cfg: StudyConfig) -> dict[str, Policy]:
    """The registry of the study's policy set (``policies.py``), in table order."""
    return {"paper": STUDY, "hidden": HIDDEN}[policy_set_name(cfg)]


def jobs_of(cfg: StudyConfig) -> list[Job]:
    policies = study_policies(cfg)
    jobs: list[Job] = []
    for pair in cfg.pairs:
        regions = tuple(pair_regions(pair))
        for policy in policies.values():
            for seed in range(cfg.seeds):
                jobs.append(
                    Job(
                        kind="train",
                        pair=pair,
                        regions=regions,
                        policy=policy.name,
                        agent=policy.agent,
                        variants=policy.variants,
                        case_study=policy.case_study,
                        train_regions=tuple(regions[i] for i in policy.trains_on),
                        seed=seed,
                        dir=str(Path(cfg.out) / pair / policy.name / f"seed_{seed}"),
                        steps=cfg.steps,
                        test_episodes=cfg.test_episodes,
                        eval_every=cfg.eval_every,
                        eval_episodes=cfg.eval_episodes,
                        select_episodes=cfg.select_episodes,
                        test_weights=cfg.test_weights,
                    )
                )
    # the slowest runs (several regions, bigger models) first: better packing on few cores
    jobs = sorted(jobs, key=lambda j: (-len(j.train_regions), policies[j.policy].plain))
    for pair in cfg.pairs:  # the scripted policies: no training, 400 episodes a pair
        jobs.append(
            Job(
                kind="scripted",
                pair=pair,
                regions=tuple(pair_regions(pair)),
                dir=str(Path(cfg.out) / pair),
                test_episodes=cfg.test_episodes,
            )
        )
    return jobs


def to_json(data) -> str:
    """Strict JSON: NaN (a one-seed interval has no width) is written as null."""

    def clean(x):
        if isinstance(x, float) and x != x:
            return None
        if isinstance(x, dict):
            return {k: clean(v) for k, v in x.items()}
        if isinstance(x, list | tuple):
            return [clean(v) for v in x]
        return x

    return json.dumps(clean(data), indent=2, allow_nan=False)


def write(path: Path, text: str) -> None:
    write_text_atomic(path, text)
