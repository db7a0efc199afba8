"""Fixtures: a small region the tests build themselves with netconvert.

A straight two-lane road through a priority junction (so links cross an internal lane),
light seeded traffic, and optionally a vehicle stopped on lane 0 for collision tests.
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

from dle_sumo.sim.binaries import sumo_binary

NODES = """<nodes>
  <node id="A" x="0" y="0"/>
  <node id="B" x="300" y="0" type="priority"/>
  <node id="C" x="900" y="0"/>
</nodes>
"""
EDGES = """<edges>
  <edge id="AB" from="A" to="B" numLanes="2" speed="16.67"/>
  <edge id="BC" from="B" to="C" numLanes="2" speed="13.89"/>
</edges>
"""
ROUTES = """<routes>
  <vType id="ego" accel="3" decel="5" emergencyDecel="9" length="5" maxSpeed="20"
         carFollowModel="IDM"/>
  <vType id="car" accel="3" decel="5" tau="1.5" minGap="5" carFollowModel="IDM"
         speedFactor="normc(0.834,0.08,0.6,1.1)"/>
  {blocker}
  <flow id="f" type="car" from="AB" to="BC" begin="0" end="100000" vehsPerHour="900"
        departLane="random" departSpeed="max"/>
</routes>
"""
BLOCKER = """<vehicle id="blocker" type="car" depart="0" departLane="0" departPos="120">
    <route edges="AB BC"/><stop lane="AB_0" endPos="125" duration="100000"/>
  </vehicle>"""
NETCONVERT = (
    "netconvert --node-files plain.nod.xml --edge-files plain.edg.xml "
    "--output-file net.net.xml --no-turnarounds true"
)
MANIFEST = """id = "{id}"
name = "test road"
pair = "test"
global_position = [0.0, 0.0]
speed_limit = 16.67
horizon = 40
warmup = 20.0
netconvert = "{netconvert}"

[ego]
route = ["AB", "BC"]
depart_pos = [5.0, 40.0]
depart_lanes = {lanes}
depart_speed = [8.0, 12.0]
"""


def make_region(folder: Path, region_id: str = "test_road", blocker: bool = False) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "plain.nod.xml").write_text(NODES)
    (folder / "plain.edg.xml").write_text(EDGES)
    (folder / "routes.rou.xml").write_text(ROUTES.format(blocker=BLOCKER if blocker else ""))
    lanes = "[0]" if blocker else "[0, 1]"
    (folder / "region.toml").write_text(
        MANIFEST.format(id=region_id, lanes=lanes, netconvert=NETCONVERT)
    )
    command = [sumo_binary("netconvert"), *NETCONVERT.split()[1:]]
    subprocess.run(command, cwd=folder, check=True, capture_output=True)
    return folder


@pytest.fixture(scope="session")
def road_region(tmp_path_factory) -> Path:
    return make_region(tmp_path_factory.mktemp("road") / "test_road")


@pytest.fixture(scope="session")
def blocked_region(tmp_path_factory) -> Path:
    return make_region(tmp_path_factory.mktemp("blocked") / "blocked", "blocked", blocker=True)


@pytest.fixture
def region_copy(road_region, tmp_path) -> Path:
    """A writable copy of the test region, for tests that break one of its files."""
    target = tmp_path / "copy"
    shutil.copytree(road_region, target)
    return target
