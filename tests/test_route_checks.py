"""The route-file checks that `dle-sumo regions` and the env share: each bad route file is
refused in one line naming the route file and its line."""

from __future__ import annotations

import re

import pytest

from dle_sumo import cli
from dle_sumo.env.dle_env import DLESumoEnv
from dle_sumo.errors import DLEError
from dle_sumo.regions import load_region, shipped_region_folders

EGO = '<vType id="ego" accel="3" decel="5" length="5" maxSpeed="20" carFollowModel="IDM"/>'
CAR = '<vType id="car" accel="3" decel="5" tau="1.5" minGap="5" carFollowModel="IDM"/>'
FLOW = '<flow id="f" type="car" from="AB" to="BC" begin="0" end="100000" vehsPerHour="900"/>'


def write_routes(folder, *lines: str) -> str:
    """The region's route file as these lines inside <routes>; its path."""
    path = folder / "routes.rou.xml"
    path.write_text("\n".join(["<routes>", *lines, "</routes>"]) + "\n")
    return str(path)


def refused_by_regions(folder, capsys) -> str:
    """`dle-sumo regions FOLDER`'s one error line (exit 2)."""
    assert cli.main(["regions", str(folder)]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), lines
    return lines[0]


def test_the_shipped_route_files_pass(capsys):
    assert cli.main(["regions"]) == 0
    err = capsys.readouterr().err
    assert f"checked {len(shipped_region_folders())} region(s)" in err


def test_malformed_xml_names_file_and_line(region_copy, capsys):
    path = write_routes(region_copy, EGO, CAR, '<flow id="f" type="car"', FLOW)
    line = refused_by_regions(region_copy, capsys)
    assert f"{path}:5: malformed route file (not well-formed" in line, line


def test_an_ego_vtype_inside_a_comment_does_not_count(region_copy, capsys):
    path = write_routes(region_copy, f"<!-- {EGO} -->", CAR, FLOW)
    line = refused_by_regions(region_copy, capsys)
    assert f"{path}: no vType 'ego' for the ego (field 'ego.vtype' of " in line
    assert "line 2 has it only inside an XML comment" in line, line


def test_a_missing_ego_vtype(region_copy, capsys):
    path = write_routes(region_copy, EGO.replace('"ego"', '"eg0"'), CAR, FLOW)
    line = refused_by_regions(region_copy, capsys)
    assert f"{path}: no vType 'ego' for the ego" in line and "did you mean 'eg0'?" in line


def test_an_ego_of_sumos_own_vtype_passes(region_copy):
    write_routes(region_copy, CAR, FLOW)
    manifest = region_copy / "region.toml"
    manifest.write_text(manifest.read_text() + 'vtype = "DEFAULT_VEHTYPE"\n')
    assert load_region(region_copy).ego.vtype == "DEFAULT_VEHTYPE"


def test_a_flows_unknown_vtype(region_copy, capsys):
    path = write_routes(region_copy, EGO, CAR, FLOW.replace('type="car"', 'type="cars"'))
    line = refused_by_regions(region_copy, capsys)
    assert f"{path}:4: flow 'f' names vType 'cars', which routes.rou.xml does not define" in line
    assert "(did you mean 'car'?)" in line


def test_a_vtype_distributions_unknown_member(region_copy, capsys):
    dist = '<vTypeDistribution id="mix" vTypes="car truck"/>'
    path = write_routes(region_copy, EGO, CAR, dist, FLOW.replace('type="car"', 'type="mix"'))
    line = refused_by_regions(region_copy, capsys)
    assert f"{path}:4: vTypeDistribution 'mix' names vType 'truck'" in line, line


def test_a_flows_unknown_route(region_copy, capsys):
    flow = FLOW.replace('from="AB" to="BC"', 'route="r_main"')
    path = write_routes(region_copy, EGO, CAR, '<route id="r_man" edges="AB BC"/>', flow)
    line = refused_by_regions(region_copy, capsys)
    assert f"{path}:5: flow 'f' names route 'r_main'" in line and "did you mean 'r_man'" in line


@pytest.mark.parametrize(
    ("flow", "edge"),
    [
        (FLOW.replace('from="AB"', 'from="XB"'), "XB"),
        (FLOW.replace('to="BC"', 'via="CD" to="BC"'), "CD"),
    ],
)
def test_a_flows_edge_not_in_the_net(region_copy, capsys, flow, edge):
    path = write_routes(region_copy, EGO, CAR, flow)
    line = refused_by_regions(region_copy, capsys)
    assert f"{path}:4: flow 'f' names edge '{edge}', which is not in the net" in line, line


def test_a_routes_edge_not_in_the_net(region_copy, capsys):
    flow = FLOW.replace('from="AB" to="BC"', 'route="r"')
    path = write_routes(region_copy, EGO, CAR, '<route id="r" edges="AB BX"/>', flow)
    line = refused_by_regions(region_copy, capsys)
    assert f"{path}:4: route 'r' names edge 'BX', which is not in the net" in line, line


def test_an_inline_routes_depart_lane_not_on_its_edge(region_copy, capsys):
    vehicle = (
        '<vehicle id="v" type="car" depart="3" departLane="2"><route edges="AB BC"/></vehicle>'
    )
    path = write_routes(region_copy, EGO, CAR, FLOW, vehicle)
    line = refused_by_regions(region_copy, capsys)
    assert f"{path}:5: vehicle 'v' departs on lane 2 of edge 'AB', which has 2 lanes (0..1)" in line


def test_the_env_refuses_with_the_same_line(region_copy, capsys):
    write_routes(region_copy, EGO, CAR, FLOW.replace("vehsPerHour", 'departLane="7" vehsPerHour'))
    expected = refused_by_regions(region_copy, capsys).removeprefix("error: ")
    with pytest.raises(DLEError) as e:
        DLESumoEnv(region=str(region_copy)).close()
    assert str(e.value) == expected and re.search(
        r"rou\.xml:4: flow 'f' departs on lane 7", expected
    )
