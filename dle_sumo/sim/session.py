"""The libsumo simulation behind an environment: start, seeded reset, the ego's controls.

libsumo holds one simulation per process, so a process has one open ``SumoSession`` (a
second is refused until the first is closed); it switches regions by reloading. Resets are
cheap and seeded: each region keeps a pool of warmed-up traffic states (SUMO saved states,
made once per process), and a reset loads one of them with the episode's seed, so the
traffic after the reset follows that seed. The states' temp folder is named after the
process and removed on close, collection or exit; those of dead processes are reaped.
"""

from __future__ import annotations

import contextlib
import math
import os
import shutil
import sys
import tempfile
import weakref
from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar

import libsumo
import numpy as np

from dle_sumo.errors import Config, DLEError
from dle_sumo.regions import Region
from dle_sumo.sim.behaviours import BehaviourRunner
from dle_sumo.sim.binaries import sumo_binary, sumo_error

EGO = "ego"
EGO_ROUTE = "ego_route"
# The ego ignores safe speeds and right of way (so it can collide) but keeps its
# acceleration limits; it never changes lanes on its own.
EGO_SPEED_MODE = 0b00110
EGO_LANE_CHANGE_MODE = 0
GUI_VIEW, GUI_ZOOM = "View #0", 400.0  # sumo-gui's first view; zoom in % (about 250 m wide)
EGO_COLOUR = (255, 0, 0, 255)
GUI_START_RETRIES = 10
STATE_DIR_PREFIX = "dle_sumo_states_pid"  # + "<pid>_<random>": the process that made it

# The session holding this process's one libsumo simulation, as (pid, weak reference).
# The module's only mutable state, global because libsumo is: a second session would
# silently drive the first one's vehicles. The pid frees a forked child (its own process
# and libsumo); the weak reference frees the slot of a session collected unclosed.
_holder: tuple[int, weakref.ref] | None = None


@dataclass(frozen=True)
class SimConfig(Config):
    """How SUMO runs under the env. The defaults are the ones the findings validated."""

    warm_states: int = 16  # warmed-up traffic states per region to start episodes from
    extra_warmup: float = 5.0  # s: each episode runs 0..extra_warmup s of its own traffic first
    insert_attempts: int = 50  # steps to wait for the ego's insertion before re-sampling
    gui: bool = False  # show sumo-gui through TraCI instead of libsumo

    RANGES: ClassVar[dict] = {
        "warm_states": (1, None),
        "extra_warmup": (0.0, None),
        "insert_attempts": (1, None),
    }
    WHERE: ClassVar[str] = "sim config"


def sumo_args(region: Region, seed: int) -> list[str]:
    return [
        "-n", str(region.net_file),
        "-r", str(region.route_file),
        "--step-length", str(region.step_length),
        "--seed", str(int(seed)),
        "--no-step-log", "true",
        "--no-warnings", "true",
        "--collision.action", "warn",
        "--collision.check-junctions", "true",
        "--collision.mingap-factor", "0",
        *(["--begin", str(region.begin)] if region.begin else []),
        *region.sumo_options,
    ]  # fmt: skip


class SumoSession:
    """One running SUMO: owns the libsumo connection and the warm-state files."""

    def __init__(self, config: SimConfig | None = None):
        global _holder
        check_free()
        self.config = config or SimConfig()
        self.sumo = libsumo
        self._started = False
        self.closed = False
        self._state_dir = _new_state_dir()
        # removes the warm states when the session is closed, collected, or at exit
        self._remove_states = weakref.finalize(self, _remove_own_dir, self._state_dir, os.getpid())
        self._states: dict[Path, list[Path]] = {}
        self.region: Region | None = None
        self._behaviours: dict[Path, BehaviourRunner] = {}  # per region with any
        self.behaviour: BehaviourRunner | None = None  # the episode's region's
        self.collision = None  # SUMO's record of the ego's last collision
        self.lost: str | None = None  # "teleported" when SUMO teleported the ego
        _holder = (os.getpid(), weakref.ref(self))

    # -- lifecycle -------------------------------------------------------------------
    def _load(self, args: list[str], region: Region) -> None:
        what = "sumo-gui (is the display running?)" if self.config.gui else "SUMO"
        try:
            with sumo_reported(region, what):
                if self._started:
                    self.sumo.load(args)
                else:
                    self._start(args)
        except DLEError:
            self._started = False
            raise
        self.region = region

    def _start(self, args: list[str]) -> None:
        if self.config.gui:
            import traci

            # --start: run without waiting for the play button; --quit-on-end: close with it
            # retries relaunch sumo-gui: a few do for a small net; 60 (traci's) take a minute
            # to report a display that cannot open
            command = [sumo_binary("sumo-gui"), "--start", "--quit-on-end", *args]
            traci.start(command, numRetries=GUI_START_RETRIES)
            self.sumo = traci
        else:
            self.sumo.start(["sumo", *args])
        self._started = True

    def close(self) -> None:
        """Ends the simulation and frees the process's slot for another session."""
        if self._started:
            try:
                self.sumo.close()
            except Exception:  # already closed by SUMO itself
                pass
            self._started = False
        self.closed = True
        self._remove_states()

    def _warm_states(self, region: Region) -> list[Path]:
        """The region's pool of warmed-up traffic states, made on first use."""
        if region.folder in self._states:
            return self._states[region.folder]
        folder = self._state_dir / region.id
        folder.mkdir(exist_ok=True)
        states = []
        for k in range(self.config.warm_states):
            self._load(sumo_args(region, seed=10_000 + k), region)
            self.sumo.simulationStep(region.begin + region.warmup)
            path = folder / f"warm_{k}.xml"
            self.sumo.simulation.saveState(str(path))
            states.append(path)
        self._states[region.folder] = states
        return states

    # -- episodes --------------------------------------------------------------------
    def reset(self, region: Region, rng: np.random.Generator) -> None:
        """Starts an episode: a warm traffic state, the episode's seed, then the ego."""
        self.check_open()
        states = self._warm_states(region)
        state = states[int(rng.integers(len(states)))]
        seed = int(rng.integers(2**31 - 1))
        self._load([*sumo_args(region, seed), "--load-state", str(state)], region)
        extra = float(rng.uniform(0.0, self.config.extra_warmup))
        steps = int(round(extra / region.step_length))
        if steps:
            self.sumo.simulationStep(self.sumo.simulation.getTime() + steps * region.step_length)
        self._insert_ego(region, rng)
        self.behaviour = None
        if region.behaviours:  # drawn only here, so other regions' episodes are unchanged
            if region.folder not in self._behaviours:
                self._behaviours[region.folder] = BehaviourRunner(region)
            self.behaviour = self._behaviours[region.folder]
            self.behaviour.new_run(int(rng.integers(2**31 - 1)), self.sumo)

    def _insert_ego(self, region: Region, rng: np.random.Generator) -> None:
        spec = region.ego
        try:
            self.sumo.route.add(EGO_ROUTE, list(spec.route))
        except self.sumo.TraCIException as exc:
            raise DLEError(
                f"{region.folder / 'region.toml'}: ego route {list(spec.route)} is not valid "
                f"in {region.net_file.name} ({exc})"
            ) from None
        vehicle = self.sumo.vehicle
        for _attempt in range(20):
            lane = int(rng.choice(spec.depart_lanes))
            pos = float(rng.uniform(*spec.depart_pos))
            speed = float(rng.uniform(*spec.depart_speed))
            try:
                vehicle.add(
                    EGO, EGO_ROUTE, typeID=spec.vtype, depart="now",
                    departLane=str(lane), departPos=f"{pos:.2f}", departSpeed=f"{speed:.2f}",
                )  # fmt: skip
            except self.sumo.TraCIException as exc:
                raise DLEError(
                    f"{region.folder / 'region.toml'}: cannot insert the ego (ego.vtype "
                    f"'{spec.vtype}', lane {lane}, depart_pos {pos:.1f}): {exc}"
                ) from None
            for _ in range(self.config.insert_attempts):
                self.sumo.simulationStep()
                if self.sumo.simulation.getDepartedNumber() and EGO in (
                    self.sumo.simulation.getDepartedIDList()
                ):
                    vehicle.setSpeedMode(EGO, EGO_SPEED_MODE)
                    vehicle.setLaneChangeMode(EGO, EGO_LANE_CHANGE_MODE)
                    vehicle.setSpeed(EGO, speed)
                    if self.config.gui:
                        self._show_ego()
                    return
            vehicle.remove(EGO)
        raise DLEError(f"{region.folder}: the ego could not be inserted on {spec.route[0]}")

    def _show_ego(self) -> None:
        """sumo-gui: the ego red and ringed, the view following it (set again each
        episode: a reload forgets them)."""
        self.sumo.vehicle.setColor(EGO, EGO_COLOUR)
        self.sumo.vehicle.highlight(EGO, EGO_COLOUR)
        self.sumo.gui.trackVehicle(GUI_VIEW, EGO)
        self.sumo.gui.setZoom(GUI_VIEW, GUI_ZOOM)

    def advance(self, seconds: float) -> tuple[bool, bool]:
        """Runs one decision period; stops early on the ego's collision or arrival.

        Returns (collided, arrived). Collisions are checked every SUMO step because
        SUMO reports only the last step's; the ego's collision record (collider, victim,
        type, lane, speeds) is kept in ``self.collision``. A teleport of the ego (SUMO
        moves a vehicle stuck for ``--time-to-teleport`` s) stops it too, with
        ``self.lost = "teleported"``. SUMO reports a removed ego as arrived.
        """
        sim = self.sumo.simulation
        self.collision = self.lost = None
        assert self.region is not None, "advance() before reset()"
        steps = int(round(seconds / self.region.step_length))
        if self.behaviour is not None:
            self.behaviour.apply(self.sumo)
        for _ in range(steps):
            self.sumo.simulationStep()
            if sim.getCollidingVehiclesNumber() and EGO in sim.getCollidingVehiclesIDList():
                records = [c for c in sim.getCollisions() if EGO in (c.collider, c.victim)]
                self.collision = records[0] if records else None
                return True, False
            if sim.getStartingTeleportNumber() and EGO in sim.getStartingTeleportIDList():
                self.lost = "teleported"
                return False, False
            if sim.getArrivedNumber() and EGO in sim.getArrivedIDList():
                return False, True
        return False, False

    def check_open(self) -> None:
        if self.closed:
            raise DLEError("this env is closed (close() was called); make a new one")

    def ego_present(self) -> bool:
        """The ego is in the network: not arrived, removed, or mid-teleport."""
        return EGO in self.sumo.vehicle.getIDList()


def check_free() -> None:
    """Refuses a second open session in this process (libsumo holds one simulation)."""
    if _holder is None or _holder[0] != os.getpid():
        return
    session = _holder[1]()
    if session is not None and not session.closed:
        raise DLEError(
            "another DLESumoEnv is open in this process, and libsumo holds one simulation "
            "per process: close() it first, or run several envs in subprocesses "
            "(gymnasium.vector.AsyncVectorEnv)"
        )


def _new_state_dir() -> Path:
    """A temp folder for warm states, named after this process, once the folders of
    dead processes (killed before their cleanup ran) are removed."""
    reap_state_dirs()
    return Path(tempfile.mkdtemp(prefix=f"{STATE_DIR_PREFIX}{os.getpid()}_"))


def _remove_own_dir(folder: Path, pid: int) -> None:
    """Removes the folder in the process that made it, not in a forked child exiting."""
    if os.getpid() == pid:
        shutil.rmtree(folder, ignore_errors=True)


def reap_state_dirs(root: Path | None = None) -> list[Path]:
    """Removes the warm-state folders under ``root`` (the temp dir) whose process is gone."""
    removed = []
    for folder in Path(root or tempfile.gettempdir()).glob(f"{STATE_DIR_PREFIX}*_*"):
        pid = folder.name.removeprefix(STATE_DIR_PREFIX).partition("_")[0]
        if pid.isdigit() and folder.is_dir() and not _alive(int(pid)):
            shutil.rmtree(folder, ignore_errors=True)
            removed.append(folder)
    return removed


def _alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process
        return True
    return True


class _Captured:
    text = ""


@contextlib.contextmanager
def _captured_stderr(captured: _Captured):
    """SUMO writes its errors to the C-level stderr: catch them so they reach the message."""
    sys.stderr.flush()
    saved = os.dup(2)
    with tempfile.TemporaryFile() as file:
        os.dup2(file.fileno(), 2)
        try:
            yield
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            file.seek(0)
            captured.text = file.read().decode(errors="replace")
            if captured.text.strip() and not sumo_error(captured.text):
                sys.stderr.write(captured.text)  # warnings of a start that worked


@contextlib.contextmanager
def sumo_reported(region: Region, what: str = "SUMO"):
    """Starting or loading SUMO: a failure becomes one DLEError with SUMO's own error line
    (libsumo's exception says only "Could not parse commandline options."), its lines
    folded into one ("...; In file '...'; At line/column 28/6."): the CLI prints one line."""
    captured = _Captured()
    try:
        with _captured_stderr(captured):
            yield
    except DLEError:
        raise
    except Exception as exc:  # libsumo raises TraCIException / FatalTraCIError
        lines = (sumo_error(captured.text) or str(exc)).splitlines()
        message = "; ".join(line.strip() for line in lines if line.strip()) or type(exc).__name__
        raise DLEError(f"{what} failed to start for {region.folder}: {message}") from None


def heading_from_sumo_angle(angle_deg: float) -> float:
    """SUMO's angle (degrees, clockwise from north) as a mathematical heading (rad)."""
    return math.pi / 2 - math.radians(angle_deg)
