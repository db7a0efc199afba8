"""Where a study's runs execute: a process pool on this machine, or Ray tasks (one CPU
each) on a Ray cluster or a local Ray instance.

Both take the job list and a job function and yield each job's result as it finishes;
the caller (``reproduce``, later the scaling study) owns what the results mean, and the
job function owns resumption (a finished run's ``test.json`` is reused, an unfinished one
resumes from its checkpoint), so the executor changes where runs happen, not what they
give. Each run is a fresh process's worth of state: libsumo holds one simulation per
process, and a worker runs one job at a time.

Ray is optional (``pip install -e ".[ray]"`` with the constraints file) and imported only
when the Ray executor is used.
"""

from __future__ import annotations

import os
import threading
import time
from collections.abc import Callable, Generator
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import replace
from multiprocessing import get_context
from pathlib import Path
from typing import Any

from dle_sumo.errors import DLEError
from dle_sumo.experiments.study.jobs import Job

EXECUTORS = ("pool", "ray")
RAY_INSTALL = 'pip install -c constraints.txt -e ".[ray]"'


def run_jobs(
    fn: Callable[[Any], dict],
    jobs: list[Any],  # Job records (study/jobs.py), or any picklable payload,
    executor: str = "pool",
    workers: int = 0,
    address: str | None = None,
) -> Generator[dict, None, None]:
    """Runs ``fn(job)`` for every job, yielding results in the order they finish.

    ``workers``: parallel processes for the pool (0: one per core), or the CPUs of a
    local Ray instance (0: all); ignored when joining a cluster at ``address``. Closing
    the generator early (an error, Ctrl-C) cancels the jobs not yet finished.
    """
    if executor == "pool":
        if address is not None:
            raise DLEError("--address needs --executor ray")
        return _pool(fn, jobs, workers or os.cpu_count() or 1)
    if executor == "ray":
        return _ray(fn, jobs, workers, address)
    raise DLEError(f"--executor: unknown executor '{executor}' (choose from pool, ray)")


def _pool(fn, jobs: list[Any], workers: int) -> Generator[dict, None, None]:
    pool = ProcessPoolExecutor(
        max_workers=workers,
        mp_context=get_context("spawn"),
        initializer=exit_with_parent,
        initargs=(os.getpid(),),
    )
    try:
        futures = [pool.submit(fn, job) for job in jobs]
        for future in as_completed(futures):
            yield future.result()
    finally:  # a failed or interrupted run stops the study, not after the whole queue
        pool.shutdown(wait=True, cancel_futures=True)


def check_executor(executor: str, address: str | None) -> None:
    """A study's executor settings, checked before any work: Ray not installed, or an
    address without Ray, fails in one line now rather than after the setup."""
    if executor == "ray":
        import_ray()
    elif address:
        raise DLEError("--address needs --executor ray")


def import_ray():
    try:
        import ray
    except ImportError:
        ray = None
    if not hasattr(ray, "remote"):  # absent, or a stray folder named ray (Ray's /tmp/ray)
        raise DLEError(f"--executor ray: Ray is not installed ({RAY_INSTALL})")
    return ray


def _ray(fn, jobs: list[Any], workers: int, address: str | None) -> Generator[dict, None, None]:
    ray = import_ray()
    started = not ray.is_initialized()
    if started:
        kwargs = {"address": address} if address else {"num_cpus": workers or None}
        try:
            ray.init(**kwargs, include_dashboard=False, log_to_driver=False)
        except ConnectionError as exc:  # no cluster at the address
            raise DLEError(f"--address {address}: {str(exc).splitlines()[0]}") from None
    # one CPU per run; a run that fails is not retried (its error stops the study, as
    # with the pool); a worker that dies with its node is, and resumes from its checkpoint
    task = ray.remote(num_cpus=1, max_retries=3, retry_exceptions=False)(fn)
    pending = [task.remote(_absolute(job)) for job in jobs]
    try:
        while pending:
            done, pending = ray.wait(pending, num_returns=1)
            try:
                yield ray.get(done[0])
            except ray.exceptions.RayTaskError as exc:
                if isinstance(exc.cause, DLEError):  # a run's one-line error stays one line
                    raise exc.cause from None
                raise
    finally:
        for ref in pending:
            ray.cancel(ref, force=True)
        if started:
            ray.shutdown()


def _absolute(job):
    """A Ray worker does not run in the driver's folder: run directories and region
    folders go as absolute paths (on a cluster, a folder every node mounts at the same
    place); shipped region names stay names."""
    if not isinstance(job, Job):
        return job

    def folders(regions: tuple[str, ...]) -> tuple[str, ...]:
        return tuple(str(Path(r).absolute()) if Path(r).is_dir() else r for r in regions)

    return replace(
        job,
        dir=str(Path(job.dir).absolute()),
        regions=folders(job.regions),
        train_regions=folders(job.train_regions),
        held_out=folders(job.held_out),
    )


def exit_with_parent(parent: int, every: float = 1.0) -> None:
    """A pool worker's initializer: a daemon thread ends the worker once its parent is
    gone. A killed ``reproduce`` would otherwise leave its workers running the queue, then
    idling forever (they hold the queue's pipe open themselves, so they never see EOF).
    The worker's warm-state folder is reaped by the next session (its pid is dead)."""

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(every)
        os._exit(1)

    threading.Thread(target=watch, name="exit-with-parent", daemon=True).start()


def ran_on(executor: str, workers: int | None) -> str:
    """Where a study's runs went, for its closing line."""
    if executor == "ray":
        return "Ray"
    return f"{workers} process{'' if workers == 1 else 'es'}"
