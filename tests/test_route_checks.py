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


@pytest.mark.parametrize(
    ("route", "expect"),
    [
        (
            '<route id="r" edges="BC AB"/>',
            "4: route 'r': edge 'BC' is not connected to the next edge 'AB'",
        ),
        ('<route id="r" edges="AB BC AB"/>', "4: route 'r': edge 'BC' is not connected"),
    ],
)
def test_a_routes_edges_not_connected(region_copy, capsys, route, expect):
    flow = FLOW.replace('from="AB" to="BC"', 'route="r"')
    path = write_routes(region_copy, EGO, CAR, route, flow)
    assert f"{path}:{expect}" in refused_by_regions(region_copy, capsys)


def test_an_unused_disconnected_route_passes_as_in_sumo(region_copy, capsys):
    write_routes(region_copy, EGO, CAR, '<route id="spare" edges="BC AB"/>', FLOW)
    assert cli.main(["regions", str(region_copy)]) == 0


def test_a_flow_with_no_path_from_to(region_copy, capsys):
    path = write_routes(
        region_copy, EGO, CAR, FLOW.replace('from="AB" to="BC"', 'from="BC" to="AB"')
    )
    line = refused_by_regions(region_copy, capsys)
    assert f"{path}:4: flow 'f': no path in the net from edge 'BC' to 'AB'" in line, line


def test_an_inline_route_not_connected(region_copy, capsys):
    vehicle = '<vehicle id="v" type="car" depart="3"><route edges="BC AB"/></vehicle>'
    path = write_routes(region_copy, EGO, CAR, FLOW, vehicle)
    line = refused_by_regions(region_copy, capsys)
    assert f"{path}:5: vehicle 'v': edge 'BC' is not connected to the next edge 'AB'" in line


@pytest.mark.parametrize(
    ("lines", "expect"),
    [
        (
            (EGO.replace('"IDM"', '"NOPE"'), CAR, FLOW),
            r":2: vType 'ego' has carFollowModel 'NOPE', which SUMO refuses",
        ),
        (
            (EGO.replace('"IDM"', '"CC"'), CAR, FLOW),
            r":2: vType 'ego' has carFollowModel 'CC', which SUMO refuses: it needs lanesCount",
        ),
        (
            (EGO.replace('accel="3"', 'accel="-3"'), CAR, FLOW),
            r":2: vType 'ego' attribute accel must be finite and > 0, got -3\.0",
        ),
        (
            (EGO, CAR.replace('minGap="5"', 'minGap="nan"'), FLOW),
            r":3: vType 'car' attribute minGap must be finite and >= 0, got nan",
        ),
        (
            (EGO, CAR.replace('tau="1.5"', 'tau="0"'), FLOW),
            r":3: vType 'car' attribute tau must be finite and > 0",
        ),
        (
            (EGO, CAR.replace('tau="1.5"', 'sigma="1.5"'), FLOW),
            r":3: vType 'car' attribute sigma must be finite and in \[0, 1\]",
        ),
        (
            (EGO, CAR, FLOW.replace('vehsPerHour="900"', 'probability="7"')),
            r":4: flow 'f' attribute probability must be finite and in \(0, 1\], got 7\.0",
        ),
        (
            (EGO, CAR, FLOW.replace('vehsPerHour="900"', 'period="exp(-1)"')),
            r":4: flow 'f' attribute period must be finite and > 0",
        ),
        (
            (EGO, CAR, FLOW.replace('vehsPerHour="900"', 'number="1.5"')),
            r":4: flow 'f' attribute number must be a whole number >= 0",
        ),
        (
            (EGO, CAR, FLOW.replace('"900"', '"inf"')),
            r":4: flow 'f' attribute vehsPerHour must be finite and > 0, got inf",
        ),
        ((EGO, CAR, FLOW, FLOW), r":5: flow 'f' is defined twice \(first at line 4\)"),
        (
            (
                EGO,
                CAR,
                CAR.replace('"car"', '"car" vTypes=""').replace("<vType", "<vTypeDistribution"),
                FLOW,
            ),
            r":4: vTypeDistribution 'car' is defined twice \(first at line 3\)",
        ),
        (
            ('<!DOCTYPE routes [<!ENTITY ext SYSTEM "/etc/hostname">]>', EGO, CAR, FLOW),
            r":2: a region's route file may not declare entities",
        ),
    ],
)
def test_values_sumo_refuses_at_its_start(region_copy, capsys, lines, expect):
    if lines[0].startswith("<!DOCTYPE"):  # before the root element
        path = region_copy / "routes.rou.xml"
        path.write_text(
            "\n".join(["<?xml version='1.0'?>", lines[0], "<routes>", *lines[1:], "</routes>"])
        )
    else:
        path = write_routes(region_copy, *lines)
    assert re.search(re.escape(str(path)) + expect, refused_by_regions(region_copy, capsys))


def test_sumos_own_values_pass(region_copy):
    car = CAR.replace('tau="1.5"', 'tau="1.5" sigma="1" minGap="0"').replace(' minGap="5"', "")
    rates = ['probability="1"', 'period="exp(0.1)"', 'number="0"']
    flows = [
        FLOW.replace('vehsPerHour="900"', v).replace('id="f"', f'id="f{i}"')
        for i, v in enumerate(rates)
    ]
    write_routes(region_copy, EGO.replace('"IDM"', '"EIDM"'), car, *flows)
    assert load_region(region_copy).route_file.exists()


def test_collect_refuses_a_disconnected_route_before_sumo_runs(region_copy, capsys):
    """SUMO would stop with a FatalTraCIError traceback at the flow's first insertion."""
    flow = FLOW.replace('from="AB" to="BC"', 'route="r"')
    path = write_routes(region_copy, EGO, CAR, '<route id="r" edges="BC AB"/>', flow)
    argv = ["collect", str(region_copy), "--runs", "1", "--seconds", "5", "--quiet"]
    assert cli.main(argv) == 2
    line = capsys.readouterr().err.strip()
    assert line == (
        f"error: {path}:4: route 'r': edge 'BC' is not connected to the next edge 'AB' in the "
        "net (SUMO: no valid route)"
    )
