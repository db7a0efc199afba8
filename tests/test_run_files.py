"""Run folders from strangers: checkpoints that would run code, files that disagree, two
writers at once, and the temporaries a kill leaves (issue 25)."""

from __future__ import annotations

import dataclasses
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch
from fakes import FakeDLEEnv

from dle_sumo.agents import checkpoint as ckpt
from dle_sumo.agents.config import AgentConfig
from dle_sumo.errors import DLEError
from dle_sumo.experiments.evaluate import evaluate, load_policy
from dle_sumo.experiments.train import TrainConfig, train
from dle_sumo.files.atomic import remove_stale_temps, temp_path
from dle_sumo.files.lock import LOCK_FILE, claim

torch.set_num_threads(1)
REGIONS = ("fake_1", "fake_2")


def config(out: Path, agent: str, steps: int = 200) -> TrainConfig:
    return TrainConfig(
        agent=agent,
        regions=REGIONS,
        steps=steps,
        out=str(out),
        seed=1,
        eval_every=100,
        eval_episodes=1,
        checkpoint_every=100,
        progress=False,
        agent_config=AgentConfig(learning_starts=50, buffer_size=500, batch_size=8),
    )


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> dict[str, Path]:
    """A finished LM and GM run, and an LM run stopped at its first checkpoint."""
    root = tmp_path_factory.mktemp("runs")
    out = {}
    for agent in ("lm", "gm"):
        out[agent] = train(config(root / agent, agent), env=FakeDLEEnv(list(REGIONS)))
    train(config(root / "cut", "lm"), env=FakeDLEEnv(list(REGIONS)), stop_after_steps=100)
    out["cut"] = root / "cut"
    return out


def copy(run: Path, tmp_path: Path) -> Path:
    return Path(shutil.copytree(run, tmp_path / run.name))


def edit_config(run: Path, change) -> TrainConfig:
    """config.json edited by ``change(dict)``; the config a resume would read from it."""
    data = json.loads((run / "config.json").read_text())
    change(data)
    (run / "config.json").write_text(json.dumps(data))
    return dataclasses.replace(TrainConfig.from_dict(data), out=str(run))


def one_line(err) -> str:
    message = str(err.value)
    assert "\n" not in message
    return message


class Command:
    """What a hostile pickle holds: loading it would run ``touch MARKER``."""

    def __init__(self, marker: Path):
        self.marker = marker

    def __reduce__(self):
        return (os.system, (f"touch {self.marker}",))


# -- loading runs no code ----------------------------------------------------------------
def test_a_checkpoint_holding_a_command_is_refused_and_never_runs_it(runs, tmp_path):
    run = copy(runs["cut"], tmp_path)
    marker = tmp_path / "MARKER"
    torch.save({"loop": {}, "hook": Command(marker)}, run / "checkpoint.pt")
    torch.save({"policy": Command(marker)}, run / "best.pt")
    with pytest.raises(DLEError, match=r"checkpoint.pt: refused: .*system.* run as code") as err:
        train(config(run, "lm"), env=FakeDLEEnv(list(REGIONS)), resume=True)
    one_line(err)
    with pytest.raises(DLEError, match=r"best.pt: refused: it holds a pickled .*system"):
        load_policy(run)
    assert not marker.exists()


def test_a_checkpoint_of_pickled_numpy_is_named_an_older_dle_sumos(tmp_path):
    path = tmp_path / "checkpoint.pt"
    torch.save({"loop": {}, "agent": {"buffer": {"action": np.zeros(3)}}}, path)
    with pytest.raises(DLEError, match=r"written by an older dle-sumo .* cannot be loaded safely"):
        ckpt.load(path)


def test_a_checkpoint_holds_tensors_and_plain_data_only(runs):
    state = torch.load(runs["cut"] / "checkpoint.pt", weights_only=True)  # raises otherwise
    buffer = state["agent"]["learner"]["buffer"]
    slots = [v for k, v in buffer.items() if k not in ("head", "written", "started")]
    assert all(torch.is_tensor(v) for v in slots if not isinstance(v, float))
    assert buffer["obs/vehicles"].shape[0] == buffer["action"].shape[0] > 0
    assert isinstance(state["numpy_rng"]["state"]["state"], int)
    assert state["config"]["agent"] == "lm"


# -- files that disagree ---------------------------------------------------------------------
@pytest.mark.parametrize(
    ("change", "field"),
    [
        (lambda d: d["agent_config"].update(lr=2e-3), r"agent_config.lr=0.001 \(now 0.002\)"),
        (lambda d: d["env_config"]["reward"].update(mode="raw"), r"env_config.reward.mode="),
        (lambda d: d.update(regions=d["regions"][::-1]), r"regions=\['fake_1.* \(now \['fake_2'"),
        (lambda d: d.update(agent="gm"), r"agent='lm' \(now 'gm'\)"),
        (lambda d: d["agent_config"]["size"].update(hidden=16), r"agent_config.size.hidden="),
    ],
    ids=["lr", "reward", "regions switched", "agent", "width"],
)
def test_a_resume_with_an_edited_config_is_refused_naming_the_field(runs, tmp_path, change, field):
    run = copy(runs["cut"], tmp_path)
    before = (run / "metrics.jsonl").read_bytes()
    cfg = edit_config(run, change)
    with pytest.raises(DLEError, match=field) as err:
        train(cfg, env=FakeDLEEnv(list(REGIONS)), resume=True)
    assert "config.json: differs from the settings checkpoint.pt was trained with" in one_line(err)
    assert (run / "metrics.jsonl").read_bytes() == before


def test_another_agents_checkpoint_is_refused(runs, tmp_path):
    run = copy(runs["cut"], tmp_path)
    state = ckpt.load(run / "checkpoint.pt")
    state["agent"] = {"learners": [], "positions": {}, "current": 0}  # a GM's, in an LM run
    ckpt.save_atomic(state, run / "checkpoint.pt")
    with pytest.raises(DLEError, match=r"checkpoint.pt: its agent state does not fit .*learner"):
        train(config(run, "lm"), env=FakeDLEEnv(list(REGIONS)), resume=True)


def test_a_gm_model_in_an_lm_run_is_refused(runs, tmp_path):
    run = copy(runs["lm"], tmp_path)
    shutil.copy(runs["gm"] / "best.pt", run / "best.pt")
    with pytest.raises(DLEError, match=r"best.pt: disagrees with .*config.json on agent='lm'"):
        evaluate(run, ["fake_1"], 1, env=FakeDLEEnv(list(REGIONS)))


def set_speed_levels(saved: dict) -> None:
    saved["env_config"]["speed_levels"] = 3


def switch_regions(saved: dict) -> None:
    saved["regions"] = saved["regions"][::-1]


def narrow(saved: dict) -> None:
    saved["agent_config"]["size"]["hidden"] = 16


@pytest.mark.parametrize(
    ("change", "field"),
    [
        (set_speed_levels, r"env_config.speed_levels=7 \(model.pt: 3\)"),
        (switch_regions, r"regions=\['fake_1', 'fake_2'\] \(model.pt: \['fake_2', 'fake_1'\]\)"),
        (narrow, r"agent_config.size.hidden=32 \(model.pt: 16\)"),
    ],
    ids=["speed_levels", "regions", "width"],
)
def test_an_edited_model_is_refused_naming_the_field(runs, tmp_path, change, field):
    run = copy(runs["lm"], tmp_path)
    saved = ckpt.load(run / "model.pt")
    change(saved)
    ckpt.save_atomic(saved, run / "model.pt")
    with pytest.raises(DLEError, match=rf"model.pt: disagrees with .*config.json on {field}"):
        load_policy(run, which="final")


def test_weights_that_do_not_fit_the_recorded_width_are_refused(runs, tmp_path):
    run = copy(runs["lm"], tmp_path)
    (run / "config.json").unlink()  # a model file alone: checked against itself
    saved = ckpt.load(run / "model.pt")
    narrow(saved)
    ckpt.save_atomic(saved, run / "model.pt")
    with pytest.raises(DLEError, match=r"model.pt: its policy does not fit .*size mismatch") as e:
        load_policy(run, which="final")
    one_line(e)


@pytest.mark.parametrize("bad", [float("nan"), float("inf")])
def test_a_model_with_non_finite_weights_is_refused(runs, tmp_path, bad):
    run = copy(runs["lm"], tmp_path)
    saved = ckpt.load(run / "best.pt")
    name = next(iter(saved["policy"]["policy"]))
    saved["policy"]["policy"][name] = torch.full_like(saved["policy"]["policy"][name], bad)
    ckpt.save_atomic(saved, run / "best.pt")
    with pytest.raises(DLEError, match=rf"best.pt: policy weight {name} holds non-finite"):
        evaluate(run, ["fake_1"], 1, env=FakeDLEEnv(list(REGIONS)))
    assert not list(run.glob("evaluation_*"))


# -- one writer per folder ----------------------------------------------------------------
HOLD = """
import sys, time
from dle_sumo.files.lock import FolderLock
FolderLock(sys.argv[1], "run folder").acquire()
print("held", flush=True)
time.sleep(120)
"""


@pytest.fixture
def holder():
    """Starts a second process that holds a folder's lock; killed (-9) at the end."""
    procs: list[subprocess.Popen] = []

    def hold(folder: Path) -> subprocess.Popen:
        proc = subprocess.Popen(
            [sys.executable, "-c", HOLD, str(folder)], stdout=subprocess.PIPE, text=True
        )
        procs.append(proc)
        assert proc.stdout is not None and proc.stdout.readline().strip() == "held"
        return proc

    yield hold
    for proc in procs:
        proc.kill()
        proc.wait()


def test_a_second_writer_is_refused_until_the_first_is_killed(runs, tmp_path, holder):
    run = copy(runs["cut"], tmp_path)
    proc = holder(run)
    before = (run / "metrics.jsonl").read_bytes()
    with pytest.raises(DLEError, match=rf"{run}: another dle-sumo \(pid {proc.pid}\) holds"):
        train(config(run, "lm"), env=FakeDLEEnv(list(REGIONS)), resume=True)
    assert (run / "metrics.jsonl").read_bytes() == before
    new = tmp_path / "new"  # a run not yet checkpointed, being written by another train
    new.mkdir()
    holder(new)
    with pytest.raises(DLEError, match=rf"{new}: another dle-sumo \(pid \d+\) holds this run"):
        train(config(new, "lm"), env=FakeDLEEnv(list(REGIONS)))
    assert sorted(p.name for p in new.iterdir()) == [LOCK_FILE]
    proc.kill()  # as kill -9: the kernel drops the flock
    proc.wait()
    train(config(run, "lm"), env=FakeDLEEnv(list(REGIONS)), resume=True)
    assert json.loads((run / "metrics.jsonl").read_text().splitlines()[-1])["step"] == 200


def test_a_second_study_on_one_out_is_refused(tmp_path, holder):
    from dle_sumo.experiments.reproduce import reproduce
    from dle_sumo.experiments.study.plan import StudyConfig

    out = tmp_path / "study"
    out.mkdir()
    holder(out)
    with pytest.raises(DLEError, match=rf"{out}: another dle-sumo .* holds this study folder"):
        reproduce(StudyConfig(pairs=("merge",), seeds=1, out=str(out)))
    assert sorted(p.name for p in out.iterdir()) == [LOCK_FILE]  # nothing written


# -- temporaries ------------------------------------------------------------------------------
def test_only_our_dead_temporaries_are_cleared(tmp_path):
    ours = [temp_path(tmp_path / "model.pt"), temp_path(tmp_path / "gen", "old")]
    users = [tmp_path / ".model.pt.0a1b2c3d.tmp", tmp_path / ".notes.dle-draft.tmp"]
    live = temp_path(tmp_path / "config.json")
    for path in [*ours, *users, live]:
        path.write_text("x")
    fd = os.open(live, os.O_RDONLY)  # a writer still at it
    try:
        assert claim(fd)
        removed = remove_stale_temps(tmp_path)
    finally:
        os.close(fd)
    assert sorted(removed) == sorted(ours)
    assert all(p.exists() for p in [*users, live])


def test_a_fresh_train_clears_what_a_run_killed_before_its_checkpoint_left(runs, tmp_path):
    out = tmp_path / "lm"
    out.mkdir()
    left = [temp_path(out / "model.pt"), temp_path(out / "config.json")]
    mine = out / ".model.pt.0a1b2c3d.tmp"
    for path in [*left, mine]:
        path.write_text("half")
    train(config(out, "lm", steps=20), env=FakeDLEEnv(list(REGIONS)))
    assert not any(p.exists() for p in left) and mine.exists()


def test_make_regions_clears_its_own_killed_temporaries(tmp_path, monkeypatch):
    from dle_sumo.experiments import make_regions

    killed = [temp_path(tmp_path / "gen"), temp_path(tmp_path / "gen", "old")]
    live = temp_path(tmp_path / "gen")  # another make-regions still filling it
    others = [temp_path(tmp_path / "other"), tmp_path / ".gen.0a1b2c3d.tmp", live]
    for path in [*killed, *others]:
        path.mkdir()
        (path / "region.toml").write_text("x")
    fd = os.open(live, os.O_RDONLY)
    assert claim(fd)

    def fill(cfg, tmp, log, progress=False):
        (tmp / make_regions.MARKER).write_text(json.dumps({"files": [make_regions.MARKER]}))
        return {}

    monkeypatch.setattr(make_regions, "_fill", fill)
    gen = make_regions.GenerateConfig(family="merge", count=1)
    try:
        make_regions.generate(gen, tmp_path / "gen")
    finally:
        os.close(fd)
    assert not any(p.exists() for p in killed) and all(p.exists() for p in others)
    left = sorted(p.name for p in tmp_path.iterdir() if p.name.startswith(".gen"))
    assert left == sorted([".gen.0a1b2c3d.tmp", live.name])  # and none of its own


# -- run folders: evaluate's lock and file names, --out, finished runs, plain pickles ---------
def test_evaluate_is_refused_while_another_dle_sumo_writes_the_run(runs, tmp_path, holder):
    run = copy(runs["cut"], tmp_path)  # a train --resume still running: a mid-run model.pt
    proc = holder(run)
    with pytest.raises(DLEError, match=rf"{run}: another dle-sumo \(pid {proc.pid}\) holds") as err:
        evaluate(run, ["fake_1"], 1, env=FakeDLEEnv(list(REGIONS)))
    one_line(err)
    assert not list(run.glob("evaluation_*"))
    evaluate(run, ["fake_1"], 1, env=FakeDLEEnv(list(REGIONS)), write=False)  # reads only


def test_evaluation_files_of_many_long_regions_stay_under_255_bytes(runs, tmp_path):
    from dle_sumo.experiments.evaluate import evaluation_path

    run = copy(runs["lm"], tmp_path)
    names = [f"fake_{k:02d}_{'z' * 60}" for k in range(20)]
    result = evaluate(run, names, 1, env=FakeDLEEnv(names), scripted=False)
    (written,) = run.glob("evaluation_*")
    assert len(written.name.encode()) <= 160
    assert list(json.loads(written.read_text())["regions"]) == list(result["regions"]) == names
    assert written.name.startswith(f"evaluation_best_nolocal_{names[0][:50]}+19more-")
    shuffled = evaluation_path(run, "best", False, None, names[::-1])
    assert shuffled.name.split("-")[-1] == written.name.split("-")[-1]  # the same set
    other = evaluation_path(run, "best", False, None, names[:19])
    assert other != written and "+18more-" in other.name
    assert evaluation_path(run, "final", True, None, ["a", "b"]).name == (
        "evaluation_final_local_a+b.json"
    )


def test_two_regions_of_one_id_are_refused_before_any_episode(runs, tmp_path):
    from types import SimpleNamespace

    from dle_sumo.experiments.evaluate import region_ids
    from dle_sumo.regions import load_region

    run = copy(runs["lm"], tmp_path)
    with pytest.raises(DLEError, match=r"'a/fake_1' and 'b/fake_1' are both region id 'fake_1'"):
        evaluate(run, ["a/fake_1", "b/fake_1"], 1, env=FakeDLEEnv(list(REGIONS)))
    assert not list(run.glob("evaluation_*"))
    env = SimpleNamespace(unwrapped=SimpleNamespace(regions=[]))
    with pytest.raises(DLEError, match=r"'fake_1' and 'fake_1' are both"):
        region_ids(env, ["fake_1", "fake_1"])
    real = SimpleNamespace(unwrapped=SimpleNamespace(regions=[load_region("merge_1")]))
    assert region_ids(real, ["merge_1", "tjunction_1"]) == ["merge_1", "tjunction_1"]


def test_an_out_inside_a_region_folder_is_refused(tmp_path):
    region = tmp_path / "region"
    (region / "deep").mkdir(parents=True)
    (region / "region.toml").write_text('id = "r"\n')
    (tmp_path / "link").symlink_to(region / "deep")
    for out in (region, region / "run", tmp_path / "link" / "run"):
        with pytest.raises(DLEError, match=rf"--out {out}: lies inside the region folder {region}"):
            train(config(out, "lm", steps=20), env=FakeDLEEnv(list(REGIONS)))
    assert sorted(p.name for p in region.rglob("*")) == ["deep", "region.toml"]
    train(config(tmp_path / "run", "lm", steps=20), env=FakeDLEEnv(list(REGIONS)))  # beside it


@pytest.mark.parametrize(
    ("change", "field"),
    [
        (lambda d: d.update(steps=400), r"steps=200 \(now 400\)"),
        (lambda d: d["agent_config"].update(lr=0.5), r"agent_config.lr=0.001 \(now 0.5\)"),
    ],
    ids=["steps", "lr"],
)
def test_a_finished_runs_edited_config_is_refused_not_called_finished(
    runs, tmp_path, change, field
):
    run = copy(runs["lm"], tmp_path)
    cfg = edit_config(run, change)
    with pytest.raises(DLEError, match=field) as err:
        train(cfg, env=FakeDLEEnv(list(REGIONS)), resume=True)
    assert "config.json: differs from the settings checkpoint.pt was trained with" in one_line(err)


def test_a_plain_pickle_is_one_error_and_no_torch_warning(tmp_path, recwarn):
    import pickle

    path = tmp_path / "best.pt"
    path.write_bytes(pickle.dumps({"policy": {"w": [1.0]}}, protocol=4))
    with pytest.raises(DLEError, match=r"best.pt: not a readable checkpoint") as err:
        ckpt.load(path)
    one_line(err)
    assert not [w for w in recwarn if "torch" in str(w.filename)], [str(w.message) for w in recwarn]


def test_one_fcd_file_under_two_names_is_refused_hard_links_too(tmp_path):
    from dle_sumo.local.fcd import check_fcd_files

    fcd = tmp_path / "fcd.xml"
    fcd.write_text("<fcd-export/>\n")
    os.link(fcd, tmp_path / "hard.xml")
    (tmp_path / "sym.xml").symlink_to(fcd)
    shutil.copy(fcd, tmp_path / "copy.xml")
    for twin in ("hard.xml", "sym.xml"):
        with pytest.raises(DLEError, match=rf"{twin}: the same FCD file as {fcd}"):
            check_fcd_files([fcd, tmp_path / twin])
    assert check_fcd_files([fcd, tmp_path / "copy.xml"]) == [fcd, tmp_path / "copy.xml"]


# -- make-regions: a rerun never deletes a file it did not write -------------------------------
def test_a_make_regions_rerun_keeps_a_users_file_in_a_region_folder(tmp_path):
    from dle_sumo.experiments import make_regions as gen

    out = tmp_path / "gen"
    cfg = gen.GenerateConfig(family="merge", count=1, seed=0, collect_runs=1,
                             collect_seconds=10.0, check_episodes=0)  # fmt: skip
    gen.generate(cfg, out, log=lambda _: None)
    written = json.loads((out / gen.MARKER).read_text())["written"]
    assert "merge_s0_000/region.toml" in written and "merge_s0_000/local_data.npz" in written
    notes = out / "merge_s0_000" / "notes.md"
    notes.write_text("mine")
    with pytest.raises(DLEError, match=r"holds 'merge_s0_000/notes.md', which make-regions did"):
        gen.generate(cfg, out, log=lambda _: None)
    assert notes.read_text() == "mine"
    notes.unlink()
    (out / "merge_s0_000" / "sub").mkdir()  # a folder of the user's, empty or not
    with pytest.raises(DLEError, match=r"holds 'merge_s0_000/sub'"):
        gen.check_out(out)
    (out / "merge_s0_000" / "sub").rmdir()
    (out / "merge_s0_000" / temp_path(Path("local_data.npz")).name).write_text("killed")
    gen.generate(cfg, out, log=lambda _: None)  # its own leftovers only: replaced


def test_an_older_make_regions_output_is_compared_with_what_a_region_gets(tmp_path):
    from dle_sumo.experiments import make_regions as gen

    out = tmp_path / "gen"
    (out / "r0").mkdir(parents=True)
    for name in gen.REGION_FILES:
        (out / "r0" / name).write_text("x")
    (out / gen.MARKER).write_text(json.dumps({"files": ["r0", gen.MARKER]}))  # no "written"
    gen.check_out(out)
    (out / "r0" / "results.csv").write_text("mine")
    with pytest.raises(DLEError, match=r"--out .*gen: holds 'r0/results.csv'") as err:
        gen.check_out(out)
    one_line(err)
