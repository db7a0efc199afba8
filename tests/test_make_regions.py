"""make-regions: valid regions over many seeds, byte-identical reruns, bad ranges refused,
nothing half-written, and the shipped route files still made by the shared conventions.

The default run keeps collection short (1 run of 20 s) and skips the ranking, except one
small ranking run; the bad-input table is in tests/bad_input_sweep.py.
"""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest
import sumolib

from dle_sumo import cli
from dle_sumo.errors import DLEError
from dle_sumo.experiments import make_regions as gen
from dle_sumo.regions import NETWORKS_DIR, load_region
from dle_sumo.regions.ranges import MergeRanges, TJunctionRanges
from dle_sumo.regions.registry import FAMILIES

SHORT = {"collect_runs": 1, "collect_seconds": 20.0, "check_episodes": 0}
SEEDS = range(10)  # the default run; -m slow: SLOW_SEEDS
SLOW_SEEDS = range(10, 60)


def files_of(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file()}  # fmt: skip


def _ego_route_drivable(region) -> None:
    net = sumolib.net.readNet(str(region.net_file))
    edges = [net.getEdge(e) for e in region.ego.route]  # raises if an edge is missing
    for a, b in zip(edges, edges[1:], strict=False):
        assert b in a.getOutgoing(), f"{a.getID()} does not lead to {b.getID()}"
    assert sum(e.getLength() for e in edges) > region.horizon * region.speed_limit
    lanes = edges[0].getLaneNumber()
    assert region.ego.depart_lanes == tuple(range(lanes))


@pytest.mark.parametrize("family", sorted(FAMILIES))
def test_regions_over_seeds_build_and_load(family, tmp_path):
    _build_and_load(family, SEEDS, tmp_path)


@pytest.mark.slow
@pytest.mark.parametrize("family", sorted(FAMILIES))
def test_regions_over_many_seeds_build_and_load(family, tmp_path):
    _build_and_load(family, SLOW_SEEDS, tmp_path)


def _build_and_load(family: str, seeds, tmp_path: Path) -> None:
    """netconvert succeeds, the manifest loads, the ego route exists and is drivable, and
    the env accepts every region (it checks the route and windows against the net)."""
    from dle_sumo.env.dle_env import DLESumoEnv

    folders = []
    for seed in seeds:
        cfg = gen.GenerateConfig(family=family, count=2, seed=seed, **SHORT)
        for k, region_id in enumerate(cfg.ids):
            values = gen.sample_values(cfg, k, [])
            region = gen.write_region(
                tmp_path / region_id, region_id, family, values, gen.pair_name(cfg)
            )
            _ego_route_drivable(region)
            assert region.pair == f"{family}_s{seed}" and region.id == region_id
            assert not region.study  # never a shipped pair, nor in the study
            assert b"generated on" not in region.net_file.read_bytes()[:400]
            folders.append(str(region.folder))
    DLESumoEnv(region=folders).close()
    positions = {load_region(f).global_position for f in folders}
    assert len(positions) == len(folders)


@pytest.fixture(scope="module")
def generated(tmp_path_factory) -> dict[str, Path]:
    """Two regions per family, complete (local data), without the ranking."""
    base = tmp_path_factory.mktemp("gen")
    out = {}
    for family in sorted(FAMILIES):
        cfg = gen.GenerateConfig(family=family, count=2, seed=3, **SHORT)
        gen.generate(cfg, base / family, log=lambda _: None)
        out[family] = base / family
    return out


def test_folders_are_complete(generated):
    for family, folder in generated.items():
        marker = json.loads((folder / gen.MARKER).read_text())
        assert marker["family"] == family and len(marker["regions"]) == 2
        assert sorted(p.name for p in folder.iterdir()) == marker["files"]
        for region_id in marker["regions"]:
            names = {p.name for p in (folder / region_id).iterdir()}
            assert names == {
                "plain.nod.xml", "plain.edg.xml", "plain.con.xml", "net.net.xml",
                "routes.rou.xml", "region.toml", "local_data.npz", "sampled.json",
            }  # fmt: skip
        assert not list(folder.parent.glob(".*.tmp"))


@pytest.mark.parametrize("family", sorted(FAMILIES))
def test_env_passes_check_env_on_a_generated_region(generated, family):
    import gymnasium as gym
    from gymnasium.utils.env_checker import check_env

    from dle_sumo.env import ENV_ID

    folder = sorted(p for p in generated[family].iterdir() if p.is_dir())[0]
    env = gym.make(ENV_ID, region=str(folder), local_data=True)
    try:
        check_env(env.unwrapped, skip_render_check=True, skip_close_check=True)
    finally:
        env.close()


def test_scripted_policies_drive_a_generated_region(generated):
    """check-regions' and play's scripted policies find the region through the env (a
    generated id names no shipped folder)."""
    import gymnasium as gym

    from dle_sumo.env import ENV_ID
    from dle_sumo.experiments.play import play, scripted_driver

    folder = sorted(p for p in generated["merge"].iterdir() if p.is_dir())[1]
    env = gym.make(ENV_ID, region=str(folder))
    try:
        (episode,) = play(env, scripted_driver("anticipate"), str(folder), [0], max_steps=5)
    finally:
        env.close()
    assert episode["episode"]["steps"] == 5


def test_same_seed_rewrites_the_same_folders_byte_for_byte(generated, tmp_path):
    cfg = gen.GenerateConfig(family="tjunction", count=2, seed=3, **SHORT)
    gen.generate(cfg, tmp_path / "again", log=lambda _: None)
    assert files_of(tmp_path / "again") == files_of(generated["tjunction"])
    # region k does not depend on --count; another seed gives other regions
    gen.generate(gen.GenerateConfig(family="tjunction", count=1, seed=3, **SHORT),
                 tmp_path / "one", log=lambda _: None)  # fmt: skip
    one = files_of(tmp_path / "one" / "tjunction_s3_000")
    assert one == files_of(generated["tjunction"] / "tjunction_s3_000")
    other = gen.sample_values(gen.GenerateConfig(family="tjunction", count=1, seed=4), 0, [])
    assert other != gen.sample_values(cfg, 0, [])


def test_the_ranking_is_written_and_reproducible(tmp_path):
    runs = []
    for name in ("a", "b"):
        cfg = gen.GenerateConfig(family="merge", count=2, seed=1, collect_runs=1,
                                 collect_seconds=10.0, check_episodes=2)  # fmt: skip
        report = gen.generate(cfg, tmp_path / name, log=lambda _: None)
        runs.append(files_of(tmp_path / name))
    assert runs[0] == runs[1]
    ranking = json.loads(runs[0]["ranking.json"])
    assert [r["region"] for r in ranking["results"]] == list(cfg.ids)
    for res in ranking["results"]:
        assert res["winner"] in (None, *res["policies"]) and res["ahead"] in res["policies"]
        assert all(s["episodes"] == 2 for s in res["policies"].values())
    assert "best scripted policy" in report["ranking"]


def test_rerun_replaces_an_earlier_output_and_a_failure_keeps_it(generated, tmp_path, monkeypatch):
    out = tmp_path / "out"
    cfg = gen.GenerateConfig(family="merge", count=1, seed=0, **SHORT)
    gen.generate(cfg, out, log=lambda _: None)
    gen.generate(gen.GenerateConfig(family="merge", count=2, seed=0, **SHORT), out,
                 log=lambda _: None)  # fmt: skip
    assert len(json.loads((out / gen.MARKER).read_text())["regions"]) == 2
    before = files_of(out)

    def fail(region, cfg, progress=False):
        raise DLEError("collection failed (test)")

    monkeypatch.setattr(gen, "collect_region", fail)
    with pytest.raises(DLEError, match="collection failed"):
        gen.generate(gen.GenerateConfig(family="merge", count=3, seed=9, **SHORT), out,
                     log=lambda _: None)  # fmt: skip
    assert files_of(out) == before
    assert [p.name for p in tmp_path.iterdir()] == ["out"]  # no temporary left


# -- ranges ---------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("family", "overrides", "parts"),
    [
        ("merge", {"merge_length": (300.0, 100.0)}, ("merge_length", "empty (low > high)")),
        ("merge", {"main_lanes": (0, 2)}, ("main_lanes", "[1, 5]", "got 0")),
        ("tjunction", {"opp_lanes": (0, 0)}, ("opp_lanes", "got 0")),
        ("merge", {"ramp_length": (100.0, 600.0)}, ("ramp longer than the road", "<= 350")),
        ("tjunction", {"side_length": (100.0, 400.0)}, ("side road longer than the road",)),
        ("tjunction", {"side_angle": (-40.0, 40.0)}, ("side roads cross",)),
        ("merge", {"tau": (float("nan"), 1.0)}, ("tau", "finite", "nan")),
        ("merge", {"main_lanes": (2.5, 3)}, ("main_lanes", "whole numbers")),
        ("merge", {"speed_limit": (10.0, 30.0)}, ("speed_limit", "got 30.0")),
        ("merge", {"side_length": (1.0, 2.0)}, ("no such merge range", "ramp_length")),
    ],
)
def test_bad_ranges_are_refused_in_one_line(family, overrides, parts):
    with pytest.raises(DLEError) as e:
        FAMILIES[family].ranges().with_overrides(overrides)
    message = str(e.value)
    assert "\n" not in message
    for part in parts:
        assert part in message, message


def test_default_ranges_span_the_shipped_styles():
    """The shipped regions' values lie inside the default ranges (the generator can make
    regions like them, and others)."""
    m, t = MergeRanges(), TJunctionRanges()
    for name, value in {
        "main_keep_right": 5,
        "ramp_keep_right": 10,
        "ramp_speed_gain": 20,
        "ramp_left_share": 1,
        "merge_length": 170,
        "main_vph": 1200,
    }.items():
        assert m.__getattribute__(name)[0] <= value <= m.__getattribute__(name)[1], name
    for name, value in {
        "left_share": 0.85,
        "side_timegap": 1.0,
        "side_ignore_foe": 0.05,
        "junction_spacing": 400,
        "side_length": 240,
    }.items():
        assert t.__getattribute__(name)[0] <= value <= t.__getattribute__(name)[1], name


def test_local_data_is_collected_as_for_the_shipped_regions():
    from dle_sumo.local import collect

    assert (gen.COLLECT_RUNS, gen.COLLECT_SECONDS, gen.COLLECT_SEED) == (
        collect.DEFAULT_RUNS, collect.DEFAULT_SECONDS, collect.DEFAULT_SEED,
    )  # fmt: skip


def test_cli_refuses_a_foreign_out_and_writes_nothing(tmp_path, capsys):
    (tmp_path / "mine.txt").write_text("keep me")
    argv = ["make-regions", "--family", "merge", "--count", "1", "--out", str(tmp_path),
            "--check-episodes", "0"]  # fmt: skip
    assert cli.main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "'mine.txt', which make-regions did not write" in err
    assert [p.name for p in tmp_path.iterdir()] == ["mine.txt"]


# -- the shipped route files ----------------------------------------------------------------
def test_shipped_route_files_are_what_the_shared_conventions_write(tmp_path):
    spec = importlib.util.spec_from_file_location(
        "generate_routes", NETWORKS_DIR / "generate_routes.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    module.HERE = tmp_path
    for name, style in module.MERGE.items():
        (tmp_path / name).mkdir()
        module.merge(name, style)
    for name, style in module.TJ.items():
        (tmp_path / name).mkdir()
        module.tjunction(name, style)
    for name in [*module.MERGE, *module.TJ]:
        shipped = (NETWORKS_DIR / name / "routes.rou.xml").read_bytes()
        assert (tmp_path / name / "routes.rou.xml").read_bytes() == shipped, name


# -- a family with a latent field: tjunction_hidden -----------------------------------------
def _flows(path: Path, prefix: str = "tjunction_hidden") -> list[str]:
    """A route file's flow lines, its driver groups' prefix replaced by ``tjunction_hidden``."""
    lines = path.read_text().replace(prefix, "tjunction_hidden").splitlines()
    return [line.strip() for line in lines if "<flow " in line]


def test_the_hidden_family_samples_its_latent_and_pins_the_last_regions(tmp_path):
    """The shipped hidden pair's road and traffic (the same flows as its route file, av
    split included), the sampled pull_out probability in each manifest, the pinned values
    on the last regions (0.9 outside the training range), the same files for the same
    seed, and a region k before the pinned ones as without pins."""
    assert FAMILIES["tjunction_hidden"].latent == "pull_out_prob"
    cfg = gen.GenerateConfig("tjunction_hidden", count=3, seed=0, latent_last=(0.3, 0.9), **SHORT)
    regions = []
    for k, region_id in enumerate(cfg.ids):
        values = gen.sample_values(cfg, k, [])
        regions.append(gen.write_region(tmp_path / region_id, region_id, cfg.family, values,
                                        gen.pair_name(cfg)))  # fmt: skip
    probs = [r.behaviours[0].prob for r in regions]
    assert 0.0 <= probs[0] <= 0.6 and probs[1:] == [0.3, 0.9]
    assert probs[0] == json.loads((regions[0].folder / "sampled.json").read_text())["pull_out_prob"]
    for region in regions:
        (behaviour,) = region.behaviours
        assert behaviour.kind == "pull_out" and (behaviour.within, behaviour.wait_range) == (
            (25.0, 50.0), 15.0,
        )  # fmt: skip
        assert all(d.startswith(f"{region.id}_side_") for d in behaviour.drivers)
        assert {t for t in behaviour.targets if t != "ego"} and all(
            t.startswith(f"{region.id}_av_") for t in behaviour.targets - {"ego"}
        )
        assert region.hidden_context and region.rules == ("A", "C") and not region.study
        none = {"pull_out": 0.0, "cut_in": 0.0, "tailgate": 0.0, "cut_behind": 0.0}
        assert region.latent == {**none, "pull_out": behaviour.prob}
        shipped = NETWORKS_DIR / "tjunction_hidden_1"
        assert _flows(region.route_file, region.id) == _flows(shipped / "routes.rou.xml")
        assert (region.folder / "plain.edg.xml").read_text().split("<edges>")[1] == (
            NETWORKS_DIR / "tjunction_1" / "plain.edg.xml"
        ).read_text().split("<edges>")[1]
    assert len({r.global_position for r in regions}) == 3  # GM still routes by it
    again = gen.GenerateConfig("tjunction_hidden", count=3, seed=0, latent_last=(0.3, 0.9))
    assert [gen.sample_values(again, k, []) for k in range(3)] == [
        gen.sample_values(cfg, k, []) for k in range(3)
    ]
    unpinned = gen.GenerateConfig("tjunction_hidden", count=1, seed=0)
    assert gen.sample_values(unpinned, 0, []) == gen.sample_values(cfg, 0, [])
    assert gen.settings(cfg)["latent_last"] == [0.3, 0.9]
    assert "latent_last" not in gen.settings(gen.GenerateConfig("merge", count=1))


@pytest.mark.parametrize(
    ("family", "values", "parts"),
    [
        ("merge", (0.3,), ("--latent-last", "family merge has no latent field")),
        ("tjunction_hidden", (1.5,), ("pull_out_prob", "in [0, 1]", "got 1.5")),
        ("tjunction_hidden", (float("nan"),), ("pull_out_prob", "finite", "nan")),
        ("tjunction_hidden", (0.2, float("inf")), ("pull_out_prob", "finite", "inf")),
        ("tjunction_hidden", ("0.3",), ("must be numbers", "'0.3'")),
        ("tjunction_hidden", (0.1, 0.2, 0.3), ("3 values for 2 regions",)),
    ],
)
def test_bad_latent_pins_are_refused_in_one_line(family, values, parts):
    with pytest.raises(DLEError) as e:
        gen.GenerateConfig(family, count=2, latent_last=values)
    message = str(e.value)
    assert "\n" not in message
    for part in parts:
        assert part in message, message


def test_cli_refuses_a_pin_on_a_family_without_a_latent_and_writes_nothing(tmp_path, capsys):
    out = tmp_path / "gen"
    for pin, part in (("0.3", "has no latent field"), ("0.3,x", "expected numbers")):
        argv = ["make-regions", "--family", "merge", "--count", "1", "--out", str(out),
                "--latent-last", pin]  # fmt: skip
        assert cli.main(argv) == 2
        err = capsys.readouterr().err.strip()
        assert "\n" not in err and part in err and "--latent-last" in err
    assert not out.exists()


def test_a_family_latent_must_be_one_of_its_ranges():
    from dle_sumo.regions.families import tjunction
    from dle_sumo.regions.registry import Family

    with pytest.raises(DLEError, match="latent 'pull_out' is none of its ranges"):
        Family("tjunction", TJunctionRanges, tjunction, code=9, latent="pull_out")
