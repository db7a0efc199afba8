"""Region folders sealed (issue 25): what a region folder names stays inside it, after
SUMO's expansion and with symlinks followed; no output over its own files or an input.
The one-line refusals are cases of tests/bad_input_sweep.py; these check the mechanisms."""

from __future__ import annotations

import errno
import re
import subprocess
import xml.etree.ElementTree as ET
from pathlib import Path
from unittest import mock

import pytest

from dle_sumo import cli
from dle_sumo.errors import DLEError
from dle_sumo.regions import load_region
from dle_sumo.regions.manifest import _BOOL, ALLOWED_SUMO_OPTIONS, _WordsOr, sumo_option_pairs
from dle_sumo.sim.binaries import sumo_binary, sumo_error
from dle_sumo.sim.netconvert import netconvert_options, netconvert_words

FCD = (
    '<fcd-export><timestep time="0.0"><vehicle id="v1" x="0" y="0" angle="90" speed="5" '
    'pos="10" lane="AB_0"/></timestep><timestep time="1.0"><vehicle id="v1" x="0" y="0" '
    'angle="90" speed="5" pos="15" lane="AB_0"/></timestep></fcd-export>'
)


def test_every_allowed_sumo_option_is_sumos_with_a_rule_of_its_type(tmp_path):
    """The allowlist against SUMO's own option table: each option exists, a BOOL has the
    true/false rule, a number a range, a word a set of words or words-or-a-number."""
    template = tmp_path / "sumo.xml"
    subprocess.run([sumo_binary("sumo"), "--save-template", str(template)], check=True)
    kinds = {elem.tag: elem.get("type") for section in ET.parse(template).getroot()
             for elem in section}  # fmt: skip
    for option, rule in ALLOWED_SUMO_OPTIONS.items():
        kind = kinds.get(option)
        assert kind is not None, f"SUMO has no --{option}"
        if kind == "BOOL":
            assert rule is _BOOL, option
        elif kind in ("FLOAT", "TIME", "INT"):
            assert isinstance(rule, tuple) and rule[0] < rule[1], option
        else:
            assert isinstance(rule, _WordsOr) or isinstance(rule, frozenset) and rule != _BOOL, (
                option
            )


def test_sumo_options_pair_as_sumo_reads_them():
    pairs = sumo_option_pairs(
        ["--scale=2", "--time-to-teleport", "-1", "--eager-insert", "--collision.action", "warn"],
        Path("region.toml"),
    )
    assert pairs == [
        ("--scale", "2"), ("--time-to-teleport", "-1"), ("--eager-insert", None),
        ("--collision.action", "warn"),
    ]  # fmt: skip


def test_allowed_values_load(region_copy):
    path = region_copy / "region.toml"
    options = '["--scale", "1.5", "--eager-insert", "--lateral-resolution", "-1"]'
    path.write_text(
        path.read_text().replace("warmup = 20.0", f"warmup = 20.0\nsumo_options = {options}")
    )
    assert load_region(region_copy).sumo_options[:2] == ("--scale", "1.5")


def _with_options(folder: Path, options: str) -> None:
    path = folder / "region.toml"
    path.write_text(
        path.read_text().replace("warmup = 20.0", f"warmup = 20.0\nsumo_options = {options}")
    )


@pytest.mark.parametrize(
    ("options", "expect"),
    [
        ('["--default.departspeed", "banana"]', "departspeed must be one of avg, desired, last"),
        ('["--default.departspeed", "-1"]', "departspeed must be finite and in [0, 100]"),
        ('["--default.emergencydecel", "nan"]', "emergencydecel must be finite and in (0, 100]"),
        ('["--default.emergencydecel", "0"]', "emergencydecel must be finite and in (0, 100]"),
        ('["--default.departlane", "1.5"]', "departlane must be one of allowed, best, best_prob"),
        ('["--default.carfollowmodel", "PWagner2011"]', "carfollowmodel must be one of ACC,"),
        ('["--default.carfollowmodel", "CC"]', "carfollowmodel must be one of ACC,"),
    ],
)
def test_word_or_number_options_take_only_what_sumo_reads(region_copy, options, expect):
    _with_options(region_copy, options)
    with pytest.raises(DLEError, match=re.escape(expect)):
        load_region(region_copy)


@pytest.mark.parametrize(
    "value",
    ['["--default.departspeed", "desired"]', '["--default.departspeed", "3.5"]',
     '["--default.departlane", "best"]', '["--default.departlane", "1"]',
     '["--default.emergencydecel", "decel"]', '["--default.emergencydecel", "9"]',
     '["--default.carfollowmodel", "EIDM"]'],
)  # fmt: skip
def test_sumos_words_and_numbers_load(region_copy, value):
    _with_options(region_copy, value)
    assert load_region(region_copy).sumo_options[1] == value.split('"')[3]


def test_sumo_reported_folds_libsumos_lines_into_one(tmp_path):
    """libsumo's exception for an entity it cannot read spans three lines."""
    from types import SimpleNamespace

    from dle_sumo.sim.session import sumo_reported

    text = "entity 'ext' not found\n In file 'r.rou.xml'\n At line/column 28/6.\n"
    with pytest.raises(DLEError) as e, sumo_reported(SimpleNamespace(folder=tmp_path)):
        raise RuntimeError(text)
    assert str(e.value) == (
        f"SUMO failed to start for {tmp_path}: entity 'ext' not found; In file 'r.rou.xml'; "
        "At line/column 28/6."
    )


def test_sublane_with_sl2015_loads(region_copy):
    routes = region_copy / "routes.rou.xml"
    routes.write_text(routes.read_text().replace('id="ego"', 'id="ego" laneChangeModel="SL2015"'))
    path = region_copy / "region.toml"
    text = 'warmup = 20.0\nsumo_options = ["--lateral-resolution", "0.8"]'
    path.write_text(path.read_text().replace("warmup = 20.0", text))
    assert load_region(region_copy).sumo_options == ("--lateral-resolution", "0.8")


def test_netconvert_options_come_from_netconverts_own_table():
    table = netconvert_options(sumo_binary("netconvert"))
    assert table["--output"].name == table["--sumo-output"].name == "output-file"
    assert table["--output-file"].writes and table["--log"].writes
    assert table["--plain-output-prefix"].writes and table["--save-configuration"].writes
    assert not table["--node-files"].writes and table["--node-files"].kind == "FILE"
    assert not table["--no-turnarounds"].writes


def test_an_output_through_a_symlink_to_the_manifest_is_refused(region_copy):
    (region_copy / "alias.net.xml").symlink_to(region_copy / "region.toml")
    line = region_copy.joinpath("region.toml").read_text().split('netconvert = "')[1]
    line = line.split('"')[0].replace("net.net.xml", "alias.net.xml")
    with pytest.raises(DLEError, match="over region.toml"):
        netconvert_words(line, region_copy, region_copy / "region.toml")


def test_build_net_still_rebuilds_the_net(region_copy, capsys):
    net = region_copy / "net.net.xml"
    net.write_text("stale")
    assert cli.main(["build-net", str(region_copy)]) == 0
    assert "<edge" in net.read_text() and "rebuilt" in capsys.readouterr().out


def test_sumo_error_is_the_first_error_with_its_continuation():
    text = (
        "Warning: x\nError: On processing option '--foo':\n No option with the name 'foo' "
        "exists.\nError: Could not parse commandline options.\nQuitting (on error).\n"
    )
    assert sumo_error(text) == (
        "Error: On processing option '--foo': No option with the name 'foo' exists."
    )
    assert sumo_error("Quitting (on error).") == ""


def test_collect_replaces_a_symlinked_container_not_what_it_points_to(region_copy, tmp_path):
    """The default --out, local_data.npz, a symlink out of the folder: the atomic write
    replaces the link; the file outside stays as it was."""
    outside = tmp_path / "outside.npz"
    outside.write_bytes(b"outside")
    (region_copy / "local_data.npz").symlink_to(outside)
    (tmp_path / "a.fcd.xml").write_text(FCD)
    assert cli.main(["collect", str(region_copy), "--from-fcd", str(tmp_path / "a.fcd.xml")]) == 0
    assert outside.read_bytes() == b"outside"
    assert not (region_copy / "local_data.npz").is_symlink()


def test_a_full_disk_leaves_the_old_container_and_no_temporary(region_copy, tmp_path, capsys):
    out = tmp_path / "out.npz"
    out.write_bytes(b"the old container")
    (tmp_path / "a.fcd.xml").write_text(FCD)
    full = OSError(errno.ENOSPC, "No space left on device")
    argv = [
        "collect",
        str(region_copy),
        "--from-fcd",
        str(tmp_path / "a.fcd.xml"),
        "--out",
        str(out),
    ]
    with mock.patch("os.fsync", side_effect=full):
        assert cli.main(argv) == 2
    assert "No space left on device" in capsys.readouterr().err
    assert out.read_bytes() == b"the old container"
    assert not list(tmp_path.glob(".*.tmp"))
