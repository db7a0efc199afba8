"""How a study (``reproduce`` or ``scale``) carries out its jobs: through an executor with
a progress bar, timed, in a folder whose stale temporaries are cleared and whose settings
must match the ones it was started with."""

from __future__ import annotations

import json
import os
import time
from dataclasses import asdict
from pathlib import Path

from tqdm import tqdm

from dle_sumo.agents.config import AgentConfig
from dle_sumo.env.config import EnvConfig, differences
from dle_sumo.errors import DLEError
from dle_sumo.experiments.study.executors import run_jobs
from dle_sumo.experiments.study.jobs import Job
from dle_sumo.experiments.study.plan import write
from dle_sumo.files.atomic import remove_stale_temps


def execute(fn, jobs: list[Job], cfg, desc: str) -> list[dict]:
    """Every job through ``cfg.executor`` with a progress bar; the results."""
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


def clear_stale_temps(out: Path, jobs: list[Job]) -> None:
    """The temporaries of writes a killed study cut short, in the folders it writes."""
    for folder in {out, *(Path(job.dir) for job in jobs)}:
        remove_stale_temps(folder, STUDY_FILES)


def check_settings(out: Path, cfg) -> None:
    """An interrupted study resumes only with the settings it was started with."""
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
