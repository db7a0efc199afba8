"""The hidden-style pairs (networks/README.md, "A hidden-style pair"): the same net and
route file, regions that differ only in their manifests' declared behaviour (pull_out at
the T-junctions, cut_in at the merge, tailgate against pull_out on tjunction_tailgate,
tailgate and cut_behind against it on tjunction_blindside and, at six side roads,
tjunction_gauntlet),
which the runner applies through TraCI; and the cautious rule C that drives them."""

from __future__ import annotations

import math
import tomllib
from dataclasses import replace

import gymnasium as gym
import libsumo
import pytest

from dle_sumo.env import ENV_ID
from dle_sumo.env.config import EnvConfig
from dle_sumo.errors import DLEError
from dle_sumo.experiments import region_check
from dle_sumo.regions import NETWORKS_DIR, load_region, regions_of_pair
from dle_sumo.sim.behaviours import DEFAULT_SPEED_MODE, BehaviourRunner
from dle_sumo.sim.session import sumo_args

OWN_FIELDS = {"id", "name", "global_position"}  # what names a region, not its traffic
# each pair's declared probabilities, region 1's behaviours then region 2's
PROBS = {
    "tjunction_hidden": [0.0, 1.0],
    "merge_hidden": [0.0, 1.0],
    "tjunction_corridor": [0.0, 1.0],
    "tjunction_tailgate": [1.0, 0.0, 0.0, 1.0],  # tailgate and pull_out, swapped
    # tailgate and cut_behind against pull_out
    "tjunction_blindside": [1.0, 1.0, 0.0, 0.0, 0.0, 1.0],
    "tjunction_gauntlet": [1.0, 1.0, 0.0, 0.0, 0.0, 1.0],  # blindside's, on the corridor
}
PAIRS = tuple(PROBS)


@pytest.mark.parametrize("pair", PAIRS)
def test_the_pair_validates_and_stays_out_of_the_paper_study(pair):
    regions = regions_of_pair(pair)
    assert [r.id for r in regions] == [f"{pair}_1", f"{pair}_2"]
    assert all(r.hidden_context and not r.study for r in regions)
    assert regions[0].net_checksum() == regions[1].net_checksum()
    assert regions[0].route_checksum() == regions[1].route_checksum()
    assert [b.prob for r in regions for b in r.behaviours] == PROBS[pair]


@pytest.mark.parametrize("pair", PAIRS)
def test_manifests_differ_only_in_names_and_the_behaviours_probability(pair):
    folders = (NETWORKS_DIR / f"{pair}_{n}" for n in (1, 2))
    first, second = (tomllib.loads((f / "region.toml").read_text()) for f in folders)
    differ = {k for k in first.keys() | second.keys() if first.get(k) != second.get(k)}
    assert differ == OWN_FIELDS | {"behaviour"}
    assert len(first["behaviour"]) == len(second["behaviour"])
    for one, two in zip(first["behaviour"], second["behaviour"], strict=True):
        assert {k for k in one | two if one.get(k) != two.get(k)} == {"prob"}


def _with_behaviour(region_copy, text: str):
    manifest = region_copy / "region.toml"
    manifest.write_text(manifest.read_text() + "\n[[behaviour]]\n" + text)
    return manifest


@pytest.mark.parametrize(
    ("text", "named"),
    [
        ('kind = "pull_out"\ndrivers = ["ego"]\nprob = 1.5\n', "'behaviour[0].prob'"),
        ('kind = "pull_out"\ndrivers = ["ego"]\nprob = nan\n', "'behaviour[0].prob'"),
        ('kind = "pull_out"\ndrivers = ["ego"]\nprob = -0.1\n', "'behaviour[0].prob'"),
        ('kind = "teleport"\ndrivers = ["ego"]\nprob = 0.5\n', "'behaviour[0].kind'"),
        ('kind = "pull_out"\ndrivers = ["nobody"]\nprob = 0.5\n', "'nobody' is no vType"),
        ('kind = "pull_out"\ndrivers = []\nprob = 0.5\n', "'behaviour[0].drivers'"),
        ('kind = "pull_out"\ndrivers = ["ego"]\n', "'behaviour[0].prob'"),
        (
            'kind = "pull_out"\ndrivers = ["ego"]\nprob = 0.5\nwithin = [50.0, 20.0]\n',
            "'behaviour[0].within' must rise",
        ),
        (
            'kind = "pull_out"\ndrivers = ["ego"]\nprob = 0.5\nwithin = [0.0, inf]\n',
            "'behaviour[0].within'",
        ),
        ('kind = "pull_out"\ndrivers = ["ego"]\nprob = 0.5\nchance = 1\n', "'chance'"),
        ('kind = "cut_in"\ndrivers = ["ego"]\nprob = 1.5\n', "'behaviour[0].prob'"),
        (
            'kind = "cut_in"\ndrivers = ["ego"]\nprob = 0.5\nwait_range = 15.0\n',
            "'behaviour[0].wait_range' is pull_out's",
        ),
        (
            'kind = "tailgate"\ndrivers = ["ego"]\nprob = 0.5\nwait_range = 15.0\n',
            "'behaviour[0].wait_range' is pull_out's",
        ),
        (
            'kind = "tailgate"\ndrivers = ["ego"]\nprob = 0.5\n',
            "'behaviour[0].drivers' names the ego's vType",
        ),
        (
            'kind = "pull_out"\ndrivers = ["ego"]\nprob = 0.5\nbehind = 30.0\n',
            "'behaviour[0].behind' is tailgate and cut_behind's",
        ),
        (
            'kind = "cut_behind"\ndrivers = ["ego"]\nprob = 0.5\n',
            "'behaviour[0].drivers' names the ego's vType",
        ),
        (
            'kind = "cut_behind"\ndrivers = ["car"]\nprob = 0.5\nbehind = inf\n',
            "'behaviour[0].behind'",
        ),
        (
            'kind = "cut_behind"\ndrivers = ["car"]\nprob = 0.5\nwait_range = 15.0\n',
            "'behaviour[0].wait_range' is pull_out's",
        ),
        (
            'kind = "tailgate"\ndrivers = ["ego"]\nprob = 0.5\nbehind = nan\n',
            "'behaviour[0].behind'",
        ),
        (
            'kind = "tailgate"\ndrivers = ["ego"]\nprob = 0.5\nbehind = 0.0\n',
            "'behaviour[0].behind'",
        ),
    ],
)
def test_bad_behaviours_are_refused_in_one_line(region_copy, text, named):
    manifest = _with_behaviour(region_copy, text)
    with pytest.raises(DLEError) as e:
        load_region(region_copy)
    message = str(e.value)
    assert "\n" not in message and str(manifest) in message and named in message


@pytest.mark.parametrize(
    ("text", "needs"),
    [
        ('kind = "cut_in"\ndrivers = ["ego"]\nprob = 0.5\n', "a lane that ends"),
        ('kind = "pull_out"\ndrivers = ["ego"]\nprob = 0.5\n', "a minor approach"),
        ('kind = "tailgate"\ndrivers = ["car"]\nprob = 0.5\n', "a junction with a minor"),
        ('kind = "cut_behind"\ndrivers = ["car"]\nprob = 0.5\n', "a junction with a minor"),
    ],
)
def test_a_behaviour_whose_net_has_nothing_to_act_on_is_refused(region_copy, text, needs):
    """The test region's road has no ending lane and no side road: a hazard declared
    there would never happen, so the first run refuses it instead of studying nothing."""
    manifest = _with_behaviour(region_copy, text)
    region = load_region(region_copy)
    libsumo.start(["sumo", *sumo_args(region, 1)])
    runner = BehaviourRunner(region)
    try:
        with pytest.raises(DLEError) as e:
            runner.new_run(1, libsumo)
        with pytest.raises(DLEError):  # and again: the env keeps its runner after a refusal
            runner.new_run(2, libsumo)
    finally:
        libsumo.close()
    message = str(e.value)
    assert "\n" not in message and str(manifest) in message
    assert "'behaviour[0].kind'" in message and needs in message
    assert repr(text.split('"')[1]) in message  # the kind refused


def test_a_declared_behaviour_resolves_distributions_to_their_vtypes():
    (spec,) = load_region("tjunction_hidden_2").behaviours
    assert len(spec.drivers) == 6
    assert all(d.startswith("tjunction_hidden_side_") for d in spec.drivers)
    assert "ego" in spec.targets and len(spec.targets) == 7
    assert spec.within == (25.0, 50.0) and math.isclose(spec.wait_range, 15.0)


def _acting(region_name: str, seconds: float = 300.0) -> tuple[dict[str, set[str]], set[str]]:
    """Drivers the runner set acting in one seeded run without the ego (as collect runs),
    by kind (pull_out: going, cut_in: cutting, tailgate and cut_behind: tailing, from the
    target's lane or the one beside), and the lanes the cutting ones were seen on after.
    Every other driver keeps SUMO's own speed mode at every period: a released one gets
    it back."""
    region = load_region(region_name)
    runner = BehaviourRunner(region)
    libsumo.start(["sumo", *sumo_args(region, 1)])
    seen: dict[str, set[str]] = {k: set() for k in ("pull_out", "cut_in", "tailgate", "cut_behind")}
    after: set[str] = set()
    try:
        libsumo.simulationStep(region.warmup)
        runner.new_run(1, libsumo)
        for step in range(int(seconds / region.step_length)):
            if step % 10 == 0:
                cutting = set(runner.cutting)
                runner.apply(libsumo)
                seen["pull_out"] |= set(runner.going)
                seen["cut_in"] |= set(runner.cutting)
                new = set(runner.tailing) - seen["tailgate"] - seen["cut_behind"]
                # a cut_behind driver is still in the lane beside its target's until the step
                beside = {v for v in new if libsumo.vehicle.getLaneID(v) != runner.tailing[v][1]}
                seen["cut_behind"] |= beside
                seen["tailgate"] |= new - beside
                present = set(libsumo.vehicle.getIDList())
                after |= {
                    libsumo.vehicle.getLaneID(v)
                    for v in cutting - set(runner.cutting)
                    if v in present
                }
                held = set(runner.going) | set(runner.tailing)
                assert all(
                    libsumo.vehicle.getSpeedMode(v) == DEFAULT_SPEED_MODE for v in present - held
                )
            libsumo.simulationStep()
    finally:
        libsumo.close()
    return seen, after


def test_drivers_pull_out_in_front_of_targets_only_where_declared():
    assert _acting("tjunction_hidden_2")[0]["pull_out"]  # in front of the "av" drivers
    assert not any(_acting("tjunction_hidden_1")[0].values())  # prob 0: they wait


def test_each_region_of_the_tailgate_pair_has_its_own_behaviour_only():
    first, second = (_acting(f"tjunction_tailgate_{n}", 600.0)[0] for n in (1, 2))
    # main-road drivers both ways, behind the "av" drivers; side-road ones in front of them
    assert first["tailgate"] and all(v.startswith(("main_", "opp")) for v in first["tailgate"])
    assert second["pull_out"] and all(v.startswith("side") for v in second["pull_out"])
    assert not first["pull_out"] and not second["tailgate"]


@pytest.mark.parametrize("pair", ["tjunction_blindside", "tjunction_gauntlet"])
def test_each_region_of_the_blindside_pairs_has_its_own_behaviours_only(pair):
    first, second = (_acting(f"{pair}_{n}", 600.0)[0] for n in (1, 2))
    assert first["tailgate"] and first["cut_behind"] and second["pull_out"]
    assert all(v.startswith(("main_", "opp")) for v in first["cut_behind"])
    assert not first["pull_out"] and not second["tailgate"] and not second["cut_behind"]


def _crash(name: str, policy, seed: int) -> str | None:
    """The kind of the ego's crash (None: none) in one seeded episode driven by a rule."""
    env = gym.make(ENV_ID, region=name, config=EnvConfig())
    region = env.unwrapped.regions[0]
    try:
        obs, info = env.reset(seed=seed)
        terminated = truncated = False
        while not (terminated or truncated):
            obs, _, terminated, truncated, info = env.step(policy(obs, info, libsumo, region))
    finally:
        env.close()
    return (info.get("crash") or {}).get("kind")


@pytest.mark.parametrize("seed", [16, 30, 31])
def test_a_tailgater_runs_into_an_ego_that_slows_for_a_waiting_side_road_car(seed):
    """Seeds on which C, slowing for a waiting side-road car, is hit from behind in
    tjunction_tailgate_1; A, keeping up with the traffic, is not, nor is C on the same
    seed and traffic without tailgaters (tjunction_hidden_1: the same net and routes), nor
    is F, which slows only where no car follows close."""

    assert _crash("tjunction_tailgate_1", region_check.cautious, seed) == "hit_from_behind"
    assert _crash("tjunction_tailgate_1", region_check.keep_lane, seed) is None
    assert _crash("tjunction_hidden_1", region_check.cautious, seed) is None
    # F, C but A while a car follows close, sees the tailgater closing in and is not hit
    assert _crash("tjunction_tailgate_1", region_check.cautious_unfollowed, seed) is None


@pytest.mark.parametrize("seed", [10, 34])
def test_a_driver_from_the_next_lane_runs_into_an_ego_that_slows(seed):
    """Seeds on which C is hit from behind in tjunction_blindside_1 but not in
    tjunction_tailgate_1 (the same net, routes and tailgaters, no cut_behind): a faster
    car changed in behind it. F, which reads only its own lane's follower, is hit too; H,
    which keeps up while a car is close behind in the next lane as well, is not, nor A."""
    assert _crash("tjunction_blindside_1", region_check.cautious, seed) == "hit_from_behind"
    assert _crash("tjunction_tailgate_1", region_check.cautious, seed) is None
    assert _crash("tjunction_blindside_1", region_check.cautious_unfollowed, seed) == (
        "hit_from_behind"
    )
    assert _crash("tjunction_blindside_1", region_check.cautious_clear_behind, seed) is None
    assert _crash("tjunction_blindside_1", region_check.keep_lane, seed) is None


@pytest.mark.parametrize("seed", [0, 2])
def test_at_six_side_roads_each_region_crashes_the_rule_that_guesses_it_wrong(seed):
    """Seeds on which the gauntlet's hazards meet the wrong rule in each region: C, slowing
    at its side roads, is hit from behind in region 1, where A and H are not; A, keeping
    up, meets a pull-out at a junction in region 2, where C does not."""
    assert _crash("tjunction_gauntlet_1", region_check.cautious, seed) == "hit_from_behind"
    assert _crash("tjunction_gauntlet_1", region_check.keep_lane, seed) is None
    assert _crash("tjunction_gauntlet_1", region_check.cautious_clear_behind, seed) is None
    assert _crash("tjunction_gauntlet_2", region_check.keep_lane, seed) == "junction"
    assert _crash("tjunction_gauntlet_2", region_check.cautious, seed) is None


def test_ramp_drivers_cut_in_only_where_declared():
    seen, after = _acting("merge_hidden_2")
    assert seen["cut_in"] and after and after <= {"main_merge_1"}  # into the lane beside
    assert not any(_acting("merge_hidden_1")[0].values())  # prob 0: they merge as SUMO has them


def test_rules_are_named_by_letter():
    assert region_check.rules_named(["A", "C"]) == ("A keep_lane", "C cautious")
    assert region_check.rules_named(["C", "F"]) == ("C cautious", "F cautious_unfollowed")
    assert region_check.rules_named(["F", "H"])[1] == "H cautious_clear_behind"
    for bad in (["A"], ["A", "A"], ["A", "Z"]):
        with pytest.raises(DLEError, match="--rules"):
            region_check.rules_named(bad)


@pytest.mark.parametrize("rules", ['["A", "Z"]', '["A"]', '["A", "A"]', '"AC"'])
def test_bad_rules_are_refused_in_one_line(region_copy, rules):
    manifest = region_copy / "region.toml"
    manifest.write_text(f"rules = {rules}\n" + manifest.read_text())
    with pytest.raises(DLEError) as e:
        load_region(region_copy)
    assert "\n" not in str(e.value) and "'rules'" in str(e.value)


def test_cautious_rule_drives_the_pair_against_keep_lane():
    # the manifests name the pair's rules, A and C, so the check (and D's references) use them
    assert load_region("tjunction_hidden_2").rules == ("A", "C")
    assert load_region("tjunction_1").rules == ("A", "B")
    found = region_check.compare_policies(load_region("tjunction_hidden_2"), episodes=2)
    assert set(found["policies"]) == {"A keep_lane", "C cautious"}
    assert found["compared"] == "A - C"
    assert found["policies"]["C cautious"]["episodes"] == 2


@pytest.mark.parametrize("seed", [2, 8, 25])
def test_cautious_rule_keeps_its_gap_where_a_ramp_driver_cuts_in(seed):
    # seeds on which the bold rule A rear-ends a ramp driver cutting in at merge_hidden_2;
    # C, which keeps its gap to a car on the acceleration lane ahead, drives through
    env = gym.make(ENV_ID, region="merge_hidden_2", config=EnvConfig())
    region = env.unwrapped.regions[0]

    def crash(policy):
        obs, info = env.reset(seed=seed)
        terminated = truncated = False
        while not (terminated or truncated):
            obs, _, terminated, truncated, info = env.step(policy(obs, info, libsumo, region))
        return (info.get("crash") or {}).get("kind")

    try:
        assert crash(region_check.keep_lane) == "cut_in"
        assert crash(region_check.cautious) is None
    finally:
        env.close()


def test_cautious_speed_is_the_level_from_which_the_ego_stops_short_of_a_pull_out():
    region = load_region("tjunction_hidden_2")
    (spec,) = region.behaviours
    assert math.isclose(region_check.cautious_speed(region), 8.4)  # 25 m: the 8.33 level
    nearer = replace(region, behaviours=(replace(spec, within=(15.0, 35.0)),))
    assert math.isclose(region_check.cautious_speed(nearer), 16.67 / 3 + 0.065)  # 5.56
    assert math.isclose(region_check.cautious_speed(load_region("tjunction_1")), 8.4)  # none


def test_the_cautious_rule_sees_no_merging_car_where_no_lane_ends():
    # the T-junction pair has no acceleration lane: a side-road car turning into the main
    # road ahead is not a car that must change into the ego's lane
    env = gym.make(ENV_ID, region="tjunction_hidden_1", config=EnvConfig())
    region, seen = env.unwrapped.regions[0], []
    try:
        for seed in range(3):
            obs, info = env.reset(seed=seed)
            terminated = truncated = False
            while not (terminated or truncated):
                seen.append(region_check._merging_ahead(libsumo))
                action = region_check.cautious(obs, info, libsumo, region)
                obs, _, terminated, truncated, info = env.step(action)
    finally:
        env.close()
    assert len(seen) > 100 and not any(seen)
