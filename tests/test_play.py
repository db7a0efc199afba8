"""``dle-sumo play``: a video of the expected frame count on a shipped region, the trace
beside it, refusals in one line before anything starts, no half-written video."""

import json

import numpy as np
import pytest
import torch
from fakes import FakeDLEEnv
from PIL import Image

from dle_sumo import cli
from dle_sumo.agents import checkpoint as ckpt
from dle_sumo.agents.config import AgentConfig
from dle_sumo.errors import DLEError
from dle_sumo.experiments import play
from dle_sumo.experiments.common.video import VideoWriter
from dle_sumo.experiments.train import TrainConfig, train

torch.set_num_threads(1)
REGIONS = ("fake_1", "fake_2")


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    """A tiny LM run (trained on the fake env, seconds): its one network drives anywhere."""
    out = tmp_path_factory.mktemp("play") / "lm"
    cfg = TrainConfig(
        agent="lm",
        regions=REGIONS,
        steps=40,
        out=str(out),
        eval_every=1000,
        eval_episodes=1,
        checkpoint_every=1000,
        progress=False,
        agent_config=AgentConfig(learning_starts=20, buffer_size=100, batch_size=8),
    )
    return train(cfg, env=FakeDLEEnv(list(REGIONS)))


def run_cli(*argv) -> int:
    return cli.main(["play", *map(str, argv)])


def gif_frames(path) -> list[np.ndarray]:
    with Image.open(path) as im:
        frames = []
        for k in range(im.n_frames):
            im.seek(k)
            frames.append(np.asarray(im.convert("RGB")))
        return frames


def test_video_of_a_run_on_a_shipped_region_has_a_frame_per_decision(run_dir, tmp_path, capsys):
    video, trace = tmp_path / "lm.gif", tmp_path / "lm.json"
    args = ("--region", "merge_1", "--episodes", "2", "--max-steps", "3", "--seed", "5")
    assert run_cli(run_dir, *args, "--video", video, "--trace", trace) == 0
    episodes = json.loads(trace.read_text())["episodes"]
    assert [e["seed"] for e in episodes] == [5, 6]
    # one frame after each reset and one after each decision, the episodes one after another
    expected = sum(e["episode"]["steps"] + 1 for e in episodes)
    assert all(1 <= e["episode"]["steps"] <= 3 for e in episodes)
    frames = gif_frames(video)
    assert len(frames) == expected == sum(len(e["scenes"]) for e in episodes)
    assert frames[0].shape == (300, 800, 3)
    assert not np.array_equal(frames[0], frames[1])  # the scene moves on
    scene = episodes[0]["scenes"][1]
    assert scene["region"] == "merge_1" and scene["step"] == 1 and scene["action"]
    assert scene["ego"]["origin"] == "ego" and scene["others"]
    assert {v["origin"] for v in scene["others"]} <= {"main", "joining", "crossing", ""}
    out = capsys.readouterr().out
    assert f"{video}: {expected} frames" in out and "on merge_1, seed 6" in out
    assert sorted(p.name for p in tmp_path.iterdir()) == ["lm.gif", "lm.json"]  # no temps


def test_a_scripted_policy_plays_without_a_run_and_marks_its_crash(tmp_path):
    trace = tmp_path / "a.json"
    video = tmp_path / "a.gif"
    argv = ("--policy", "anticipate", "--region", "tjunction_2", "--seed", "0")
    assert run_cli(*argv, "--trace", trace, "--video", video) == 0
    (episode,) = json.loads(trace.read_text())["episodes"]
    scenes, stats = episode["scenes"], episode["episode"]
    assert len(gif_frames(video)) == stats["steps"] + 1 == len(scenes)
    # the ego's position along its route follows SUMO's own odometer of it
    s = [sc["ego"]["s"] for sc in scenes]
    assert all(b >= a - 0.5 for a, b in zip(s, s[1:], strict=False)) and s[-1] > s[0] + 50
    ended_with = scenes[-1]["crash"]
    assert (ended_with is not None) == stats["crashed"]
    assert all(sc["crash"] is None for sc in scenes[:-1])


def test_mp4_has_a_frame_per_decision(run_dir, tmp_path):
    imageio_ffmpeg = pytest.importorskip("imageio_ffmpeg")  # the optional 'video' extra
    video = tmp_path / "lm.mp4"
    assert run_cli(run_dir, "--region", "merge_1", "--max-steps", "4", "--video", video) == 0
    frames, _seconds = imageio_ffmpeg.count_frames_and_secs(str(video))
    assert frames == 5


def test_a_run_of_another_observation_layout_is_refused_in_one_line(run_dir, tmp_path, capsys):
    import shutil

    other = tmp_path / "other"
    shutil.copytree(run_dir, other)
    saved = ckpt.load(other / "model.pt")
    for name in ("model.pt", "best.pt"):
        ckpt.save_atomic({**saved, "layout": {**saved["layout"], "version": 1}}, other / name)
    video = tmp_path / "x.gif"
    assert run_cli(other, "--region", "merge_1", "--video", video) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "observation layout differs: version 1" in err
    assert not video.exists()


def test_gui_without_a_display_is_refused_before_anything_starts(run_dir, monkeypatch, capsys):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)

    def no_env(*args, **kwargs):
        raise AssertionError("an env was made")

    monkeypatch.setattr(play, "make_env", no_env)
    monkeypatch.setattr(play, "load_policy", no_env)
    assert run_cli(run_dir, "--region", "merge_1", "--gui") == 2
    err = capsys.readouterr().err
    assert err.startswith("error: --gui: no display") and err.count("\n") == 1


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (("--region", "merge_1"), "give a training run directory or --policy"),
        (("--policy", "keep_lane", "--region", "merge_1", "--local"), "reads no local data"),
        (("--policy", "keep_lane", "--region", "merge_1", "--video", "x.avi"), "end in .mp4"),
        (("--policy", "keep_lane", "--region", "nowhere"), "nowhere"),
    ],
)
def test_bad_arguments_are_one_line(argv, message, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert run_cli(*argv) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1
    assert list(tmp_path.iterdir()) == []


def test_a_video_cut_short_leaves_no_file(tmp_path):
    path = tmp_path / "v.gif"
    frame = np.zeros((30, 80, 3), dtype=np.uint8)
    with pytest.raises(RuntimeError), VideoWriter(path, 2.0) as video:
        video.add(frame)
        raise RuntimeError("the episode failed")
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(DLEError, match="no frames"), VideoWriter(path, 2.0):
        pass
    assert list(tmp_path.iterdir()) == []


def test_route_line_positions_and_sides():
    from dle_sumo.road.route_line import RouteLine

    line = RouteLine(np.array([[0.0, 0.0], [100.0, 0.0], [100.0, 0.0], [100.0, 50.0]]))
    assert line.length == 150.0
    s, d = line.project([[30.0, 2.0], [30.0, -3.0], [103.0, 20.0], [-5.0, 0.0]])
    np.testing.assert_allclose(s, [30.0, 30.0, 120.0, 0.0])
    np.testing.assert_allclose(d, [2.0, -3.0, -3.0, 5.0])  # + left of the travel direction


def test_scene_positions_follow_sumos_route_distance():
    """The route line's position of the ego is SUMO's own distance along its route (to
    the few metres a junction's internal lane adds), so the others' share its axis."""
    from dle_sumo.experiments.common.setup import make_env

    env = make_env(["tjunction_2"])
    try:
        _, info = env.reset(seed=1)
        gaps = []
        for _ in range(40):
            scene = env.unwrapped.scene()
            gaps.append(abs(scene.ego.s - info["ego_route_pos"]))
            _, _, terminated, truncated, info = env.step(1)
            if terminated or truncated:
                break
        assert len(gaps) > 20 and max(gaps) < 3.0, max(gaps)
        assert scene.others and all(
            abs(v.x - scene.ego.x) <= 160 and abs(v.y - scene.ego.y) <= 160 for v in scene.others
        )
    finally:
        env.close()
