"""A sweep of bad inputs: each must be refused with one line, no traceback, in time.

Every case breaks one input (a manifest field, a region folder's netconvert line, a route
or FCD file, a container array, a command-line value) and runs ``dle-sumo ...`` in a
subprocess (or, where no command reaches the input quickly, the API in this process).
A case passes when the command exits non-zero with exactly one line on stderr naming the
problem, no 'Traceback', within the timeout, and any after-check holds (no file written).

Run all cases: ``python tests/bad_input_sweep.py`` (exit 1 if any fails). The pytest
wrapper (tests/test_bad_input_sweep.py) runs the fast cases by default, the rest as slow.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
import tempfile
import time
import zipfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

TESTS = Path(__file__).resolve().parent
REPO = TESTS.parent
TIMEOUT_S = 120.0
# no torch import, under a second each
FAST_COMMANDS = {"regions", "build-net", "collect", "make-regions"}


@dataclass(frozen=True)
class Case:
    """``make(work)`` breaks the inputs in ``work`` (a fresh copy of the test region at
    ``work / 'region'``) and returns argv for ``dle-sumo`` or, for an API case, a callable.
    ``expect``: a regex the message must match; ``after``: a check returning a problem."""

    name: str
    make: Callable[[Path], list[str] | Callable[[], object]]
    expect: str
    after: Callable[[Path], str | None] | None = None

    @property
    def slow(self) -> bool:
        """Commands that import torch take seconds each: the default pytest run skips them."""
        return getattr(self.make, "slow", False)


# -- breaking a region folder ----------------------------------------------------------------
def manifest(folder: Path, key: str, value: str) -> Path:
    """Sets one manifest field (``ego.x`` for the [ego] table) to a raw TOML value."""
    path = folder / "region.toml"
    top, _, ego = path.read_text().partition("[ego]\n")
    section, name = ("ego", key[4:]) if key.startswith("ego.") else ("top", key)
    pattern = re.compile(rf"^{re.escape(name)} = .*\n", re.MULTILINE)
    line = f"{name} = {value}\n"
    if section == "top":
        top = line + pattern.sub("", top)
    else:
        ego = pattern.sub("", ego) + line
    path.write_text(f"{top}[ego]\n{ego}")
    return folder


def region_with(key: str, value: str, command: str = "regions"):
    """A case maker: the region with one manifest field set, run through ``command``."""

    def make(work: Path) -> list[str]:
        folder = manifest(work / "region", key, value)
        return [command, str(folder)]

    return make


def env_with(key: str, value: str):
    """An API case: the env loading a region whose field contradicts its net."""

    def make(work: Path):
        folder = manifest(work / "region", key, value)

        def call():
            from dle_sumo.env.dle_env import DLESumoEnv

            DLESumoEnv(region=str(folder)).close()

        return call

    return make


def routed_by(origin: str | None, destination: str | None, command: str | None = "regions"):
    """The region's ego given by origin and destination instead of its route (None: left
    out); run through ``command``, or loaded by the env when ``command`` is None."""

    def make(work: Path):
        path = work / "region" / "region.toml"
        lines = [line for line in path.read_text().splitlines() if not line.startswith("route")]
        lines += [f"{k} = {v}" for k, v in (("origin", origin), ("destination", destination)) if v]
        path.write_text("\n".join(lines) + "\n")
        if command is not None:
            return [command, str(work / "region")]

        def call():
            from dle_sumo.env.dle_env import DLESumoEnv

            DLESumoEnv(region=str(work / "region")).close()

        return call

    return make


def netconvert_line(line: str):
    def make(work: Path) -> list[str]:
        folder = manifest(work / "region", "netconvert", repr_toml(line))
        return ["build-net", str(folder)]

    return make


def repr_toml(text: str) -> str:
    return "'" + text + "'" if "'" not in text else '"' + text.replace('"', '\\"') + '"'


def nothing_at(*names: str):
    """An after-check: none of these paths (relative to the work folder) exist."""

    def check(work: Path) -> str | None:
        made = [n for n in names if (work / n).exists()]
        return f"created {', '.join(made)}" if made else None

    return check


def twin_ids(work: Path) -> list[str]:
    twin = work / "twin"
    shutil.copytree(work / "region", twin)
    return ["regions", str(work / "region"), str(twin)]


def twin_ids_in_env(work: Path):
    twin = work / "twin"
    shutil.copytree(work / "region", twin)

    def call():
        from dle_sumo.env.dle_env import DLESumoEnv

        DLESumoEnv(region=[str(work / "region"), str(twin)]).close()

    return call


def step_with(action: object):
    """An API case: one step of the test region with an action outside the space."""

    def make(work: Path):
        def call() -> None:
            import gymnasium as gym

            from dle_sumo.env import ENV_ID
            from dle_sumo.env.config import EnvConfig, SimConfig

            config = EnvConfig(sim=SimConfig(warm_states=1))
            env = gym.make(ENV_ID, region=str(work / "region"), config=config)
            try:
                env.reset(seed=0)
                env.step(action)
            finally:
                env.close()

        return call

    return make


def env_config_of(config: object):
    """An API case: the env made with something that is no EnvConfig."""

    def make(work: Path):
        def call() -> None:
            import gymnasium as gym

            from dle_sumo.env import ENV_ID

            gym.make(ENV_ID, region=str(work / "region"), config=config).close()

        return call

    return make


def symlink_escape(work: Path) -> list[str]:
    folder = work / "region"
    (folder / "out.net.xml").symlink_to(work / "escaped.net.xml")
    line = NETCONVERT.replace("net.net.xml", "out.net.xml")
    manifest(folder, "netconvert", repr_toml(line))
    return ["build-net", str(folder)]


# -- issue 25, region folders sealed: makers and after-checks
SEALED = "dle_sweep_sealed"  # a name the sweep never writes in $HOME


def in_home(*names: str):
    """An after-check: none of these exist in the home folder (SUMO expands ${HOME}, ~)."""

    def check(work: Path) -> str | None:
        made = [n for n in names if (Path.home() / n).exists()]
        return f"wrote {', '.join(made)} in {Path.home()}" if made else None

    return check


def starts_with(name: str, head: bytes):
    """An after-check: the file (relative to the work folder) still starts as it did."""

    def check(work: Path) -> str | None:
        return None if (work / name).read_bytes().startswith(head) else f"{name} was replaced"

    return check


def manifest_plus(text: str, command: str = "regions"):
    """The manifest with raw TOML appended (a table, a deep array), run through ``command``."""

    def make(work: Path) -> list[str]:
        path = work / "region" / "region.toml"
        path.write_text(path.read_text() + text)
        return [command, str(work / "region")]

    return make


def sublane_lc2013(work: Path) -> list[str]:
    """The sublane model on, the ego's vType of LC2013 (SUMO fails at its insertion)."""
    routes = work / "region" / "routes.rou.xml"
    routes.write_text(routes.read_text().replace('id="ego"', 'id="ego" laneChangeModel="LC2013"'))
    return region_with("sumo_options", '["--lateral-resolution", "0.8"]')(work)


def outside_link(name: str, command: str = "regions"):
    """The region's ``name`` moved out of the folder and linked back in by a symlink."""

    def make(work: Path) -> list[str]:
        (work / "region" / name).rename(work / f"outside_{name}")
        (work / "region" / name).symlink_to(work / f"outside_{name}")
        return [command, str(work / "region")]

    return make


def container_outside(work: Path):
    """An API case: the region's local_data.npz a symlink to a container outside it."""
    _write_container(work / "region", work / "outside.npz", lambda arrays: None)
    (work / "region" / "local_data.npz").symlink_to(work / "outside.npz")

    def call() -> None:
        from dle_sumo.local.features import load_node_features
        from dle_sumo.regions import load_region
        from dle_sumo.road.lane_graph import build_lane_graph

        region = load_region(work / "region")
        load_node_features(region, build_lane_graph(region.net_file))

    return call


def full_disk(work: Path):
    """An API case: collect from FCD onto a disk that fills while the container is written."""
    argv = fcd_with()(work)

    def call() -> None:
        import errno
        from unittest import mock

        from dle_sumo.cli import build_parser

        parser, module = build_parser(argv)
        args = parser.parse_args(argv)
        full = OSError(errno.ENOSPC, "No space left on device")
        assert module is not None
        with mock.patch("os.fsync", side_effect=full):
            module.main(args)

    return call


def no_temporaries(work: Path) -> str | None:
    left = [p.name for p in work.glob(".*.tmp")] + [p.name for p in work.glob("out.npz")]
    return f"left {', '.join(left)}" if left else None


def routes_with(element: str):
    """The region's ego vType given ``element`` (a param, an include), read by ``regions``."""

    def make(work: Path) -> list[str]:
        folder = work / "region"
        text = (folder / "routes.rou.xml").read_text()
        start = text.index("<vType")
        end = text.index(">", start)
        closed = text[end - 1] == "/"
        head = text[: end - 1] + ">" if closed else text[: end + 1]
        rest = text[end + 1 :]
        (folder / "routes.rou.xml").write_text(
            head + element + ("</vType>" if closed else "") + rest
        )
        return ["regions", str(folder)]

    return make


def no_traffic(work: Path) -> list[str]:
    folder = work / "region"
    text = (folder / "routes.rou.xml").read_text()
    (folder / "routes.rou.xml").write_text(re.sub(r"<flow .*?/>", "", text, flags=re.DOTALL))
    (folder / "local_data.npz").write_bytes(b"the region's own container")
    return ["collect", str(folder), "--runs", "1", "--seconds", "5", "--quiet"]


def container_kept(work: Path) -> str | None:
    data = (work / "region" / "local_data.npz").read_bytes()
    return None if data == b"the region's own container" else "the container was overwritten"


def collect_args(*extra: str):
    def make(work: Path) -> list[str]:
        return ["collect", str(work / "region"), "--quiet", *extra]

    return make


def collect_out(kind: str):
    def make(work: Path) -> list[str]:
        (work / "afile").write_text("x")
        out = {"dir": work, "under_file": work / "afile" / "c.npz"}[kind]
        return ["collect", str(work / "region"), "--runs", "1", "--seconds", "5", "--out", str(out)]

    return make


# -- FCD files -------------------------------------------------------------------------------
FCD = (
    '<fcd-export><timestep time="{time}"><vehicle id="v1" x="0" y="0" angle="90" '
    'speed="{speed}" pos="{pos}" lane="AB_0"/></timestep>'
    '<timestep time="1.0"><vehicle id="v1" x="0" y="0" angle="90" speed="5" pos="15" '
    'lane="AB_0"/></timestep></fcd-export>'
)


def fcd_with(time: str = "0.0", speed: str = "5", pos: str = "10"):
    def make(work: Path) -> list[str]:
        fcd = work / "bad.fcd.xml"
        fcd.write_text(FCD.format(time=time, speed=speed, pos=pos))
        out = work / "out.npz"
        return ["collect", str(work / "region"), "--from-fcd", str(fcd), "--out", str(out)]

    return make


# -- container arrays ------------------------------------------------------------------------
def container_with(change: Callable[[dict[str, np.ndarray]], None]):
    """An API case: a container saved from the test region's sums, then one array changed
    in the zip, read back."""

    def make(work: Path):
        path = work / "local_data.npz"
        _write_container(work / "region", path, change)

        def call():
            from dle_sumo.local.container import read_container

            read_container(path)

        return call

    return make


def _write_container(folder: Path, path: Path, change) -> None:
    import io

    from dle_sumo.local.aggregate import SUMS
    from dle_sumo.local.collect import FORMAT, VERSION
    from dle_sumo.local.container import Container, node_keys, save_container
    from dle_sumo.regions import load_region
    from dle_sumo.road.lane_graph import build_lane_graph

    graph = build_lane_graph(load_region(folder).net_file)
    n = graph.n_nodes
    rng = np.random.default_rng(0)
    sums = {name: np.zeros(n) for name in SUMS}
    sums["time"][:] = rng.uniform(0, 50, n)
    sums["distance"][:] = sums["time"] * 10
    sums["speed_sum"][:] = sums["time"] * 10
    sums["speed_sq_sum"][:] = sums["time"] * 120
    sums["gap_min"][:] = 10.0
    meta = {"format": FORMAT, "version": VERSION, "region": "test_road", "n_nodes": n}
    save_container(Container(meta=meta, node_keys=node_keys(graph), sums=sums), path)
    with np.load(path) as data:
        arrays = {k: data[k] for k in data.files}
    change(arrays)
    with zipfile.ZipFile(path, "w") as zf:
        for name, value in arrays.items():
            buf = io.BytesIO()
            np.lib.format.write_array(buf, np.asarray(value), allow_pickle=False)
            zf.writestr(f"{name}.npy", buf.getvalue())


def _set(name: str, index, value):
    def change(arrays):
        arrays[name] = arrays[name].copy()
        arrays[name][index] = value

    return change


def _cast(name: str, dtype):
    def change(arrays):
        arrays[name] = arrays[name].astype(dtype)

    return change


# -- command-line values ---------------------------------------------------------------------
MAKE_REGIONS = (
    "make-regions", "--family", "merge", "--count", "2", "--out", "{work}/gen",
    "--check-episodes", "0", "--collect-runs", "1", "--collect-seconds", "5",
)  # fmt: skip


def cli(*argv: str):
    """A command line; ``{work}`` and ``{file}`` (an existing file) are filled in."""

    def make(work: Path) -> list[str]:
        (work / "afile").write_text("x")
        (work / "run").mkdir(exist_ok=True)
        fill = {"work": str(work), "file": str(work / "afile"), "run": str(work / "run")}
        return [a.format(**fill) for a in argv]

    make.slow = argv[0] not in FAST_COMMANDS
    return make


def run_dir_with(files: dict[str, Callable[[Path], None]], *argv: str):
    """A run directory ``{run}`` whose files are written by ``files`` (name -> writer),
    run through a command line. A valid config.json is written first unless replaced."""

    def make(work: Path) -> list[str]:
        import json

        from dle_sumo.experiments.train import TrainConfig

        args = cli(*argv)(work)
        run = work / "run"
        config = TrainConfig(agent="lm", regions=("merge_1",), steps=10, out=str(run))
        (run / "config.json").write_text(json.dumps(config.to_dict()))
        for name, write in files.items():
            write(run / name)
        return args

    make.slow = True
    return make


def _text(text: str):
    return lambda path: path.write_text(text)


def _torch(obj):
    def write(path: Path) -> None:
        import torch

        torch.save(obj, path)

    return write


# -- issue 25, ranges that finish: makers and after-checks
def make_regions(*extra: str):
    """MAKE_REGIONS with the options in ``extra`` (pairs) in place of its own: an option
    given twice is refused, not taken from its last spelling."""
    base = list(zip(MAKE_REGIONS[1::2], MAKE_REGIONS[2::2], strict=True))
    kept = [a for option, value in base if option not in extra[::2] for a in (option, value)]
    return cli(MAKE_REGIONS[0], *kept, *extra)


def region_run(fields: dict[str, str], *argv: str):
    """The test region with manifest fields set (raw TOML), run through a command line."""
    run = cli(*argv)

    def make(work: Path) -> list[str]:
        for key, value in fields.items():
            manifest(work / "region", key, value)
        return run(work)

    make.slow = run.slow  # type: ignore[attr-defined]
    return make


def diverging_run(work: Path):
    """An API case: training whose TD loss turns NaN after 30 updates (the fake env),
    as a too large step size makes it."""

    def call():
        sys.path.insert(0, str(TESTS))
        from fakes import FakeDLEEnv

        from dle_sumo.agents.config import AgentConfig
        from dle_sumo.agents.dqn import DQNLearner
        from dle_sumo.experiments.train import TrainConfig, train

        update = DQNLearner.update

        def diverged(self, *args, **kwargs):
            losses = update(self, *args, **kwargs)
            return {**losses, "td_loss": float("nan")} if self.updates > 30 else losses

        agent = AgentConfig(learning_starts=50, buffer_size=500, batch_size=8)
        cfg = TrainConfig(
            agent="lm", regions=("fake_1",), steps=400, out=str(work / "run"), eval_every=1000,
            eval_episodes=1, checkpoint_every=100, progress=False, agent_config=agent,
        )  # fmt: skip
        DQNLearner.update = diverged  # type: ignore[method-assign]
        try:
            train(cfg, env=FakeDLEEnv(["fake_1"]))
        finally:
            DQNLearner.update = update  # type: ignore[method-assign]

    return call


diverging_run.slow = True  # type: ignore[attr-defined]


def checkpoint_finite(work: Path) -> str | None:
    """An after-check: the run's last checkpoint is the good one before the divergence."""
    import torch

    from dle_sumo.agents.checkpoint import load

    state = load(work / "run" / "checkpoint.pt")
    tensors = [state["agent"]["learner"]["net"][k] for k in state["agent"]["learner"]["net"]]
    if not all(bool(torch.isfinite(t).all()) for t in tensors if t.is_floating_point()):
        return "the checkpoint holds non-finite weights"
    return None if state["loop"]["step"] <= 200 else f"checkpoint at step {state['loop']['step']}"


def env_config(**fields):
    """An API case: an EnvConfig made with these fields."""

    def make(work: Path):
        from dle_sumo.env.config import EnvConfig

        return lambda: EnvConfig(**fields)

    return make


def out_link(work: Path) -> list[str]:
    """make-regions --out a symbolic link to a folder (a rename would swap the link)."""
    (work / "target").mkdir()
    (work / "link").symlink_to(work / "target")
    return make_regions("--out", "{work}/link")(work)


# -- end ranges makers


TRAIN = ("train", "--agent", "lm", "--regions", "merge_1", "--steps", "10")
NETCONVERT = (
    "netconvert --node-files plain.nod.xml --edge-files plain.edg.xml "
    "--output-file net.net.xml --no-turnarounds true"
)
MERGE_1 = str(REPO / "networks" / "merge_1")

CASES: list[Case] = [
    # manifest numbers: type, finiteness, range
    Case("speed_limit nan", region_with("speed_limit", "nan"), r"'speed_limit'.*nan"),
    Case("speed_limit inf", region_with("speed_limit", "inf"), r"'speed_limit'.*inf"),
    Case("speed_limit 0", region_with("speed_limit", "0.0"), r"'speed_limit'.*\(0, 100\]"),
    Case("speed_limit negative", region_with("speed_limit", "-5.0"), r"'speed_limit'"),
    Case("speed_limit huge", region_with("speed_limit", "1e6"), r"'speed_limit'"),
    Case("decision_period nan", region_with("decision_period", "nan"), r"'decision_period'"),
    Case("decision_period 0", region_with("decision_period", "0.0"), r"'decision_period'"),
    Case("decision_period not a multiple", region_with("decision_period", "0.15"), r"multiple"),
    Case("step_length nan", region_with("step_length", "nan"), r"'step_length'"),
    Case("step_length negative", region_with("step_length", "-0.1"), r"'step_length'"),
    Case("step_length 1e-300", region_with("step_length", "1e-300"), r"\[0.001, 10\]"),
    Case("warmup 1e9", region_with("warmup", "1e9"), r"'warmup'.*\[0, 3600\]"),
    Case("warmup negative", region_with("warmup", "-1.0"), r"'warmup'"),
    Case("warmup nan", region_with("warmup", "nan"), r"'warmup'"),
    Case("horizon 0", region_with("horizon", "0"), r"'horizon'"),
    Case("horizon negative", region_with("horizon", "-3"), r"'horizon'"),
    Case("horizon float", region_with("horizon", "4.5"), r"'horizon' must be int"),
    Case("depart_speed nan", region_with("ego.depart_speed", "[nan, 12.0]"), r"depart_speed"),
    Case("depart_speed above limit", region_with("ego.depart_speed", "[8.0, 100.0]"), r"25"),
    Case("depart_speed unordered", region_with("ego.depart_speed", "[12.0, 8.0]"), r"ordered"),
    Case("depart_pos negative", region_with("ego.depart_pos", "[-5.0, 40.0]"), r"depart_pos"),
    Case("depart_pos unordered", region_with("ego.depart_pos", "[40.0, 5.0]"), r"ordered"),
    Case("depart_pos inf", region_with("ego.depart_pos", "[inf, inf]"), r"depart_pos.*inf"),
    Case("depart_lanes negative", region_with("ego.depart_lanes", "[-1]"), r"depart_lanes"),
    Case("depart_lanes twice", region_with("ego.depart_lanes", "[0, 0]"), r"distinct"),
    Case("depart_lanes bool", region_with("ego.depart_lanes", "[true]"), r"depart_lanes"),
    Case("conflict_zone unordered", region_with("ego.conflict_zone", "[500.0, 1.0]"), "ordered"),
    Case("global_position nan", region_with("global_position", "[nan, 0.0]"), "global_pos"),
    Case("global_position inf", region_with("global_position", "[0.0, -inf]"), "global_pos"),
    Case("sumo_options not strings", region_with("sumo_options", "[1, 2]"), "sumo_options"),
    Case("ego route empty", region_with("ego.route", "[]"), "ego.route"),
    Case("begin nan", region_with("begin", "nan"), r"'begin'.*nan"),
    Case("begin negative", region_with("begin", "-60.0"), r"'begin'.*\[0, 604800\]"),
    Case("begin past a week", region_with("begin", "1e9"), r"'begin'.*\[0, 604800\]"),
    Case("begin a string", region_with("begin", '"7:00"'), r"'begin' must be float"),
    Case("begin in sumo_options", region_with("sumo_options", '["-b", "0"]'), r"'begin' field"),
    Case("study not a bool", region_with("study", "1"), r"'study' must be bool"),
    Case("origin and route", region_with("ego.origin", '"AB"'), r"not both"),
    Case("origin alone", routed_by('"AB"', None), r"'ego.origin' needs 'ego.destination'"),
    Case("destination alone", routed_by(None, '"BC"'), r"'ego.destination' needs"),
    Case("origin internal", routed_by('":B_0"', '"BC"'), r"'ego.origin' must be the id"),
    Case("origin a number", routed_by("3", '"BC"'), r"'ego.origin' must be the id"),
    Case("no route, no ends", routed_by(None, None), r"missing field 'ego.route'"),
    # region folder sandbox: id, files named by the manifest, duplicate ids
    Case("id with ..", region_with("id", '"../../x"'), r"'id' must be a plain name"),
    Case("id with a slash", region_with("id", '"a/b"'), r"'id'"),
    Case("id ..", region_with("id", '".."'), r"'id'"),
    Case("id empty", region_with("id", '""'), r"'id'"),
    Case("net outside", region_with("net", '"/etc/hosts"'), r"'net'.*inside"),
    Case("routes outside", region_with("routes", '"../routes.rou.xml"'), r"'routes'.*inside"),
    Case("two folders, one id", twin_ids, r"region id 'test_road' is used by both"),
    Case("two folders, one id, one env", twin_ids_in_env, r"'test_road' is used by both"),
    Case("pair with ..", region_with("pair", '"../up"'), r"'pair' must be a plain name"),
    Case(
        "sumo_options write a file",
        region_with("sumo_options", '["--fcd-output", "/tmp/f"]'),
        r"may not hold --fcd-output",
    ),  # fmt: skip
    Case("sumo_options config file", region_with("sumo_options", '["-c", "x.sumocfg"]'), "-c"),
    Case(
        "sumo_options summary", region_with("sumo_options", '["--summary", "s.xml"]'), "--summary"
    ),
    Case("sumo_options = form", region_with("sumo_options", '["--tripinfo=/tmp/t"]'), "--tripinfo"),
    Case("sumo_options glued -c", region_with("sumo_options", '["-cevil.sumocfg"]'), "-cevil"),
    Case(
        "sumo_options additional",
        region_with("sumo_options", '["-a", "x.add.xml"]'),
        "may not hold -a",
    ),
    Case(
        "route file device output",
        routes_with('<param key="device.ssm.file" value="/tmp/dle_sweep_ssm.xml"/>'),
        r"device\.ssm\.file",
    ),  # fmt: skip
    Case(
        "route file device on", routes_with('<param key="has.ssm.device" value="true"/>'), "has.ssm"
    ),
    Case("route file include", routes_with('<include href="/tmp/other.xml"/>'), "<include>"),
    # manifest against the net (the env's _load)
    Case("depart_pos past the edge", env_with("ego.depart_pos", "[5.0, 5000.0]"), "length"),
    Case("conflict_zone past route", env_with("ego.conflict_zone", "[0.0, 1e5]"), "route"),
    Case("depart lane not on edge", env_with("ego.depart_lanes", "[0, 5]"), "lane 5"),
    Case("origin not in net", routed_by('"XY"', '"BC"', None), r"'ego.origin' = 'XY' is not an"),
    Case("no route to destination", routed_by('"BC"', '"AB"', None), r"no route for a"),
    # build-net runs only netconvert, inside the folder
    Case(
        "build-net other program",
        netconvert_line("touch somefile"),
        r"must start with",
        nothing_at("region/somefile"),
    ),  # fmt: skip
    Case("build-net shell", netconvert_line("sh -c 'touch x'"), r"must start with 'netconvert'"),
    Case(
        "build-net absolute out",
        netconvert_line(NETCONVERT.replace("net.net.xml", "/tmp/dle_sweep_x.net.xml")),
        r"outside the region folder",
    ),  # fmt: skip
    Case(
        "build-net .. out",
        netconvert_line(NETCONVERT.replace("net.net.xml", "../escape.net.xml")),
        r"outside",
        nothing_at("escape.net.xml"),
    ),  # fmt: skip
    Case("build-net = form", netconvert_line("netconvert --node-files=../x.nod.xml"), "outside"),
    Case(
        "build-net file list",
        netconvert_line("netconvert --node-files plain.nod.xml,/etc/passwd"),
        "outside",
    ),
    Case("build-net config file", netconvert_line("netconvert -c conf.netccfg"), r"-c"),
    Case(
        "build-net glued -c",
        netconvert_line("netconvert -cevil.netccfg"),
        r"short option -cevil",
        nothing_at("region/escaped.net.xml"),
    ),  # fmt: skip
    Case(
        "build-net -vc cluster", netconvert_line("netconvert -vc evil.netccfg"), r"short option -vc"
    ),
    Case("build-net unparsable", netconvert_line('netconvert "open'), r"cannot be parsed"),
    Case("build-net symlink out", symlink_escape, "outside", nothing_at("escaped.net.xml")),
    # collect: route files without traffic, values, output paths
    Case("collect no traffic", no_traffic, r"defines no traffic", container_kept),
    Case("collect seconds nan", collect_args("--seconds", "nan"), r"--seconds.*nan"),
    Case("collect seconds inf", collect_args("--seconds", "inf"), r"--seconds.*inf"),
    Case(
        "collect a day of runs x 200",
        collect_args("--runs", "200", "--seconds", "86400"),
        r"--runs x --seconds / step_length = 200 x 86400 / 0.1 = 172,800,000 SUMO steps",
    ),
    Case("collect seconds negative", collect_args("--seconds", "-1"), r"--seconds"),
    Case("collect runs 0", collect_args("--runs", "0"), r"--runs"),
    Case("collect every 0", collect_args("--every", "0"), r"--every"),
    Case("collect seed -1", collect_args("--seed", "-1"), r"--seed"),
    Case("collect begin nan", collect_args("--from-fcd", "x.xml", "--begin", "nan"), "--begin"),
    Case(
        "collect runs with fcd",
        collect_args("--from-fcd", "x.xml", "--runs", "3"),
        r"--runs cannot be used with --from-fcd",
    ),  # fmt: skip
    Case("collect begin without fcd", collect_args("--begin", "5"), r"--begin applies only"),
    Case("collect out a dir", collect_out("dir"), r"is a directory"),
    Case("collect out unwritable", collect_args("--out", "/proc/dle_sweep.npz"), "cannot write"),
    Case("collect out under a file", collect_out("under_file"), r"is a file"),
    # FCD values
    Case("fcd speed nan", fcd_with(speed="nan"), r"vehicle 'v1'.*'speed'.*nan"),
    Case("fcd speed inf", fcd_with(speed="inf"), r"'speed'.*inf"),
    Case("fcd speed negative", fcd_with(speed="-3"), r"'speed'.*>= 0"),
    Case("fcd pos nan", fcd_with(pos="nan"), r"'pos'"),
    Case("fcd time nan", fcd_with(time="nan"), r"'time'"),
    # container arrays
    Case("container nan time", container_with(_set("time", 0, np.nan)), r"'time'.*non-finite"),
    Case("container inf stats", container_with(_set("stats", (0, 1), np.inf)), r"'stats'"),
    Case("container float32 sums", container_with(_cast("distance", np.float32)), "dtype"),
    Case("container int64 valid", container_with(_cast("valid", np.int64)), r"'valid'.*dtype"),
    Case("container negative count", container_with(_set("lc_in", 0, -1.0)), r"'lc_in'"),
    Case("container fractional count", container_with(_set("entries", 0, 0.5)), "'entries'"),
    Case("container non_yield > entries", container_with(_set("non_yield", 0, 3.0)), "at most"),
    Case("container stats vs sums", container_with(_set("stats", (0, 1), 99.0)), "inconsistent"),
    Case("container valid vs sums", container_with(_set("valid", 0, 0.5)), r"'valid'.*incons"),
    # command-line values (refused before any work)
    Case("train seed -1", cli(*TRAIN, "--seed", "-1", "--out", "{work}/r"), r"--seed"),
    Case(
        "train eval-episodes 0",
        cli(*TRAIN, "--eval-episodes", "0", "--out", "{work}/r"),
        r"--eval-episodes",
    ),  # fmt: skip
    Case(
        "train steps 0",
        cli("train", "--agent", "lm", "--regions", "merge_1", "--steps", "0", "--out", "{work}/r"),
        r"--steps",
    ),  # fmt: skip
    Case(
        "train select-after nan",
        cli(*TRAIN, "--select-after", "nan", "--out", "{work}/r"),
        r"--select-after",
    ),  # fmt: skip
    Case(
        "train gm duplicate regions",
        cli(
            "train",
            "--agent",
            "gm",
            "--regions",
            "merge_1,merge_2,merge_1",
            "--steps",
            "10",
            "--out",
            "{work}/r",
        ),
        r"more than once",
    ),  # fmt: skip
    Case(
        "train gm same region twice",
        cli(
            "train",
            "--agent",
            "gm",
            "--regions",
            f"merge_1,{MERGE_1}",
            "--steps",
            "10",
            "--out",
            "{work}/r",
        ),
        r"same region",
    ),  # fmt: skip
    Case(
        "train resume with steps",
        cli("train", "--resume", "{run}", "--steps", "5"),
        r"--steps cannot be used with --resume",
    ),  # fmt: skip
    Case(
        "train dle without a container",
        cli(
            "train",
            "--agent",
            "dle",
            "--regions",
            "{work}/region",
            "--steps",
            "10",
            "--out",
            "{work}/r",
        ),
        r"no local-data container",
        nothing_at("r"),
    ),  # fmt: skip
    Case(
        "train mapped reward empty range",
        cli(*TRAIN, "--env-reward-speed", "-1.1", "--out", "{work}/r"),
        r"speed must exceed collision \+ politeness",
        nothing_at("r"),
    ),  # fmt: skip
    Case(
        "train resume with threads",
        cli("train", "--resume", "{run}", "--threads", "2"),
        r"--threads cannot be used with --resume",
    ),  # fmt: skip
    Case(
        "train device cudafoo", cli(*TRAIN, "--device", "cudafoo", "--out", "{work}/r"), "cudafoo"
    ),
    Case("train out a file", cli(*TRAIN, "--out", "{file}"), r"is a file"),
    Case("train out unwritable", cli(*TRAIN, "--out", "/proc/dle_sweep_run"), r"cannot write"),
    Case("train out under a file", cli(*TRAIN, "--out", "{file}/sub"), r"is a file"),
    Case(
        "evaluate episodes 0",
        cli("evaluate", "{run}", "--regions", "merge_1", "--episodes", "0"),
        r"--episodes",
    ),  # fmt: skip
    Case(
        "evaluate duplicate regions",
        cli("evaluate", "{run}", "--regions", "merge_1,merge_1"),
        r"more than once",
    ),  # fmt: skip
    Case(
        "evaluate run dir a file",
        cli("evaluate", "{file}", "--regions", "merge_1"),
        r"not a directory",
    ),  # fmt: skip
    Case("play no policy", cli("play", "--region", "merge_1"), r"run directory or --policy"),
    Case(
        "play run dir a file",
        cli("play", "{file}", "--region", "merge_1"),
        r"not a directory",
    ),  # fmt: skip
    Case(
        "play video avi",
        cli("play", "--policy", "keep_lane", "--region", "merge_1", "--video", "{work}/v.avi"),
        r"must end in \.mp4 or \.gif",
    ),  # fmt: skip
    Case(
        "play video a directory",
        cli("play", "--policy", "keep_lane", "--region", "merge_1", "--video", "{work}"),
        r"must end in|is a directory",
    ),  # fmt: skip
    Case(
        "play trace a directory",
        cli("play", "--policy", "keep_lane", "--region", "merge_1", "--trace", "{work}"),
        r"is a directory",
    ),  # fmt: skip
    Case(
        "play delay -1",
        cli("play", "--policy", "keep_lane", "--region", "merge_1", "--delay", "-1"),
        r"--delay",
    ),  # fmt: skip
    Case("reproduce jobs -1", cli("reproduce", "--jobs", "-1"), r"--jobs"),
    Case("reproduce seeds 0", cli("reproduce", "--seeds", "0"), r"--seeds"),
    Case("reproduce out a file", cli("reproduce", "--quick", "--out", "{file}"), r"is a file"),
    Case("bench steps 0", cli("bench", "env", "--steps", "0"), r"--steps"),
    Case("check-regions seed -1", cli("check-regions", "--seed", "-1"), r"--seed"),
    Case("regions unknown option", cli("regions", "--bogus"), r"unrecognized arguments"),
    # make-regions: bad ranges and outputs, refused before anything is written
    *[
        Case(f"make-regions {name}", make_regions(*extra), expect, nothing_at("gen"))
        for name, extra, expect in [
            ("empty interval", ("--range", "tau=1.8,1.2"), r"tau = \(1.8, 1.2\) is empty"),
            ("lane count 0", ("--range", "main_lanes=0,2"), r"main_lanes .*\[1, 5\], got 0"),
            ("ramp longer", ("--range", "ramp_length=200,600"), r"ramp longer than the road"),
            ("nan range", ("--range", "speed_limit=nan,15"), r"speed_limit .*finite.*nan"),
            ("inf range", ("--range", "main_vph=100,inf"), r"main_vph .*finite.*inf"),
            ("limit above maxSpeed", ("--range", "speed_limit=15,25"), r"\[5, 20\], got 25"),
            ("unknown range", ("--range", "bogus=1,2"), r"no such merge range"),
            ("range syntax", ("--range", "tau=1"), r"NAME=LOW,HIGH"),
            ("count 0", ("--count", "0"), r"--count"),
            ("family unknown", ("--family", "roundabout"), r"--family"),
        ]
    ],
    Case(
        "make-regions side road longer",
        make_regions("--family", "tjunction", "--range", "side_length=100,600"),
        r"side road longer than the road",
        nothing_at("gen"),
    ),  # fmt: skip
    Case("make-regions out a file", make_regions("--out", "{file}"), r"is a file"),
    Case(
        "make-regions out not generated",
        make_regions("--out", "{work}/region"),
        r"make-regions did not write",
    ),  # fmt: skip
    # run directories of the wrong shape
    Case(
        "resume config.json a list",
        run_dir_with({"config.json": _text("[]")}, "train", "--resume", "{run}"),
        r"config.json",
    ),  # fmt: skip
    Case(
        "resume config.json without env_config",
        run_dir_with(
            {
                "config.json": _text(
                    '{"agent": "lm", "regions": ["merge_1"], '
                    '"steps": 10, "out": "x", "agent_config": {}}'
                )
            },
            "train",
            "--resume",
            "{run}",
        ),
        r"config.json",
    ),  # fmt: skip
    Case(
        "resume checkpoint.pt garbage",
        run_dir_with({"checkpoint.pt": _text("garbage")}, "train", "--resume", "{run}"),
        r"checkpoint.pt: not a readable checkpoint",
    ),  # fmt: skip
    Case(
        "resume checkpoint.pt without its loop",
        run_dir_with(
            {"checkpoint.pt": _torch({"layout": None, "numpy_rng": 0})},
            "train",
            "--resume",
            "{run}",
        ),
        r"checkpoint.pt: not a dle-sumo checkpoint",
    ),  # fmt: skip
    Case(
        "evaluate model.pt garbage",
        run_dir_with({"model.pt": _text("garbage")}, "evaluate", "{run}", "--regions", "merge_1"),
        r"model.pt: not a readable checkpoint",
    ),  # fmt: skip
    Case(
        "evaluate model.pt a list",
        run_dir_with({"model.pt": _torch([1, 2])}, "evaluate", "{run}", "--regions", "merge_1"),
        r"model.pt: not a dle-sumo checkpoint",
    ),  # fmt: skip
    # -- issue 25: region folders sealed (manifest, routes, netconvert, sumo_options, collect)
    # build-net: what netconvert would expand (${VAR}, ~) refused before it runs
    *[
        Case(
            f"build-net {what}",
            netconvert_line(NETCONVERT + extra),
            r"may not hold '[$~].*netconvert expands",
            in_home(f"{SEALED}.net.xml", f"{SEALED}.nod.xml", f"{SEALED}.log", f"{SEALED}.cfg"),
        )
        for what, extra in [
            ("${HOME} out", f" --output-file ${{HOME}}/{SEALED}.net.xml"),
            ("~ out", f" --output-file ~/{SEALED}.net.xml"),
            ("${HOME} plain prefix", f" --plain-output-prefix ${{HOME}}/{SEALED}"),
            ("${HOME} log", f" --log ${{HOME}}/{SEALED}.log"),
            ("${HOME} saved config", f" --save-configuration ${{HOME}}/{SEALED}.cfg"),
            ("${OUTSIDE} input", " --type-files ${DLE_SWEEP_OUTSIDE}/types.typ.xml"),
        ]
    ],
    Case(
        "build-net ${UNSET} absolute",
        lambda work: netconvert_line(
            NETCONVERT.replace("net.net.xml", f"${{DLE_SWEEP_UNSET}}{work}/escaped.net.xml")
        )(work),
        r"may not hold '\$\{DLE_SWEEP_UNSET\}",
        nothing_at("escaped.net.xml"),
    ),  # fmt: skip
    # build-net: no output over the region's own files or the line's inputs
    Case(
        "build-net out over the manifest",
        netconvert_line(NETCONVERT.replace("net.net.xml", "region.toml")),
        r"would write --output-file region.toml over region.toml",
        starts_with("region/region.toml", b"netconvert = "),
    ),  # fmt: skip
    Case(
        "build-net --output synonym over the manifest",
        netconvert_line(NETCONVERT.replace("--output-file net.net.xml", "--output region.toml")),
        r"would write --output region.toml over region.toml",
        starts_with("region/region.toml", b"netconvert = "),
    ),  # fmt: skip
    Case(
        "build-net plain prefix over its inputs",
        netconvert_line(NETCONVERT + " --plain-output-prefix plain"),
        r"would write --plain-output-prefix plain over plain\.nod\.xml",
        starts_with("region/plain.nod.xml", b"<nodes>"),
    ),  # fmt: skip
    Case(
        "build-net log over its input",
        netconvert_line(NETCONVERT + " --log plain.edg.xml"),
        r"over plain\.edg\.xml",
        starts_with("region/plain.edg.xml", b"<edges>"),
    ),  # fmt: skip
    Case(
        "build-net out over the routes",
        netconvert_line(NETCONVERT.replace("net.net.xml", "routes.rou.xml")),
        r"over routes\.rou\.xml",
        starts_with("region/routes.rou.xml", b"<routes>"),
    ),  # fmt: skip
    Case(
        "build-net --output-prefix",
        netconvert_line(NETCONVERT.replace("net.net.xml", "toml") + " --output-prefix region."),
        r"may not use --output-prefix",
        starts_with("region/region.toml", b"netconvert = "),
    ),  # fmt: skip
    Case(
        "build-net another net than the manifest's",
        netconvert_line(NETCONVERT.replace("net.net.xml", "other.net.xml")),
        r"writes other\.net\.xml, but the manifest's net is net\.net\.xml",
        nothing_at("region/other.net.xml"),
    ),  # fmt: skip
    # build-net: a line that builds nothing, netconvert's own error
    Case("build-net bare netconvert", netconvert_line("netconvert"), r"writes no net"),
    Case("build-net --help", netconvert_line("netconvert --help"), r"writes no net"),
    Case(
        "build-net --help with an output",
        netconvert_line(NETCONVERT + " --help"),
        r"exited without writing net\.net\.xml",
    ),  # fmt: skip
    Case(
        "build-net lone configuration file",
        netconvert_line("netconvert evil.netccfg"),
        r"'evil.netccfg', which follows no option: netconvert would read it as a configuration",
    ),  # fmt: skip
    Case(
        "build-net netconvert's own error",
        netconvert_line(NETCONVERT + " --default.speed fast"),
        r"netconvert failed .*: Error: While processing option 'default.speed': 'fast' is not",
    ),  # fmt: skip
    # a region's files read only from inside it
    Case("manifest a symlink out", outside_link("region.toml"), r"outside the region folder"),
    Case("routes a symlink out", outside_link("routes.rou.xml"), r"'routes'.*must name a file"),
    Case("local data a symlink out", container_outside, r"container .*outside the region"),
    Case("net with a comma", region_with("net", '"net.net.xml,x"'), r"'net'.*may not hold"),
    Case("routes with ${", region_with("routes", '"${HOME}/r.rou.xml"'), r"'routes'.*'\$'"),
    # manifest fields: unknown keys, bounds, control characters, nesting
    Case("manifest key warm_up", region_with("warm_up", "30.0"), r"'warm_up' \(did you mean"),
    Case("manifest unknown table", manifest_plus("[egg]\nx = 1\n"), r"unknown field 'egg'"),
    Case(
        "manifest unknown ego key",
        region_with("ego.depart_poss", "[1.0, 2.0]"),
        r"'ego.depart_poss' \(did you mean 'ego.depart_pos'\?\) in \[ego\]",
    ),  # fmt: skip
    Case("global_position 1e308", region_with("global_position", "[1e308, 0.0]"), r"1e\+07"),
    Case("name escapes", region_with("name", r'"x\u001b[2Jy"'), r"'name' holds control.*\\x1b"),
    Case("name newline", region_with("name", r'"a\nb"'), r"'name' holds control characters"),
    Case("id 300 characters", region_with("id", '"' + "a" * 300 + '"'), r"'id'.*at most 64"),
    Case("pair with a bell", region_with("pair", r'"a\u0007"'), r"'pair' holds control char"),
    Case(
        "manifest nested 100000 deep",
        manifest_plus("deep = " + "[" * 100_000 + "]" * 100_000 + "\n"),
        r"malformed manifest \(arrays or tables nested too deep\)",
    ),  # fmt: skip
    # sumo_options: values of the allowed options
    *[
        Case(f"sumo_options {shown}", region_with("sumo_options", value), expect)
        for shown, value, expect in [
            ("scale nan", '["--scale", "nan"]', r"--scale must be finite .*got nan"),
            ("teleport nan", '["--time-to-teleport", "nan"]', r"--time-to-teleport .*nan"),
            ("action step 0", '["--default.action-step-length", "0"]', r"\[0.001, 60\]"),
            ("collisions off", '["--collision.action", "none"]', r"report collisions"),
            ("scale a word", '["--scale", "x1"]', r"--scale must be a number, got 'x1'"),
            ("scale without value", '["--scale"]', r"--scale needs a value"),
            ("bool a word", '["--eager-insert", "maybe"]', r"one of false, true"),
            ("${HOME}", '["--default.carfollowmodel", "${HOME}"]', r"may not hold '\$'"),
            ("lone word", '["x.sumocfg"]', r"follows no option"),
            ("misspelt", '["--scal", "2"]', r"may not hold --scal \(did you mean --scale\?\)"),
            ("departspeed a word", '["--default.departspeed", "banana"]', r"one of avg, desired"),
            ("emergencydecel nan", '["--default.emergencydecel", "nan"]', r"\(0, 100\], got nan"),
        ]
    ],
    Case("sumo_options sublane with LC2013", sublane_lc2013, r"laneChangeModel 'LC2013'"),
    # route-file values SUMO refuses at its start or mid-run: one line with file and line
    *[
        Case(
            f"routes {shown}",
            (
                lambda was, now: (
                    lambda work: [
                        "regions",
                        str(work / "region"),
                        *(
                            []
                            if (work / "region" / "routes.rou.xml").write_text(
                                (work / "region" / "routes.rou.xml")
                                .read_text()
                                .replace(was, now, 1)
                            )
                            else []
                        ),
                    ]
                )
            )(old, new),
            expect,
        )
        for shown, old, new, expect in [
            ("no path", 'from="AB" to="BC"', 'from="BC" to="AB"', r"xml:\d+: flow 'f': no path"),
            ("model NOPE", '"IDM"', '"NOPE"', r"xml:\d+: vType 'ego' has carFollowModel 'NOPE'"),
            ("accel -3", 'accel="3"', 'accel="-3"', r"rou\.xml:\d+: vType 'ego' attribute accel"),
            ("probability 7", 'vehsPerHour="900"', 'probability="7"', r":\d+: flow 'f' .*\(0, 1\]"),
            ("id twice", 'id="car"', 'id="ego"', r"rou\.xml:\d+: vType 'ego' is defined twice"),
            (
                "external entity",
                "<routes>",
                '<!DOCTYPE routes [<!ENTITY ext SYSTEM "/etc/hostname">]>\n<routes>',
                r"rou\.xml:1: a region's route file may not declare entities",
            ),
        ]
    ],
    Case(
        "collect SUMO's own error",
        lambda work: [
            "collect",
            str(work / "region"),
            "--quiet",
            *(
                []
                if (work / "region" / "routes.rou.xml").write_text(
                    (work / "region" / "routes.rou.xml")
                    .read_text()
                    .replace('id="ego"', 'id="ego" color="x1"')
                )
                else []
            ),
        ],
        r"SUMO failed to start .*: Error: Attribute 'color' .*Invalid color definition 'x1'",
        nothing_at("region/local_data.npz"),
    ),  # fmt: skip
    # collect: outputs over inputs, duplicate inputs, spans, a full disk
    *[
        Case(
            f"collect out over {name}",
            cli("collect", "{work}/region", "--from-fcd", "{file}", "--out", f"{{work}}/{name}"),
            expect,
            starts_with(name, head),
        )
        for name, head, expect in [
            ("region/net.net.xml", b"<?xml", r"lies in the region folder"),
            ("region/region.toml", b"id = ", r"lies in the region folder"),
            ("afile", b"x", r"is the input"),
        ]
    ],
    Case(
        "collect out in a shipped region",
        cli("collect", "{work}/region", "--from-fcd", "{file}", "--out", f"{MERGE_1}/{SEALED}.npz"),
        r"lies in the region folder .*merge_1",
        lambda work: f"wrote {SEALED}.npz" if Path(MERGE_1, f"{SEALED}.npz").exists() else None,
    ),  # fmt: skip
    Case(
        "collect FCD twice",
        cli("collect", "{work}/region", "--from-fcd", "{file}", "{work}/./afile", "--out", "o.npz"),
        r"the same FCD file as .*afile",
        nothing_at("o.npz"),
    ),  # fmt: skip
    Case(
        "collect FCD a directory",
        cli("collect", "{work}/region", "--from-fcd", "{work}", "--out", "{work}/o.npz"),
        r"is a directory, not an FCD file",
    ),  # fmt: skip
    Case(
        "collect every past the span",
        collect_args("--every", "1000000", "--runs", "1", "--seconds", "5"),
        r"--every 1000000: a snapshot every 100000 s is longer than the 5 s",
        nothing_at("region/local_data.npz"),
    ),  # fmt: skip
    Case("collect disk full", full_disk, r"out.npz: cannot write .*nothing was", no_temporaries),
    # -- end region folders sealed
    # -- issue 25: run folders, checkpoints, locks and temporaries
    # a stranger's model whose pickle names a command: refused unloaded, the command not run
    *[
        Case(
            f"{name} pickled command",
            run_dir_with(
                {
                    file: _torch(
                        {
                            "policy": type(
                                "Command",
                                (),
                                {
                                    "__reduce__": lambda self: (
                                        subprocess.call,
                                        (["touch", "MARKER"],),
                                    )
                                },
                            )()
                        }
                    )
                },
                *argv,
            ),
            rf"{file}: refused: it holds a pickled subprocess.call, which loading would run",
            nothing_at("MARKER"),
        )
        for name, file, argv in [
            ("resume checkpoint.pt", "checkpoint.pt", ("train", "--resume", "{run}")),
            ("evaluate model.pt", "model.pt", ("evaluate", "{run}", "--regions", "merge_1")),
            ("play best.pt", "best.pt", ("play", "{run}", "--region", "merge_1")),
        ]
    ],
    Case(
        "resume checkpoint.pt of pickled numpy",
        run_dir_with(
            {"checkpoint.pt": _torch({"loop": {}, "numpy_rng": np.zeros(3)})},
            "train",
            "--resume",
            "{run}",
        ),
        r"checkpoint.pt: written by an older dle-sumo .* cannot be loaded safely",
    ),
    # a best.pt written by pickle.dump, not torch.save: one line, torch's warning silenced
    Case(
        "evaluate best.pt a plain pickle",
        run_dir_with(
            {  # pickle.dumps({"policy": {}}, protocol=4)
                "best.pt": lambda p: p.write_bytes(
                    b"\x80\x04\x95\x0f" + bytes(7) + b"}\x94\x8c\x06policy\x94}\x94s."
                )
            },
            *("evaluate", "{run}", "--regions", "merge_1"),
        ),
        r"best.pt: not a readable checkpoint",
    ),
    # a run written into a region folder would travel with the region, among its files
    Case(
        "train out in a region folder",
        cli(*TRAIN, "--out", "{work}/region/run"),
        r"--out .*region/run: lies inside the region folder .*region \(it holds region.toml\)",
        nothing_at("region/run"),
    ),
    # one FCD file given under two names (a hard link) counts its vehicles twice
    Case(
        "collect FCD twice by a hard link",
        lambda work: (
            cli(
                "collect", "{work}/region", "--from-fcd", "{file}", "{work}/hard", "--out", "o.npz"
            )(work),
            (work / "hard").hardlink_to(work / "afile"),
        )[0],  # fmt: skip
        r"hard: the same FCD file as .*afile",
        nothing_at("o.npz"),
    ),
    # a make-regions rerun would delete a user's file inside a generated region folder
    Case(
        "make-regions rerun over a user's file",
        lambda work: (
            (work / "gen" / "r0").mkdir(parents=True),
            (work / "gen" / "generated.json").write_text(
                '{"files": ["generated.json", "r0"], "written": ["r0/region.toml"]}'
            ),
            (work / "gen" / "r0" / "region.toml").write_text("x"),
            (work / "gen" / "r0" / "notes.md").write_text("mine"),
            make_regions()(work),
        )[-1],
        r"--out .*gen: holds 'r0/notes.md', which make-regions did not write",
        lambda work: None if (work / "gen/r0/notes.md").is_file() else "deleted r0/notes.md",
    ),
    # -- end run folders
    # -- issue 25: ranges that finish, values checked (CLI, configs, training, make-regions)
    # products of settings each in range, refused before SUMO starts (nothing written)
    *[
        Case(f"train {name}", region_run(fields, *argv), expect, nothing_at("r"))
        for name, fields, argv, expect in [
            (
                "60 s decisions of 1 ms steps",
                {"decision_period": "60.0", "step_length": "0.001"},
                (
                    "train",
                    "--agent",
                    "lm",
                    "--regions",
                    "{work}/region",
                    "--steps",
                    "10",
                    "--out",
                    "{work}/r",
                ),
                r"'decision_period' / 'step_length' = 60.0 / 0.001 = 60000 must be <= 1000",
            ),
            (
                "warmup 3600 x 16 states",
                {"warmup": "3600.0"},
                (
                    "train",
                    "--agent",
                    "lm",
                    "--regions",
                    "{work}/region",
                    "--steps",
                    "10",
                    "--out",
                    "{work}/r",
                ),
                r"sim.warm_states x region.warmup = 16 x 3600 = 57600 must be <= 14400",
            ),
            (
                "extra warm-up 1e9",
                {},
                (*TRAIN, "--env-sim-extra-warmup", "1e9", "--out", "{work}/r"),
                r"sim.extra_warmup / region.step_length = 1e\+09 / 0.1 .* must be <= 6000",
            ),
            (
                "warm states 100000",
                {},
                (*TRAIN, "--env-sim-warm-states", "100000", "--out", "{work}/r"),
                r"sim.warm_states = 100000 must be <= 256",
            ),
            (
                "batch above the buffer",
                {},
                (*TRAIN, "--batch-size", "128", "--buffer-size", "100", "--out", "{work}/r"),
                r"batch_size = 128 must be <= buffer_size = 100",
            ),
            (
                "buffer below learning-starts",
                {},
                (*TRAIN, "--buffer-size", "500", "--out", "{work}/r"),
                r"learning_starts = 1000 must be <= buffer_size = 500",
            ),
            ("n-step 100000", {}, (*TRAIN, "--n-step", "100000"), r"--n-step.*\[1, 100\]"),
            ("lr 1e30", {}, (*TRAIN, "--lr", "1e30"), r"--lr: must be finite and in \(0, 1\]"),
            ("buffer-size 1", {}, (*TRAIN, "--buffer-size", "1"), r"--buffer-size.*>= 2"),
            ("gamma 1.0", {}, (*TRAIN, "--gamma", "1.0"), r"--gamma.*\[0, 0.999\]"),
            (
                "weights of -1e308",
                {},
                (*TRAIN, "--env-reward-collision", "-1e308", "--env-reward-politeness", "-1e308"),
                r"--env-reward-collision: must be finite and in \[-1000, 1000\]",
            ),
            ("agent twice", {}, (*TRAIN, "--agent", "gm"), r"--agent: given more than once"),
            (
                "progress and no-progress",
                {},
                (*TRAIN, "--progress", "--no-progress"),
                r"--progress/--no-progress: given more than once \(as --progress and --no-",
            ),
            (  # -1e-3 read as a number, not as an unknown option
                "negative e-notation",
                {},
                (
                    *TRAIN,
                    "--env-reward-collision",
                    "-1e-3",
                    "--env-reward-speed",
                    "-1.1",
                    "--out",
                    "{work}/r",
                ),
                r"\[collision \+ politeness, speed\] = \[-0.101, -1.1\]",
            ),
        ]
    ],  # fmt: skip
    Case("regions option twice", cli("regions", "--json", "--json"), r"--json: given more"),
    Case(
        "training stops at a NaN TD loss",
        diverging_run,
        r"training stopped at env step \d+: td_loss = nan .* last checkpoint is left",
        checkpoint_finite,
    ),  # fmt: skip
    Case(
        "env config reward a dict",
        env_config(reward={"mode": "raw"}),
        r"env config: reward must be a RewardConfig, got dict",
    ),  # fmt: skip
    Case("env config sim a string", env_config(sim="x"), r"env config: sim must be a SimConfig"),
    *[
        Case(f"make-regions {name}", make_regions(*extra), expect, nothing_at("gen"))
        for name, extra, expect in [
            ("main_vph 0", ("--range", "main_vph=0,0"), r"main_vph .*\[1, 3600\], got 0"),
            (
                "range twice",
                ("--range", "tau=1.2,1.4", "--range", "tau=1.5,1.6"),
                r"--range tau: given twice \(tau=1.2,1.4 and tau=1.5,1.6\)",
            ),
            ("out .", ("--out", "."), r"--out \.: name the folder itself"),
        ]
    ],
    Case("make-regions out a symlink", out_link, r"--out .*link: is a symbolic link"),
    # -- end ranges
    # -- issue 25: the env's step and info
    Case("step nan", step_with(float("nan")), r"action nan is not in the action space Discrete"),
    Case("step a string", step_with("left"), r"action 'left' is not in the action space"),
    Case("step None", step_with(None), r"action None is not in the action space"),
    Case("step a list", step_with([1, 2]), r"action \[1, 2\] is not in the action space"),
    Case("step a float", step_with(1.0), r"action 1.0 is not in the action space"),
    Case("step a bool", step_with(True), r"action True is not in the action space"),
    Case("step 5", step_with(5), r"action 5 is not in the action space Discrete\(5\)"),
    Case("env config a dict", env_config_of({"speed_levels": 3}), r"config must be an EnvConfig"),
    Case("env config a string", env_config_of("x"), r"config must be an EnvConfig .*, got str"),
    # -- end env
]


# -- running ---------------------------------------------------------------------------------
def build_base(folder: Path) -> Path:
    """The test region of tests/conftest.py, built once with netconvert."""
    sys.path.insert(0, str(TESTS))
    from conftest import make_region

    return make_region(folder / "test_road")


def run_case(case: Case, base: Path, scratch: Path) -> str | None:
    """None if the case is refused as it should be, else what went wrong."""
    work = Path(tempfile.mkdtemp(prefix="case_", dir=scratch))
    shutil.copytree(base, work / "region", symlinks=True)
    made = case.make(work)
    start = time.perf_counter()
    if callable(made):
        problem = _api(made, case.expect)
    else:
        problem = _cli(made, case.expect, work)
    if problem is None and time.perf_counter() - start > TIMEOUT_S:
        problem = f"took {time.perf_counter() - start:.0f} s"
    if problem is None and case.after is not None:
        problem = case.after(work)
    return problem


def _api(call: Callable[[], object], expect: str) -> str | None:
    from dle_sumo.errors import DLEError

    try:
        call()
    except DLEError as exc:
        return _message(str(exc), expect)
    except Exception as exc:  # noqa: BLE001  (the point: anything else is a finding)
        return f"raised {type(exc).__name__}: {exc}"
    return "accepted silently"


def _cli(argv: list[str], expect: str, work: Path) -> str | None:
    command = [sys.executable, "-m", "dle_sumo.cli", *argv]
    try:
        done = subprocess.run(command, capture_output=True, text=True, timeout=TIMEOUT_S, cwd=work)
    except subprocess.TimeoutExpired:
        return f"hung (> {TIMEOUT_S:.0f} s)"
    if done.returncode == 0:
        return "accepted silently (exit 0)"
    if "Traceback" in done.stderr:
        return "traceback: " + done.stderr.strip().splitlines()[-1]
    lines = done.stderr.strip().splitlines()
    if len(lines) != 1:
        return f"{len(lines)} lines on stderr: {done.stderr.strip()[:300]!r}"
    return _message(lines[0], expect)


def _message(message: str, expect: str) -> str | None:
    if "\n" in message:
        return f"a message of several lines: {message!r}"
    if not re.search(expect, message):
        return f"message does not match {expect!r}: {message}"
    return None


def main() -> int:
    failed = 0
    with tempfile.TemporaryDirectory(prefix="dle_sweep_") as tmp:
        scratch = Path(tmp)
        base = build_base(scratch / "base")
        for case in CASES:
            start = time.perf_counter()
            problem = run_case(case, base, scratch)
            status = "ok  " if problem is None else "FAIL"
            failed += problem is not None
            took = time.perf_counter() - start
            print(f"{status} {took:5.1f}s  {case.name}" + (f": {problem}" if problem else ""))
    print(f"{len(CASES) - failed}/{len(CASES)} bad inputs refused cleanly")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
