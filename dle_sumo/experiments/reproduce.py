"""``dle-sumo reproduce``: the paper's study (Tables II-III, Figs. "Training Process" and
"Test results in a specific region") on the shipped region pairs.

Every policy of Table II (LM_1, LM_2, LM_12, GM, DLE) is trained on a pair's regions with
several seeds, in parallel processes (libsumo holds one simulation per process), then
tested on each region of the pair on fixed test seeds shared by all policies. DLE is
tested with local data and, to show what the data adds, without. A pair whose regions'
manifests say ``hidden_context`` (or ``--policies hidden``) gets the hidden set instead:
Table II's policies with LM_oracle and LM_hist, DLE also tested with the other region's
data, and the context-gap table (``study/gap.py``). Each finished run writes
``test.json``; an interrupted study reuses finished runs and resumes the others from
their checkpoints.

Output folder: ``<pair>/<policy>/seed_<k>/`` run directories, ``results.json``,
``results.md`` (the table), ``params.json`` (parameter count against n_s), and at the end
``figures/`` drawn by ``python analysis/make_figures.py <out>`` (``study/figures.py``).
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace
from pathlib import Path

from dle_sumo.agents.config import AgentConfig
from dle_sumo.agents.factory import make_agent
from dle_sumo.errors import writable_dir
from dle_sumo.experiments.common.flags import add_config_flags, config_from_args
from dle_sumo.experiments.study.execute import check_settings, clear_stale_temps, execute, timing
from dle_sumo.experiments.study.executors import check_executor, ran_on
from dle_sumo.experiments.study.figures import add_figure_flag, draw_figures
from dle_sumo.experiments.study.plan import (
    QUICK,
    StudyConfig,
    jobs_of,
    pair_regions,
    policy_set_name,
    study_policies,
    to_json,
    write,
)
from dle_sumo.experiments.study.policies import Policy, size_policies
from dle_sumo.experiments.study.runs import run_job
from dle_sumo.experiments.study.table import markdown, summarise
from dle_sumo.files.lock import FolderLock
from dle_sumo.files.paths import outside_regions
from dle_sumo.regions import shipped_pairs


def params_against_regions(policies: dict[str, Policy], max_regions: int = 8) -> dict:
    """Parameter counts of each learner of the study's ``policies`` for n_s =
    1..max_regions, by its ``Policy.model`` label (GM grows with n_s, DLE does not)."""
    learners = size_policies(policies)
    counts: dict[str, list[int]] = {"n_s": [], **{p.model: [] for p in learners}}
    for n in range(1, max_regions + 1):
        regions = [f"region_{i}" for i in range(n)]
        counts["n_s"].append(n)
        for p in learners:
            counts[p.model].append(make_agent(p.agent, AgentConfig(), regions).n_params())
    return counts


def reproduce(cfg: StudyConfig) -> dict:
    if not cfg.pairs:
        cfg = replace(cfg, pairs=tuple(shipped_pairs()))
    cfg = replace(cfg, policies=policy_set_name(cfg))  # as its settings and results record
    out = Path(cfg.out)
    out.mkdir(parents=True, exist_ok=True)
    with FolderLock(out, "study folder"):  # a second study on --out is refused
        jobs = jobs_of(cfg)
        clear_stale_temps(out, jobs)
        check_settings(out, cfg)
        start = time.perf_counter()
        results = execute(run_job, jobs, cfg, "study runs")
        summary = {**summarise(cfg, results), **timing(cfg, results, start)}
        write(out / "results.json", to_json(summary))
        write(out / "results.md", markdown(summary))
        write(out / "params.json", to_json(params_against_regions(study_policies(cfg))))
    return summary


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_config_flags(p, StudyConfig)
    add_figure_flag(p, "make_figures.py")


def main(args: argparse.Namespace) -> int:
    quick = bool(args.quick)
    cfg = config_from_args(args, StudyConfig(**(QUICK if quick else {}), quick=quick))
    if cfg.pairs == ("all",):  # the old spelling of the default: reproduce() fills them in
        cfg = replace(cfg, pairs=())
    if args.out is None:
        cfg = replace(cfg, out="results/quick" if quick else StudyConfig.out)
    check_executor(cfg.executor, cfg.address)
    for pair in cfg.pairs:
        pair_regions(pair)  # unknown pairs fail before any work starts
    writable_dir(cfg.out)  # a file or an unwritable place fails now, not after the runs
    outside_regions(cfg.out)
    summary = reproduce(cfg)
    # the quick preset's table is noise: its results only (under 60 lines), the rest in the file
    print(markdown(summary, brief=str(Path(cfg.out) / "results.md") if cfg.quick else None))
    where = ran_on(cfg.executor, summary["workers"])
    print(f"wall time {summary['wall_s']:.0f} s on {where}; "
          f"results in {cfg.out}", flush=True)  # fmt: skip
    print(draw_figures(cfg.out, "make_figures.py", not args.no_figures))
    return 0
