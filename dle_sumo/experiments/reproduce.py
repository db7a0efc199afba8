"""``dle-sumo reproduce``: the paper's study (Tables II-III, Figs. "Training Process" and
"Test results in a specific region") on the shipped region pairs.

Every policy of Table II (LM_1, LM_2, LM_12, GM, DLE) is trained on a pair's regions with
several seeds, in parallel processes (libsumo holds one simulation per process), then
tested on each region of the pair on fixed test seeds shared by all policies. DLE is
tested with local data and, to show what the data adds, without. Each finished run
writes ``test.json``; an interrupted study reuses finished runs and resumes the others
from their checkpoints.

Output folder: ``<pair>/<policy>/seed_<k>/`` run directories, ``results.json``,
``results.md`` (the table), ``params.json`` (parameter count against n_s), and at the end
``figures/`` drawn by ``python analysis/make_figures.py <out>`` (``draw_figures``).
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import subprocess
import sys
import time
from dataclasses import asdict, replace
from pathlib import Path

from dle_sumo.errors import DLEError, writable_dir
from dle_sumo.experiments.executors import check_executor, ran_on, run_jobs
from dle_sumo.experiments.flags import add_config_flags, config_from_args
from dle_sumo.experiments.study.plan import (
    QUICK,
    StudyConfig,
    jobs_of,
    pair_regions,
    to_json,
    write,
)
from dle_sumo.experiments.study.policies import STUDY, size_policies
from dle_sumo.experiments.study.runs import run_job
from dle_sumo.experiments.study.table import markdown, summarise
from dle_sumo.files.lock import FolderLock
from dle_sumo.files.paths import outside_regions


def params_against_regions(max_regions: int = 8) -> dict:
    """Parameter counts of each learner of the study for n_s = 1..max_regions, by its
    ``Policy.model`` label (GM grows with n_s, DLE does not)."""
    from dle_sumo.agents.config import AgentConfig
    from dle_sumo.agents.factory import make_agent

    policies = size_policies(STUDY)
    counts: dict[str, list[int]] = {"n_s": [], **{p.model: [] for p in policies}}
    for n in range(1, max_regions + 1):
        regions = [f"region_{i}" for i in range(n)]
        counts["n_s"].append(n)
        for p in policies:
            counts[p.model].append(make_agent(p.agent, AgentConfig(), regions).n_params())
    return counts


def reproduce(cfg: StudyConfig) -> dict:
    if not cfg.pairs:
        from dle_sumo.regions import shipped_pairs

        cfg = replace(cfg, pairs=tuple(shipped_pairs()))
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
        write(out / "params.json", to_json(params_against_regions()))
    return summary


def execute(fn, jobs: list[dict], cfg, desc: str) -> list[dict]:
    """Every job through ``cfg.executor`` with a progress bar; the results."""
    from tqdm import tqdm

    results = []
    bar = tqdm(total=len(jobs), desc=desc, unit="run")
    runs = run_jobs(fn, jobs, cfg.executor, cfg.jobs, cfg.address)
    try:
        for result in runs:
            results.append(result)
            seed = f" seed {result['seed']}" if "seed" in result else ""
            bar.set_postfix_str(f"{result['pair']} {result['policy']}{seed}")
            bar.update()
    finally:  # a failed or interrupted run stops the study, not after the whole queue
        runs.close()
        bar.close()
    return results


def timing(cfg, results: list[dict], start: float) -> dict:
    workers = cfg.jobs or os.cpu_count() or 1
    return {
        "wall_s": time.perf_counter() - start,  # this invocation (reused runs are free)
        "workers": workers if cfg.executor == "pool" else None,  # Ray: the cluster's
        "executor": cfg.executor,
        "run_seconds_total": sum(r["wall_s"] for r in results),  # what the runs took
    }


# what a study writes atomically (older versions' temporaries were NAME.tmp)
STUDY_FILES = (
    "results.json",
    "results.md",
    "params.json",
    "study.json",
    "test.json",
    "scripted.json",
    "case_study.json",
)


def clear_stale_temps(out: Path, jobs: list[dict]) -> None:
    """The temporaries of writes a killed study cut short, in the folders it writes."""
    from dle_sumo.files.atomic import remove_stale_temps

    for folder in {out, *(Path(job["dir"]) for job in jobs)}:
        remove_stale_temps(folder, STUDY_FILES)


def check_settings(out: Path, cfg) -> None:
    """An interrupted study resumes only with the settings it was started with."""
    from dle_sumo.agents.config import AgentConfig
    from dle_sumo.env.config import EnvConfig, differences

    settings = out / "study.json"
    where = ("jobs", "pairs", "out", "executor", "address")  # where runs go, not what they are
    mine = json.loads(json.dumps({k: v for k, v in asdict(cfg).items() if k not in where}))
    mine["agent_config"] = AgentConfig().to_dict()  # the learners' defaults the runs use
    mine["env_config"] = json.loads(json.dumps(EnvConfig().to_dict()))  # and the env's
    if settings.is_file():
        try:
            theirs = json.loads(settings.read_text())
        except json.JSONDecodeError as exc:
            raise DLEError(
                f"{settings}: malformed ({exc}); delete it or use another --out"
            ) from None
        diff = ", ".join(differences(theirs, mine)) if isinstance(theirs, dict) else "?"
        if diff:
            raise DLEError(
                f"{out}: holds a study made with other settings ({diff}); "
                "use another --out or delete it"
            )
    else:
        write(settings, json.dumps(mine, indent=2))


# The figure scripts, in a clone of the repository (a wheel does not ship them)
ANALYSIS = Path(__file__).resolve().parents[2] / "analysis"


def draw_figures(out: str, script: str, draw: bool = True) -> str:
    """Runs ``python analysis/SCRIPT OUT``, the very command a reader would, so the figures
    a study draws and the ones redrawn by hand are the same code; returns the last line
    to print: where the figures went, or why none were drawn, with the command either way."""
    path = ANALYSIS / script
    shown = path.relative_to(Path.cwd()) if path.is_relative_to(Path.cwd()) else path
    command = f"python {shown} {shlex.quote(out)}"
    if not draw or not path.is_file():
        why = f"no {path}: it comes with a clone" if draw else "--no-figures"
        return f"figures not drawn ({why}); draw them with: {command}"
    print(f"drawing the figures: {command}", file=sys.stderr, flush=True)
    # its messages shown as they come, on stderr (fd 2): stdout holds the table and summary
    done = subprocess.run([sys.executable, str(path), out], stdout=2)
    if done.returncode != 0:
        raise DLEError(
            f"{command} failed (exit {done.returncode}, its message above); the study's "
            f"results are in {out}"
        )
    return f"figures in {Path(out) / 'figures'} (redraw: {command})"


FIGURES_EPILOG = (
    "At the end the figures are drawn into OUT/figures by 'python analysis/{script} OUT' "
    "(the same script redraws them without training; --no-figures skips it)."
)


def add_figure_flag(p: argparse.ArgumentParser, script: str) -> None:
    p.add_argument("--no-figures", action="store_true", help=f"do not run analysis/{script}")
    p.epilog = FIGURES_EPILOG.format(script=script)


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
