"""One unit of a study's work, the same record for ``reproduce`` and ``scale``: what a
worker process trains and tests, or which scripted policies it runs. Frozen, so that the
plan a study made is the plan its workers (a process pool or Ray tasks) carry out."""

from __future__ import annotations

from dataclasses import dataclass

from dle_sumo.errors import DLEError


@dataclass(frozen=True)
class Job:
    kind: str  # "train": train (or resume) a run and test it; "scripted": the rules of a pair
    pair: str  # the region pair, or "n_s=<n>" in the scaling study
    regions: tuple[str, ...]  # the regions it is tested on
    dir: str  # its run folder (a scripted job: the pair's folder)
    test_episodes: int  # per region, on the test seeds
    policy: str = ""  # a train job: the study's name for it (``study/policies.py``)
    agent: str = ""  # the learner (``agents/factory.py``)
    variants: tuple[str, ...] = ()  # the extra tests its policy record asks for
    case_study: bool = False  # record the case-study episode
    train_regions: tuple[str, ...] = ()
    seed: int = 0
    steps: int = 0  # env steps of training
    eval_every: int = 0  # env steps between validation evaluations ...
    eval_episodes: int = 0  # ... of this many episodes per region ...
    select_episodes: int = 0  # ... this many in the second half, where the model is picked
    test_weights: str = "final"  # the saved policy tested: final (model.pt) or best (best.pt)
    n_s: int = 0  # the scaling study: its number of training regions
    held_out: tuple[str, ...] = ()  # the scaling study: tested regions no policy trained on

    def __post_init__(self):
        if self.kind not in ("train", "scripted"):
            raise DLEError(f"study job: kind '{self.kind}' is neither 'train' nor 'scripted'")
        if self.kind == "train" and not (self.policy and self.agent and self.train_regions):
            raise DLEError(f"study job {self.dir}: a train job needs a policy, agent and regions")
