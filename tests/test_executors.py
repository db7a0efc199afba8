"""The study's executors: the process pool and Ray give the same results and table."""

import copy
import importlib.util
import shutil
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import pytest

from dle_sumo.errors import DLEError
from dle_sumo.experiments.reproduce import QUICK, StudyConfig, reproduce
from dle_sumo.experiments.study.executors import run_jobs
from dle_sumo.experiments.study.jobs import Job
from dle_sumo.experiments.study.runs import run_job

HAS_RAY = importlib.util.find_spec("ray") is not None
needs_ray = pytest.mark.skipif(not HAS_RAY, reason='Ray is not installed (the "ray" extra)')
JOBS = [{"n": i, "dir": f"runs/{i}"} for i in range(5)]


def test_pool_yields_every_result():
    results = list(run_jobs(copy.copy, JOBS, "pool", workers=2))
    assert sorted(results, key=lambda r: r["n"]) == JOBS


def test_address_needs_the_ray_executor():
    with pytest.raises(DLEError, match="--address needs --executor ray"):
        run_jobs(copy.copy, JOBS, "pool", address="10.0.0.1:6379")


@pytest.mark.skipif(HAS_RAY, reason="Ray is installed here")
def test_ray_executor_without_ray_fails_in_one_line(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "dle_sumo.cli", "reproduce", "--quick", "--executor", "ray"],
        cwd=tmp_path, capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert proc.returncode != 0
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and 'pip install -c constraints.txt -e ".[ray]"' in lines[0], lines
    assert not (tmp_path / "results").exists()  # nothing started


@needs_ray
def test_ray_yields_every_result_and_a_runs_error_as_one_line(tmp_path):
    results = list(run_jobs(copy.copy, JOBS, "ray", workers=2))
    assert sorted(results, key=lambda r: r["n"]) == JOBS
    bad = Job("scripted", "p", ("no_such_region",), str(tmp_path), test_episodes=1)
    with pytest.raises(DLEError, match="no_such_region") as excinfo:
        list(run_jobs(run_job, [bad], "ray", workers=1))
    assert "\n" not in str(excinfo.value)


TINY = dict(pairs=("merge",), seeds=1, steps=300, test_episodes=2, eval_every=150,
            eval_episodes=1, jobs=2)  # fmt: skip


@pytest.fixture(scope="module")
def pool_study(tmp_path_factory):
    cfg = StudyConfig(**TINY, out=str(tmp_path_factory.mktemp("pool")))
    reproduce(cfg)
    return Path(cfg.out)


@pytest.mark.slow
@needs_ray
def test_ray_resumes_a_pool_study_to_the_same_table(pool_study, tmp_path):
    # a study made by the pool, two of its runs undone (their tests lost, their final
    # checkpoints kept): Ray resumes them and writes the same table
    shutil.copytree(pool_study, tmp_path / "ray")
    for run in ("LM_1", "DLE"):
        (tmp_path / "ray" / "merge" / run / "seed_0" / "test.json").unlink()
    summary = reproduce(StudyConfig(**TINY, out=str(tmp_path / "ray"), executor="ray"))
    assert summary["executor"] == "ray"
    for name in ("results.md", "params.json"):
        assert (tmp_path / "ray" / name).read_text() == (pool_study / name).read_text()


@pytest.mark.slow
@needs_ray
def test_a_study_on_an_existing_ray_cluster_writes_the_pools_table(pool_study, tmp_path):
    from ray.cluster_utils import Cluster  # a head node of this test's own, 2 CPUs

    cluster = Cluster(initialize_head=True, head_node_args={"num_cpus": 2})
    try:
        cfg = StudyConfig(**TINY, out=str(tmp_path), executor="ray", address=cluster.address)
        reproduce(cfg)
    finally:
        cluster.shutdown()
    assert (tmp_path / "results.md").read_text() == (pool_study / "results.md").read_text()


@pytest.mark.slow
@needs_ray
def test_quick_preset_on_a_local_ray_of_two_cpus_writes_the_pools_table(tmp_path):
    tables = {}
    for executor in ("pool", "ray"):
        cfg = StudyConfig(**QUICK, quick=True, jobs=2, out=str(tmp_path / executor))
        reproduce(replace(cfg, executor=executor))
        tables[executor] = (tmp_path / executor / "results.md").read_text()
    assert tables["ray"] == tables["pool"]


def test_ray_jobs_carry_absolute_folders_and_shipped_names(tmp_path, monkeypatch):
    from dle_sumo.experiments.study.executors import _absolute

    (tmp_path / "regions" / "r0").mkdir(parents=True)
    monkeypatch.chdir(tmp_path)
    job = Job("train", "p", ("regions/r0", "merge_1"), "out/run", 1, policy="LM_1", agent="lm",
              train_regions=("merge_1",))  # fmt: skip
    sent = _absolute(job)
    assert sent.dir == str(tmp_path / "out" / "run")
    assert sent.regions == (str(tmp_path / "regions" / "r0"), "merge_1")
    assert sent.train_regions == ("merge_1",) and job.regions[0] == "regions/r0"
