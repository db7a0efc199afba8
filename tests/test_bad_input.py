"""Every bad input gives one clear DLEError line naming the file and what is wrong."""

import subprocess
import sys

import gymnasium as gym
import pytest

from dle_sumo.env import ENV_ID
from dle_sumo.errors import DLEError
from dle_sumo.regions import load_region


def edit_manifest(folder, old, new):
    path = folder / "region.toml"
    text = path.read_text()
    assert old in text
    path.write_text(text.replace(old, new))


def make_env(folder):
    env = gym.make(ENV_ID, region=str(folder))
    try:
        env.reset(seed=0)
    finally:
        env.close()


def assert_one_line(excinfo, *parts):
    message = str(excinfo.value)
    assert "\n" not in message
    for part in parts:
        assert part in message, message


def test_unknown_region():
    with pytest.raises(DLEError) as e:
        load_region("no_such_region")
    assert_one_line(e, "unknown region 'no_such_region'")


def test_missing_manifest(tmp_path):
    with pytest.raises(DLEError) as e:
        load_region(tmp_path)
    assert_one_line(e, "region.toml", "manifest not found")


def test_malformed_manifest(region_copy):
    (region_copy / "region.toml").write_text("id = 'x\nname = ")
    with pytest.raises(DLEError) as e:
        load_region(region_copy)
    assert_one_line(e, "region.toml", "malformed manifest")


def test_manifest_field_of_the_wrong_type(region_copy):
    edit_manifest(region_copy, "horizon = 40", 'horizon = "long"')
    with pytest.raises(DLEError) as e:
        load_region(region_copy)
    assert_one_line(e, "region.toml", "'horizon' must be int", "'long'")


def test_missing_net_file(region_copy):
    (region_copy / "net.net.xml").unlink()
    with pytest.raises(DLEError) as e:
        load_region(region_copy)
    assert_one_line(e, "net file", "net.net.xml", "does not exist")


def test_missing_route_file(region_copy):
    (region_copy / "routes.rou.xml").unlink()
    with pytest.raises(DLEError) as e:
        load_region(region_copy)
    assert_one_line(e, "routes file", "routes.rou.xml", "does not exist")


def test_malformed_net_file(region_copy):
    (region_copy / "net.net.xml").write_text("<net><edge id='x'")
    with pytest.raises(DLEError) as e:
        make_env(region_copy)
    assert_one_line(e, "net.net.xml", "cannot read SUMO net")


def test_malformed_route_file_passes_sumos_message_on(region_copy):
    text = "<routes><vType id='ego' speedFactor='fast'/></routes>"  # a value only SUMO reads
    (region_copy / "routes.rou.xml").write_text(text)
    with pytest.raises(DLEError) as e:
        make_env(region_copy)
    assert_one_line(e, "SUMO failed to start", str(region_copy), "distribution")


def test_ego_route_not_in_the_net(region_copy):
    edit_manifest(region_copy, 'route = ["AB", "BC"]', 'route = ["AB", "ZZ"]')
    with pytest.raises(DLEError) as e:
        make_env(region_copy)
    assert_one_line(e, "region.toml", "ego route edge 'ZZ'")


def test_sumo_that_fails_to_start(region_copy):
    routes = region_copy / "routes.rou.xml"  # a colour SUMO cannot read
    routes.write_text(routes.read_text().replace('id="ego"', 'id="ego" color="x1"'))
    with pytest.raises(DLEError) as e:
        make_env(region_copy)
    assert_one_line(e, "SUMO failed to start", "x1")


def test_cli_prints_one_line_and_exits_2(region_copy):
    edit_manifest(region_copy, "horizon = 40", "horizon = 4.5")
    done = subprocess.run(
        [sys.executable, "-m", "dle_sumo.cli", "regions", str(region_copy)],
        capture_output=True, text=True,
    )  # fmt: skip
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and "'horizon'" in lines[0]


def test_ego_vtype_not_in_the_route_file(region_copy):
    edit_manifest(region_copy, "depart_lanes", 'vtype = "no_such_type"\ndepart_lanes')
    with pytest.raises(DLEError) as e:
        make_env(region_copy)
    assert_one_line(e, "routes.rou.xml: no vType 'no_such_type' for the ego", "region.toml")


@pytest.mark.parametrize("keep", [100, 5000, 0.9])
def test_a_truncated_checkpoint_says_so(tmp_path, keep):
    """Cut short at any point (torch's errors then differ: a miniz paragraph, or
    OSError: [Errno 22]), a saved model is refused in one line that says it is cut short."""
    import torch

    from dle_sumo.agents.checkpoint import load, save_atomic

    whole = tmp_path / "whole.pt"
    save_atomic({"policy": {"w": torch.randn(300, 300)}}, whole)
    data = whole.read_bytes()
    cut = tmp_path / "model.pt"
    cut.write_bytes(data[: keep if isinstance(keep, int) else int(keep * len(data))])
    with pytest.raises(DLEError) as e:
        load(cut)
    assert_one_line(e, "model.pt", "not a readable checkpoint", "cut short or damaged")
    assert load(whole)["policy"]["w"].shape == (300, 300)


def test_corrupt_model_file_in_a_run_dir(tmp_path):
    (tmp_path / "model.pt").write_bytes(b"not a checkpoint")
    done = subprocess.run(
        [sys.executable, "-m", "dle_sumo.cli", "evaluate", str(tmp_path), "--regions", "merge_1"],
        capture_output=True, text=True,
    )  # fmt: skip
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "model.pt" in lines[0] and "not a readable checkpoint" in lines[0]
