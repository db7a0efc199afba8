"""What the scaling study runs: DLE, GM and LM_all on n_s generated regions of one family
for each n_s, an own-region LM per held-out region (the zero-shot reference), and how one
such job trains and tests.

The regions are ``make-regions`` output (``<out>/regions``): the first max(n_s) train,
the last ``held_out`` are seen by no policy but their own-region LM. Each n_s trains on
the first n_s regions, so a larger n_s adds regions to a smaller one's. On a family with
a latent field (``Family.latent``: a continuum of regions) the held-out regions get
``held_out_latent`` as its values, and LM_oracle, told each region's true parameter,
trains beside the others.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar

from dle_sumo.errors import Config, DLEError, check_fields
from dle_sumo.experiments.evaluate import evaluate
from dle_sumo.experiments.make_regions import GenerateConfig, latent_values
from dle_sumo.experiments.study.executors import EXECUTORS
from dle_sumo.experiments.study.jobs import Job
from dle_sumo.experiments.study.plan import to_json, write
from dle_sumo.experiments.study.policies import SCALE, Policy, learners, the_reference
from dle_sumo.experiments.study.runs import (
    curve_end,
    finished,
    job_env,
    run_scripted,
    summary,
    swapped,
    train_run,
)
from dle_sumo.regions.registry import FAMILIES


@dataclass(frozen=True)
class ScaleConfig(Config):
    """The scaling study's defaults (about an hour on 2 cores); ``SCALE_QUICK`` is tiny."""

    family: str = "merge"  # region family (make-regions --family)
    n_s: tuple[int, ...] = (2, 4, 8)  # numbers of training regions
    held_out: int = 2  # regions no policy trains on (zero-shot)
    # the held-out regions' values of the family's latent field, one per held-out region
    # (a family with a latent field only; tjunction_hidden trains on 0-0.6)
    held_out_latent: tuple[float, ...] = (0.3, 0.9)
    region_seed: int = 0  # make-regions --seed
    seeds: int = 3  # training seeds per policy and n_s
    steps: int = 15_000  # env steps of training with one region ...
    steps_per_doubling: int = 10_000  # ... plus this per doubling of the regions
    test_episodes: int = 50  # per policy, region and seed (test seeds)
    eval_every: int = 5_000  # env steps between validation evaluations ...
    eval_budget: int = 40  # ... of this many episodes, split over the training regions ...
    min_eval_episodes: int = 5  # ... but at least this many per region
    check_episodes: int = 50  # scripted ranking: episodes per policy and region
    collect_runs: int = 8  # local data of each region: seeded SUMO runs ...
    collect_seconds: float = 900.0  # ... of this many simulated seconds
    jobs: int = 0  # parallel processes; 0: one per CPU core
    executor: str = "pool"  # or "ray" (experiments/study/executors.py)
    address: str | None = None  # Ray: an existing cluster's address; none: a local Ray
    out: str = "results/scale"  # results folder (results/scale_quick with --quick)
    quick: bool = False  # the tiny preset (noise, not findings)

    RANGES: ClassVar[dict] = {
        "n_s": (1, 64),
        "held_out": (1, 16),
        "held_out_latent": (None, None),  # finite; the family's bounds: latent_values
        "region_seed": (0, None),
        "seeds": (1, None),
        "steps": (1, None),
        "steps_per_doubling": (0, None),
        "test_episodes": (1, None),
        "eval_every": (1, None),
        "eval_budget": (1, None),
        "min_eval_episodes": (1, None),
        "check_episodes": (0, None),
        "collect_runs": (1, None),
        "collect_seconds": (1.0, None),
        "jobs": (0, None),
    }
    CHOICES: ClassVar[dict] = {"executor": EXECUTORS, "family": FAMILIES}
    OLD_VALUES: ClassVar[dict] = {"held_out_latent": (0.3, 0.9)}  # a merge study: unused
    WHERE: ClassVar[str] = "scale study config"

    def __post_init__(self):
        check_fields(self, self.WHERE)
        if not self.n_s:
            raise DLEError("scale study config: n_s needs at least one number of regions")
        if len(set(self.n_s)) != len(self.n_s):
            raise DLEError(f"scale study config: n_s = {self.n_s} repeats a value")
        where = f"{self.WHERE}: held_out_latent"
        if FAMILIES[self.family].latent is None:
            if self.held_out_latent != self.OLD_VALUES["held_out_latent"]:
                raise DLEError(
                    f"{where} = {self.held_out_latent}: family {self.family} has no latent "
                    "field to pin (only a family with Family.latent has)"
                )
        else:
            latent_values(self.family, self.held_out_latent, where)
            if len(self.held_out_latent) != self.held_out:
                raise DLEError(
                    f"{where} = {self.held_out_latent} needs one value per held-out region "
                    f"(held_out = {self.held_out})"
                )

    @property
    def latent_last(self) -> tuple[float, ...]:
        """make-regions' ``latent_last``: the held-out values on a latent family, else none."""
        return self.held_out_latent if FAMILIES[self.family].latent is not None else ()


SCALE_QUICK: dict[str, Any] = {
    "n_s": (1, 2),
    "held_out": 2,
    "seeds": 1,
    "steps": 300,
    "steps_per_doubling": 100,
    "test_episodes": 2,
    "eval_every": 200,
    "eval_budget": 2,
    "min_eval_episodes": 1,
    "check_episodes": 2,
    "collect_runs": 1,
    "collect_seconds": 60.0,
}


def steps_for(cfg: ScaleConfig, n: int) -> int:
    """The budget grows with log2(n_s): more regions, more to learn, but they share a road."""
    return cfg.steps + round(cfg.steps_per_doubling * math.log2(n))


def eval_episodes_for(cfg: ScaleConfig, n: int) -> int:
    return max(cfg.min_eval_episodes, cfg.eval_budget // n)


def region_folders(cfg: ScaleConfig) -> tuple[list[str], list[str]]:
    """(training regions, held-out regions): folders under ``<out>/regions``."""
    ids = GenerateConfig(cfg.family, max(cfg.n_s) + cfg.held_out, cfg.region_seed).ids
    folders = [str(Path(cfg.out) / "regions" / i) for i in ids]
    return folders[: max(cfg.n_s)], folders[max(cfg.n_s) :]


def scale_learners(family: str) -> list[Policy]:
    """The policies trained on the training regions of a family's study: LM_oracle (told
    the true parameter) only where the family has a latent field to tell."""
    latent = FAMILIES[family].latent is not None
    return [p for p in learners(SCALE) if latent or p.context != "latent"]


def jobs_of_scale(cfg: ScaleConfig) -> list[Job]:
    train, held = region_folders(cfg)
    jobs = []

    def job(policy: Policy, n, train_regions, tested, where, seed) -> Job:
        return Job(
            kind="train",
            pair=f"n_s={n}",
            n_s=n,
            policy=policy.name,
            agent=policy.agent,
            variants=policy.variants,
            train_regions=tuple(train_regions),
            regions=tuple(tested),
            held_out=tuple(r for r in tested if r in held),
            seed=seed,
            dir=str(Path(cfg.out) / where / policy.name / f"seed_{seed}"),
            steps=steps_for(cfg, n),
            test_episodes=cfg.test_episodes,
            eval_every=cfg.eval_every,
            eval_episodes=eval_episodes_for(cfg, n),
        )

    for n in sorted(cfg.n_s, reverse=True):  # the longest runs first: better packing
        for policy in scale_learners(cfg.family):
            for seed in range(cfg.seeds):
                jobs.append(job(policy, n, train[:n], train[:n] + held, f"n_s_{n}", seed))
    own = the_reference(SCALE, "own")  # trained on each held-out region alone
    for h in held:
        for seed in range(cfg.seeds):
            jobs.append(job(own, 1, [h], [h], f"own/{Path(h).name}", seed))
    for g in train + held:  # the rules and a parked car on the test seeds: D's two ends
        where = str(Path(cfg.out) / "scripted" / Path(g).name)
        jobs.append(Job("scripted", Path(g).name, (g,), where, cfg.test_episodes))
    return jobs


def run_scale_job(job: Job) -> dict:
    """Trains (or resumes) one run and tests it on its training and held-out regions;
    a policy that uses local data also with none and with the held-out regions' swapped
    (its variants). A scripted job: the region check's rules and the parked car."""
    if job.kind == "scripted":
        return run_scripted(job)
    run_dir = Path(job.dir)
    done = finished(run_dir / "test.json")
    if done is not None:
        return done
    start = time.perf_counter()
    env = job_env(job)
    try:
        train_run(job, run_dir, env)
        tests = _scale_tests(job, run_dir, env)
    finally:
        env.close()
    result = {
        "pair": job.pair,
        "n_s": job.n_s,
        "policy": job.policy,
        "agent": job.agent,
        "train_regions": list(job.train_regions),
        "seed": job.seed,
        "steps": job.steps,
        "held_out": list(job.held_out),
        "params": tests["default"]["params"],
        "best_step": tests["default"]["trained_steps"],
        "wall_s": time.perf_counter() - start,
        "tests": {
            name: {r: summary(v) for r, v in t["regions"].items()} for name, t in tests.items()
        },
        "curve": curve_end(run_dir / "evals.jsonl"),
    }
    write(run_dir / "test.json", to_json(result))
    return result


def _scale_tests(job: Job, run_dir: Path, env) -> dict[str, dict]:
    def test(regions, **kw) -> dict:
        return evaluate(run_dir, regions, job.test_episodes, env=env, **kw)

    held = list(job.held_out)
    tests = {"default": test(list(job.regions))}
    if "nolocal" in job.variants and held:
        tests["nolocal"] = test(held, local=False)
    if "swapped" in job.variants and swapped(held):
        tests["swapped"] = test(held, local=True, local_from=swapped(held))
    return tests
