"""Value checks per input kind: what is refused, and that valid inputs keep working.

The broad table of bad inputs is tests/bad_input_sweep.py; these pin the rules and
messages, and the behaviour the checks must not change.
"""

from __future__ import annotations

import argparse
import math
import shutil

import numpy as np
import pytest
from bad_input_sweep import manifest

from dle_sumo import cli
from dle_sumo import errors as checks
from dle_sumo.errors import DLEError
from dle_sumo.local import container as cont
from dle_sumo.local.collect import check_traffic, collect_sumo
from dle_sumo.regions import (
    distinct_regions,
    load_region,
    shipped_region_folders,
    shipped_regions,
)
from dle_sumo.sim.netconvert import netconvert_words


def one_line(excinfo, *parts: str) -> str:
    message = str(excinfo.value)
    assert "\n" not in message
    for part in parts:
        assert part in message, message
    return message


# -- manifest ---------------------------------------------------------------------------------
def test_shipped_regions_still_load():
    assert [r.id for r in shipped_regions()] == [
        "merge_1", "merge_2", "merge_hidden_1", "merge_hidden_2", "tjunction_1",
        "tjunction_2", "tjunction_blindside_1", "tjunction_blindside_2", "tjunction_corridor_1",
        "tjunction_corridor_2", "tjunction_gauntlet_1", "tjunction_gauntlet_2",
        "tjunction_hidden_1", "tjunction_hidden_2",
        "tjunction_tailgate_1", "tjunction_tailgate_2", "urban_1",
    ]  # fmt: skip


@pytest.mark.parametrize(
    ("key", "value", "parts"),
    [
        ("speed_limit", "nan", ("'speed_limit'", "(0, 100]", "nan")),
        ("speed_limit", "0.0", ("'speed_limit'", "got 0.0")),
        ("decision_period", "nan", ("'decision_period'", "(0, 60]")),
        ("decision_period", "0.25", ("whole multiple", "step_length = 0.1")),
        ("warmup", "1e9", ("'warmup'", "[0, 3600]", "1000000000.0")),
        ("begin", "nan", ("'begin'", "[0, 604800]", "nan")),
        ("begin", "-1.0", ("'begin'", "[0, 604800]", "-1.0")),
        ("begin", "1e12", ("'begin'", "[0, 604800]")),
        ("begin", '"7:00"', ("'begin' must be float", "'7:00'")),
        ("study", '"no"', ("'study' must be bool", "'no'")),
        ("sumo_options", '["--begin", "25200"]', ("may not hold --begin", "'begin' field")),
        ("sumo_options", '["-b=5"]', ("may not hold -b", "'begin' field")),
        ("ego.origin", '"AB"', ("either 'ego.route' or 'ego.origin'", "not both")),
        ("horizon", "0", ("'horizon'", "[1, 100000]")),
        ("ego.depart_speed", "[8.0, 30.0]", ("'ego.depart_speed'", "[0, 25.005]", "30.0")),
        ("ego.depart_pos", "[-1.0, 4.0]", ("'ego.depart_pos'", ">= 0", "-1.0")),
        ("global_position", "[nan, 1.0]", ("'global_position'", "finite")),
        ("id", '"../../x"', ("'id' must be a plain name", "'../../x'")),
        ("net", '"../elsewhere/net.net.xml"', ("'net'", "inside")),
    ],
)
def test_manifest_value_out_of_range_names_field_value_and_range(region_copy, key, value, parts):
    manifest(region_copy, key, value)
    with pytest.raises(DLEError) as e:
        load_region(region_copy)
    one_line(e, "region.toml", *parts)


@pytest.mark.parametrize("region_id", ["merge_1", "a.b-c", "Road_2"])
def test_plain_ids_are_accepted(region_copy, region_id):
    manifest(region_copy, "id", f'"{region_id}"')
    assert load_region(region_copy).id == region_id


def test_period_a_multiple_of_the_step_is_accepted(region_copy):
    manifest(region_copy, "decision_period", "0.5")
    manifest(region_copy, "step_length", "0.05")
    region = load_region(region_copy)
    assert (region.decision_period, region.step_length) == (0.5, 0.05)


def test_two_folders_with_one_id_are_refused(region_copy, tmp_path):
    twin = tmp_path / "twin"
    shutil.copytree(region_copy, twin)
    with pytest.raises(DLEError) as e:
        distinct_regions([str(region_copy), str(twin)])
    one_line(e, "region id 'test_road' is used by both", str(region_copy), str(twin))


def test_one_folder_named_twice_is_refused():
    with pytest.raises(DLEError) as e:
        distinct_regions(["merge_1", str(shipped_region_folders()[0])])
    one_line(e, "--regions", "same region")


def test_env_refuses_windows_past_the_net(region_copy):
    from dle_sumo.env.dle_env import DLESumoEnv

    manifest(region_copy, "ego.depart_pos", "[5.0, 301.0]")  # the first edge is ~300 m
    with pytest.raises(DLEError) as e:
        DLESumoEnv(region=str(region_copy))
    one_line(e, "'ego.depart_pos'", "length of edge 'AB'")
    manifest(region_copy, "ego.depart_pos", "[5.0, 40.0]")
    manifest(region_copy, "ego.conflict_zone", "[100.0, 5000.0]")
    with pytest.raises(DLEError) as e:
        DLESumoEnv(region=str(region_copy))
    one_line(e, "'ego.conflict_zone'", "route's length")


# -- build-net --------------------------------------------------------------------------------
def test_shipped_netconvert_lines_are_accepted():
    # urban_1 has none: its net is cut from a generated city (networks/make_urban_example.py)
    built = [r for r in shipped_regions() if r.netconvert]
    assert [r.id for r in built] == [
        "merge_1", "merge_2", "merge_hidden_1", "merge_hidden_2", "tjunction_1",
        "tjunction_2", "tjunction_blindside_1", "tjunction_blindside_2", "tjunction_corridor_1",
        "tjunction_corridor_2", "tjunction_gauntlet_1", "tjunction_gauntlet_2",
        "tjunction_hidden_1", "tjunction_hidden_2",
        "tjunction_tailgate_1", "tjunction_tailgate_2",
    ]  # fmt: skip
    for region in built:
        words = netconvert_words(region.netconvert, region.folder, region.folder / "x")
        assert "--output-file" in words


def test_build_net_rebuilds_a_valid_region(region_copy, capsys):
    net = region_copy / "net.net.xml"
    built = net.read_text()
    net.write_text("stale")
    assert cli.main(["build-net", str(region_copy)]) == 0
    assert net.read_text().count("<edge") == built.count("<edge") > 0
    assert "rebuilt" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("line", "part"),
    [
        ("touch somefile", "must start with 'netconvert'"),
        ("/usr/bin/netconvert --output-file x.net.xml", "must start with 'netconvert'"),
        ("netconvert --output-file /tmp/x.net.xml", "'/tmp/x.net.xml', outside"),
        ("netconvert --output-file=../x.net.xml", "'../x.net.xml', outside"),
        ("netconvert --node-files a.nod.xml,../b.nod.xml", "'../b.nod.xml', outside"),
        ("netconvert --configuration-file x.netccfg", "may not use --configuration-file"),
        ("netconvert -o/tmp/x.net.xml", "short option -o/tmp/x.net.xml"),
    ],
)
def test_build_net_runs_only_netconvert_inside_the_folder(region_copy, line, part):
    with pytest.raises(DLEError) as e:
        netconvert_words(line, region_copy, region_copy / "region.toml")
    one_line(e, "field 'netconvert'", part)
    assert not (region_copy / "somefile").exists()


# -- collect, FCD, container -----------------------------------------------------------------
def test_route_file_without_traffic_is_refused(region_copy):
    routes = region_copy / "routes.rou.xml"
    routes.write_text('<routes><vType id="ego"/><vType id="car"/></routes>')
    with pytest.raises(DLEError) as e:
        check_traffic(load_region(region_copy))
    one_line(e, "routes.rou.xml", "defines no traffic")


def test_run_that_sees_no_vehicle_writes_nothing(region_copy):
    routes = region_copy / "routes.rou.xml"
    routes.write_text(
        '<routes><vType id="ego"/><vType id="car"/><vehicle id="late" type="car" '
        'depart="100000"><route edges="AB BC"/></vehicle></routes>'
    )
    with pytest.raises(DLEError) as e:
        collect_sumo(load_region(region_copy), runs=1, seconds=2, warmup=0, progress=False)
    one_line(e, "no vehicle was on a lane", "left as is")


@pytest.mark.parametrize("seconds", [math.nan, math.inf, -1.0, 0.0])
def test_collect_api_refuses_bad_seconds(road_region, seconds):
    with pytest.raises(DLEError) as e:
        collect_sumo(load_region(road_region), runs=1, seconds=seconds, progress=False)
    one_line(e, "--seconds", "finite")


def test_fcd_nan_speed_is_refused_naming_vehicle_and_value(road_region, tmp_path):
    from dle_sumo.local.collect import collect_fcd

    fcd = tmp_path / "x.fcd.xml"
    fcd.write_text(
        '<fcd-export><timestep time="0"><vehicle id="v7" angle="90" speed="nan" pos="3" '
        'lane="AB_0"/></timestep></fcd-export>'
    )
    with pytest.raises(DLEError) as e:
        collect_fcd(load_region(road_region), [fcd])
    one_line(e, str(fcd), "vehicle 'v7'", "time 0.0", "'speed'", "'nan'")


def test_shipped_containers_pass_the_value_checks():
    for folder in shipped_region_folders():
        assert cont.read_container(folder / "local_data.npz").n_nodes > 0


def test_a_nan_container_is_never_written(tmp_path):
    sums = {name: np.zeros(3) for name in cont.SUMS}
    sums["time"][1] = np.nan
    with pytest.raises(DLEError) as e:
        cont.save_container(cont.Container({}, np.array(["a:0", "a:1", "a:2"]), sums), tmp_path)
    one_line(e, "'time'", "non-finite", "not written")
    assert list(tmp_path.iterdir()) == []


# -- command-line values ----------------------------------------------------------------------
@pytest.mark.parametrize(
    ("parse", "text", "part"),
    [
        (checks.cli_number(float, 0.0, lo_open=True), "nan", "finite and > 0"),
        (checks.cli_number(float, 0.0, 1.0), "1.5", "in [0, 1]"),
        (checks.positive_int, "0", "an integer >= 1"),
        (checks.nonneg_int, "-1", "an integer >= 0"),
        (checks.positive_int, "2.5", "must be an integer"),
    ],
)
def test_cli_number_types(parse, text, part):
    with pytest.raises(argparse.ArgumentTypeError, match=part.replace("[", r"\[")):
        parse(text)


def test_cli_number_accepts_valid_values():
    assert checks.cli_number(float, 0.0, lo_open=True)("900") == 900.0
    assert checks.nonneg_int("0") == 0


def test_argparse_errors_are_one_line(capsys):
    with pytest.raises(SystemExit) as e:
        cli.main(["collect", "merge_1", "--seconds", "nan"])
    assert e.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: dle-sumo collect: argument --seconds")


def test_output_paths(tmp_path):
    afile = tmp_path / "afile"
    afile.write_text("x")
    assert checks.writable_dir(tmp_path / "new" / "deeper") == tmp_path / "new" / "deeper"
    assert not (tmp_path / "new").exists()  # checked, not created
    with pytest.raises(DLEError, match="is a file"):
        checks.writable_dir(afile)
    with pytest.raises(DLEError, match="is a file, so no directory"):
        checks.writable_dir(afile / "sub")
    with pytest.raises(DLEError, match="is a directory"):
        checks.writable_file(tmp_path)
    # a file's folder is made up front: the write at the end of the work cannot fail on it
    target = tmp_path / "made" / "here" / "trace.json"
    assert checks.writable_file(target) == target and target.parent.is_dir()
    assert not target.exists()
    with pytest.raises(DLEError, match="cannot write in /proc"):
        checks.writable_dir("/proc/dle_sumo_out")


def test_train_options_keep_their_defaults(monkeypatch, tmp_path):
    from dle_sumo.experiments import train

    seen = {}
    monkeypatch.setattr(train, "train", lambda cfg, **kw: seen.setdefault("cfg", cfg))
    out = tmp_path / "run"
    argv = ["train", "--agent", "lm", "--regions", "merge_1", "--steps", "7", "--out", str(out)]
    assert cli.main([*argv, "--no-progress"]) == 0
    cfg, default = seen["cfg"], train.TrainConfig("lm", ("merge_1",), 7, str(out))
    assert cfg == train.TrainConfig(**{**default.__dict__, "progress": False})


@pytest.mark.parametrize(
    "extra", [["--steps", "5"], ["--seed", "3"], ["--device", "cpu"], ["--eval-every", "9"]]
)
def test_resume_refuses_run_options(tmp_path, capsys, extra):
    assert cli.main(["train", "--resume", str(tmp_path), *extra]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and f"{extra[0]} cannot be used with --resume" in err


def test_train_api_refuses_duplicate_regions_and_negative_seeds(tmp_path):
    from dle_sumo.experiments.train import TrainConfig, validate

    with pytest.raises(DLEError, match="given more than once"):
        validate(TrainConfig("gm", ("merge_1", "merge_1"), 10, str(tmp_path)))
    with pytest.raises(DLEError, match="seed must be finite and >= 0"):
        validate(TrainConfig("lm", ("merge_1",), 10, str(tmp_path), seed=-1))


def test_config_switches_must_be_booleans():
    """A config.json's "dueling": "no" is truthy: it would build the dueling head it
    declines, so a switch that is not a JSON boolean is refused, naming the field."""
    from dle_sumo.agents.config import AgentConfig
    from dle_sumo.models.encoders import NetSize
    from dle_sumo.sim.session import SimConfig

    with pytest.raises(DLEError) as excinfo:
        AgentConfig.from_dict(
            {**AgentConfig().to_dict(), "size": {**NetSize().__dict__, "dueling": "no"}}
        )
    one_line(excinfo, "network size: dueling must be true or false", "'no'")
    with pytest.raises(DLEError, match="sim config: gui must be true or false, got 1"):
        SimConfig(gui=1)
    assert NetSize(dueling=True).dueling


def test_aggregator_refuses_nan_snapshots(road_region):
    from dle_sumo.local.aggregate import Aggregator, Snapshot
    from dle_sumo.road.lane_graph import build_lane_graph

    region = load_region(road_region)
    agg = Aggregator(region.net_file, build_lane_graph(region.net_file))
    good = dict(ids=["a"], lanes=["AB_0"], pos=np.array([5.0]), angle=np.array([90.0]))
    agg.add(Snapshot(dt=0.1, speed=np.array([3.0]), **good))
    with pytest.raises(DLEError, match=r"vehicle 'a': speed must be finite and >= 0, got nan"):
        agg.add(Snapshot(dt=0.1, speed=np.array([np.nan]), **good))
    with pytest.raises(DLEError, match="time step must be finite and > 0"):
        agg.add(Snapshot(dt=math.inf, speed=np.array([3.0]), **good))


@pytest.mark.parametrize(
    ("argv", "part"),
    [
        (["reproduce", "--quick", "--out", "{file}"], "is a file"),
        (["evaluate", "{work}", "--regions", "merge_1,merge_1"], "given more than once"),
        (["evaluate", "{file}", "--regions", "merge_1"], "not a directory"),
        (["collect", "merge_1", "--from-fcd", "x.xml", "--seconds", "5"], "--seconds cannot"),
        (
            ["train", "--agent", "gm", "--regions", "merge_1", "--steps", "5", "--out", "{file}/x"],
            "is a file, so no directory",
        ),  # fmt: skip
    ],
)
def test_output_paths_and_values_are_checked_before_work(tmp_path, capsys, argv, part):
    afile = tmp_path / "afile"
    afile.write_text("x")
    fill = {"file": str(afile), "work": str(tmp_path)}
    assert cli.main([a.format(**fill) for a in argv]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and part in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile"]  # nothing made
