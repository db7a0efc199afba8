"""The regional data container: collect, FCD, storing, refusing stale or broken files."""

from __future__ import annotations

import re
import zipfile

import numpy as np
import pytest
from test_local_support import build_region, copy_region

from dle_sumo import cli
from dle_sumo.errors import DLEError
from dle_sumo.local import container as cont
from dle_sumo.local.collect import collect_fcd, collect_sumo
from dle_sumo.local.features import load_node_features
from dle_sumo.local.schema import N_STATS
from dle_sumo.regions import load_region, shipped_region_folders
from dle_sumo.road.lane_graph import build_lane_graph


@pytest.fixture(scope="module")
def region(tmp_path_factory):
    return load_region(build_region(tmp_path_factory.mktemp("local") / "junction"))


@pytest.fixture(scope="module")
def graph(region):
    return build_lane_graph(region.net_file)


@pytest.fixture(scope="module")
def collected(region, graph, tmp_path_factory):
    """One short seeded run, logged to FCD at the same time (no warm-up, so both match)."""
    fcd = tmp_path_factory.mktemp("fcd") / "run.fcd.xml"
    extra = ("--fcd-output", str(fcd), "--precision", "6")
    container, timing = collect_sumo(
        region, graph, runs=1, seconds=120, seed=3, warmup=0, extra_sumo=extra, progress=False
    )
    return container, timing, fcd


def test_collect_counts_every_kind_of_event(collected, graph):
    container, timing, _ = collected
    s = container.sums
    assert container.n_nodes == graph.n_nodes
    assert s["time"].sum() == pytest.approx(timing["vehicle_seconds"])
    assert s["lc_out_left"].sum() + s["lc_out_right"].sum() == s["lc_in"].sum() > 0
    assert s["entries"].sum() > 0 and 0 <= s["non_yield"].sum() <= s["entries"].sum()
    assert s["gap_count"].sum() == s["lc_in"].sum() + s["entries"].sum()
    assert container.stats.shape == (graph.n_nodes, N_STATS)
    assert np.isfinite(container.stats).all()
    assert (container.stat("accepted_gap_min") <= 10.0 + 1e-9).all()
    assert timing["vehicle_seconds_per_wall_s"] > 0


def test_fcd_gives_the_same_container(collected, region, graph):
    container, _, fcd = collected
    from_fcd = collect_fcd(region, [fcd], graph)
    for name, values in container.sums.items():
        np.testing.assert_allclose(from_fcd.sums[name], values, rtol=1e-5, atol=1e-4, err_msg=name)
    assert from_fcd.meta["source"] == "fcd"
    assert from_fcd.meta["settings"]["fcd_files"][0]["file"] == fcd.name


def test_round_trip_keeps_arrays_identical(collected, region, graph, tmp_path):
    container = collected[0]
    path = cont.save_container(container, tmp_path / "local_data.npz")
    loaded = cont.load_container(path, region, graph)
    assert loaded.meta == container.meta
    np.testing.assert_array_equal(loaded.node_keys, container.node_keys)
    np.testing.assert_array_equal(loaded.stats, container.stats)
    np.testing.assert_array_equal(loaded.valid, container.valid)
    for name, values in container.sums.items():
        np.testing.assert_array_equal(loaded.sums[name], values)
    with np.load(path, allow_pickle=False) as raw:  # plain numpy reads it
        assert "meta" in raw.files and raw["stats"].shape == container.stats.shape


def test_same_settings_and_seeds_give_the_same_bytes(region, graph, tmp_path):
    paths = []
    for name in ("a.npz", "b.npz"):
        container, _ = collect_sumo(region, graph, runs=2, seconds=20, seed=5, progress=False)
        paths.append(cont.save_container(container, tmp_path / name))
    assert paths[0].read_bytes() == paths[1].read_bytes()
    assert cont.read_container(paths[0]).meta["seeds"] == [5, 6]


def test_normalised_channels_lie_in_the_space(collected):
    stats, valid = cont.normalised(collected[0])
    assert stats.dtype == np.float32 and stats.shape[1] == N_STATS
    assert (np.abs(stats) <= 1.0).all()
    assert (stats[valid == 0] == 0).all()
    assert (np.abs(stats[valid == 1]).sum(axis=1) > 0).all()


def test_stale_container_is_refused(collected, region, tmp_path):
    folder = copy_region(region.folder, tmp_path / "edited")
    edited = load_region(folder)
    cont.save_container(collected[0], edited.local_data_file)
    graph = build_lane_graph(edited.net_file)
    load_node_features(edited, graph)  # matches before the edit
    edited.net_file.write_text(edited.net_file.read_text() + "<!-- edited -->\n")
    # a folder outside networks/ is named by its path: a command a user can run as shown
    expected = f"stale container.*'dle-sumo collect {re.escape(str(edited.folder))}'"
    with pytest.raises(DLEError, match=expected):
        load_node_features(edited, graph)


def test_container_of_a_copied_folder_is_refused(collected, region, tmp_path):
    """Adding a region by copying a folder: its old container must not pass as the new one's."""
    folder = copy_region(region.folder, tmp_path / "copied")
    manifest = folder / "region.toml"
    manifest.write_text(manifest.read_text().replace(f'id = "{region.id}"', 'id = "copied"'))
    copied = load_region(folder)
    assert copied.id == "copied"
    cont.save_container(collected[0], copied.local_data_file)
    with pytest.raises(
        DLEError, match=f"belongs to region.*dle-sumo collect {re.escape(str(folder.resolve()))}"
    ):
        load_node_features(copied, build_lane_graph(copied.net_file))


def test_container_with_edited_routes_is_refused(collected, region, tmp_path):
    folder = copy_region(region.folder, tmp_path / "routes_edited")
    edited = load_region(folder)
    cont.save_container(collected[0], edited.local_data_file)
    graph = build_lane_graph(edited.net_file)
    load_node_features(edited, graph)
    edited.route_file.write_text(edited.route_file.read_text() + "<!-- new flows -->\n")
    with pytest.raises(DLEError, match=r"stale container.*routes.*dle-sumo collect"):
        load_node_features(edited, graph)


def test_foreign_container_is_refused(collected, tmp_path):
    shipped = shipped_region_folders()
    assert shipped, "the shipped regions are missing"
    other = load_region(shipped[0])
    path = cont.save_container(collected[0], tmp_path / "local_data.npz")
    with pytest.raises(DLEError, match=f"stale container.*dle-sumo collect {other.id}"):
        cont.load_container(path, other, build_lane_graph(other.net_file))


def test_node_count_mismatch_is_refused(collected, region, graph, tmp_path):
    c = collected[0]
    meta = {**c.meta, "n_nodes": c.n_nodes - 1}
    keys = c.node_keys[:-1]
    short = cont.Container(meta, keys, {k: v[:-1] for k, v in c.sums.items()})
    path = cont.save_container(short, tmp_path / "short.npz")
    with pytest.raises(DLEError, match=r"lane nodes.*dle-sumo collect"):
        cont.load_container(path, region, graph)


@pytest.mark.parametrize("damage", ["garbage", "truncated", "empty"])
def test_broken_file_gives_a_clear_error(collected, tmp_path, damage):
    path = cont.save_container(collected[0], tmp_path / "local_data.npz")
    data = path.read_bytes()
    path.write_bytes({"garbage": b"not a zip" * 10, "truncated": data[: len(data) // 2],
                      "empty": b""}[damage])  # fmt: skip
    with pytest.raises(DLEError, match=r"malformed or truncated.*dle-sumo collect"):
        cont.read_container(path)


def test_container_without_meta_is_refused(tmp_path):
    path = tmp_path / "x.npz"
    np.savez(path, stats=np.zeros((3, N_STATS)))
    with pytest.raises(DLEError, match="lacks meta"):
        cont.read_container(path)


def test_interrupted_write_keeps_the_previous_container(collected, tmp_path, monkeypatch):
    path = cont.save_container(collected[0], tmp_path / "local_data.npz")
    before = path.read_bytes()

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(zipfile.ZipFile, "writestr", interrupted)
    with pytest.raises(KeyboardInterrupt):
        cont.save_container(collected[0], path)
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["local_data.npz"]


def test_cli_collect_and_from_fcd(collected, region, tmp_path, capsys):
    out = tmp_path / "c.npz"
    args = ["collect", str(region.folder), "--runs", "1", "--seconds", "10", "--quiet"]
    assert cli.main([*args, "--out", str(out)]) == 0
    assert "vehicle-s per wall s" in capsys.readouterr().out
    assert cont.read_container(out).meta["settings"]["seconds"] == 10
    fcd = collected[2]
    assert cli.main(["collect", str(region.folder), "--from-fcd", str(fcd), "--out", str(out)]) == 0
    bad = tmp_path / "bad.xml"
    bad.write_text("<fcd-export><timestep time='0'><vehicle id='a'")
    assert cli.main(["collect", str(region.folder), "--from-fcd", str(bad), "--out", str(out)]) == 2
    assert "malformed FCD XML" in capsys.readouterr().err


def _snap(rows, dt=0.1):
    from dle_sumo.local.aggregate import Snapshot

    ids, lanes, pos, speed = zip(*rows, strict=True) if rows else ((), (), (), ())
    return Snapshot(dt, list(ids), list(lanes), np.array(pos, float), np.array(speed, float),
                    np.full(len(rows), 90.0))  # fmt: skip


def test_event_rules_on_hand_made_snapshots(region, graph):
    """Left/right lane changes, the new follower's gap, and a yielding vs a non-yielding entry."""
    import sumolib

    from dle_sumo.local.aggregate import GAP_CAP, Aggregator

    net = sumolib.net.readNet(str(region.net_file), withInternal=True)
    via = next(c for c in net.getLane("side_in_0").getOutgoing()).getViaLaneID()
    side_end = net.getLane("side_in_0").getLength()
    agg = Aggregator(region.net_file, graph)
    # a: changes left at 100 m in front of follower f (80 m, 10 m/s): gap 2 s; then right.
    agg.add(_snap([("a", "main_w_0", 100, 10), ("f", "main_w_1", 80, 10)]))
    agg.add(_snap([("a", "main_w_1", 100, 10), ("f", "main_w_1", 81, 10)]))
    agg.add(_snap([("a", "main_w_0", 101, 10), ("f", "main_w_1", 82, 10)]))
    s = agg.sums
    node = graph.node_at
    assert s["lc_out_left"][node("main_w_0", 100)] == 1
    assert s["lc_in"][node("main_w_1", 100)] == 1
    assert s["gap_min"][node("main_w_1", 100)] == pytest.approx(1.9)  # (100 - 81) / 10
    assert s["lc_out_right"][node("main_w_1", 100)] == 1
    assert s["gap_min"][node("main_w_0", 101)] == GAP_CAP  # nobody behind on lane 0
    # b stops at the stop line, then enters; c enters at speed with a foe 3 s away.
    foe_pos = net.getLane("main_w_0").getLength() - 30.0
    agg.new_run()
    agg.add(_snap([("b", "side_in_0", side_end - 2, 0.0)]))
    agg.add(_snap([("b", via, 0.5, 1.0)]))
    agg.add(_snap([("c", "side_in_0", side_end - 1, 8.0), ("m", "main_w_0", foe_pos, 10)]))
    agg.add(_snap([("c", via, 0.5, 8.0), ("m", "main_w_0", foe_pos + 1, 10)]))
    assert s["entries"].sum() == 2 and s["non_yield"].sum() == 1
    assert s["gap_min"][node("side_in_0", side_end - 1)] == pytest.approx(2.9)  # 29 m / 10 m/s


def test_fcd_gzip_and_foreign_fcd(collected, region, graph, tmp_path):
    import gzip

    fcd = collected[2]
    packed = tmp_path / "run.fcd.xml.gz"
    packed.write_bytes(gzip.compress(fcd.read_bytes()))
    plain = collect_fcd(region, [fcd], graph)
    np.testing.assert_array_equal(collect_fcd(region, [packed], graph).sums["lc_in"],
                                  plain.sums["lc_in"])  # fmt: skip
    foreign = tmp_path / "foreign.xml"
    foreign.write_text(
        '<fcd-export><timestep time="0"><vehicle id="a" x="0" y="0" angle="90" speed="1" '
        'pos="1" lane="nowhere_0"/></timestep></fcd-export>'
    )
    with pytest.raises(DLEError, match="FCD from another net"):
        collect_fcd(region, [foreign], graph)
    lacking = tmp_path / "lacking.xml"
    lacking.write_text('<fcd-export><timestep time="0"><vehicle id="a" x="0" y="0"/></timestep>'
                       "</fcd-export>")  # fmt: skip
    with pytest.raises(DLEError, match="lacks attribute 'lane'"):
        collect_fcd(region, [lacking], graph)


def test_saved_container_is_readable_by_others(collected, tmp_path):
    import os
    import stat

    mask = os.umask(0o022)
    try:
        path = cont.save_container(collected[0], tmp_path / "local_data.npz")
    finally:
        os.umask(mask)
    assert stat.S_IMODE(path.stat().st_mode) == 0o644
