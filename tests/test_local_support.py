"""A small T-junction region built with netconvert, for the local-data tests.

A two-lane main road (keep-right lane changes) and a side road whose right-turners cross a
minor link into the main road's right lane: every statistic has events, in seconds.
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import sumo

NODES = """<nodes>
    <node id="west" x="0" y="0" type="priority"/>
    <node id="junction" x="300" y="0" type="priority"/>
    <node id="east" x="600" y="0" type="priority"/>
    <node id="south" x="300" y="-150" type="priority"/>
</nodes>"""
EDGES = """<edges>
    <edge id="main_w" from="west" to="junction" numLanes="2" speed="16.67" priority="3"/>
    <edge id="main_e" from="junction" to="east" numLanes="2" speed="16.67" priority="3"/>
    <edge id="side_in" from="south" to="junction" numLanes="1" speed="13.89" priority="1"/>
</edges>"""
CONNECTIONS = """<connections>
    <connection from="main_w" to="main_e" fromLane="0" toLane="0"/>
    <connection from="main_w" to="main_e" fromLane="1" toLane="1"/>
    <connection from="side_in" to="main_e" fromLane="0" toLane="0"/>
</connections>"""
ROUTES = """<routes>
    <vType id="ego" vClass="passenger" carFollowModel="IDM" accel="3" decel="5" length="5"
           maxSpeed="20" speedDev="0"/>
    <vType id="car" vClass="passenger" carFollowModel="IDM" accel="3" decel="5" tau="1.2"
           length="5" maxSpeed="20" speedFactor="normc(0.85,0.1,0.6,1.1)" lcKeepRight="3"/>
    <vType id="side_car" vClass="passenger" carFollowModel="IDM" accel="3" decel="5" tau="1.2"
           length="5" maxSpeed="20" impatience="0.5" jmTimegapMinor="0.5"/>
    <route id="r_main" edges="main_w main_e"/>
    <route id="r_side" edges="side_in main_e"/>
    <flow id="main" type="car" route="r_main" begin="0" end="100000" probability="0.2"
          departLane="random" departSpeed="desired"/>
    <flow id="side" type="side_car" route="r_side" begin="0" end="100000" probability="0.08"
          departLane="0" departSpeed="desired"/>
</routes>"""
MANIFEST = """id = "{id}"
name = "Local-data test junction"
pair = "test"
global_position = [0.0, 0.0]
speed_limit = 16.67
horizon = 20
warmup = 30.0

[ego]
route = ["main_w", "main_e"]
depart_pos = [10.0, 40.0]
depart_lanes = [0, 1]
depart_speed = [12.0, 14.0]
"""


def build_region(folder: Path, region_id: str = "test_local") -> Path:
    """Writes the plain files, runs netconvert and returns the region folder."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "plain.nod.xml").write_text(NODES)
    (folder / "plain.edg.xml").write_text(EDGES)
    (folder / "plain.con.xml").write_text(CONNECTIONS)
    (folder / "routes.rou.xml").write_text(ROUTES)
    (folder / "region.toml").write_text(MANIFEST.format(id=region_id))
    netconvert = Path(sumo.SUMO_HOME) / "bin" / "netconvert"
    subprocess.run(
        [str(netconvert), "--node-files", "plain.nod.xml", "--edge-files", "plain.edg.xml",
         "--connection-files", "plain.con.xml", "--output-file", "net.net.xml",
         "--no-turnarounds", "true", "--offset.disable-normalization", "true"],
        cwd=folder, check=True, capture_output=True,
    )  # fmt: skip
    return folder


def copy_region(src: Path, dst: Path) -> Path:
    shutil.copytree(src, dst)
    (dst / "local_data.npz").unlink(missing_ok=True)
    return dst
