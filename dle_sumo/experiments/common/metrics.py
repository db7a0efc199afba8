"""The study's metrics (docs/method.md §8): APR and the collision rate over seeds; and the
driving metrics that evaluate and check-regions both report (the driving score D, mean
speed, distance along the route, the share of episodes that pass the region), and what a
policy chose (each action's share, and the actions just before each kind of crash).

APR = sum_i G^i_pi / sum_i G^i_ref over the test regions i, with G^i the mean episode
reward in region i and G^i_ref that of a reference policy: the region's own optimal
policy (the LM trained only in region i) or GM, as the paper normalised. A policy's APR
is computed per training seed against the reference's mean over seeds; the spread over
seeds gives its confidence interval (``mean_ci``).
"""

from __future__ import annotations

import math
from statistics import NormalDist

import numpy as np

from dle_sumo.env.crashes import KINDS
from dle_sumo.spec import ACTIONS

CI_LEVEL = 0.9  # the paper's intervals: training curves' shading, the study's ± over seeds
# the decisions before a crash whose actions are tallied: a hit from behind within two
# decisions of a "slower" is an ego that braked in front of its follower (docs/learner.md)
PRECURSOR_DECISIONS = 2


def apr(policy_means: dict[str, float], reference_means: dict[str, float]) -> float:
    """sum_i G^i_pi / sum_i G^i_ref over the regions in ``policy_means``."""
    denominator = sum(reference_means[r] for r in policy_means)
    if denominator == 0:
        return float("nan")
    return sum(policy_means.values()) / denominator


def t_quantile(p: float, dof: int) -> float:
    """Student t quantile: exact for 1 and 2 degrees of freedom (2 or 3 seeds), else the
    Cornish-Fisher expansion around the normal quantile (within 1 % from 3 on); numpy and
    the standard library have no t distribution, and scipy is not a dependency."""
    if dof <= 0:
        return float("nan")
    if dof == 1:
        return math.tan(math.pi * (p - 0.5))
    if dof == 2:
        return (2 * p - 1) * math.sqrt(2 / (4 * p * (1 - p)))
    z = NormalDist().inv_cdf(p)
    g1 = (z**3 + z) / 4
    g2 = (5 * z**5 + 16 * z**3 + 3 * z) / 96
    g3 = (3 * z**7 + 19 * z**5 + 17 * z**3 - 15 * z) / 384
    return z + g1 / dof + g2 / dof**2 + g3 / dof**3


def mean_ci(values, level: float = CI_LEVEL) -> tuple[float, float]:
    """(mean, half-width of the two-sided ``level`` confidence interval)."""
    x = np.asarray(values, dtype=float)
    if x.size < 2:
        return float(x.mean()) if x.size else float("nan"), float("nan")
    half = t_quantile(0.5 + level / 2, x.size - 1) * x.std(ddof=1) / math.sqrt(x.size)
    return float(x.mean()), float(half)


# -- driving: how far a policy is from a parked car and from the region's scripted rule ----
def driving_score(g: float, g_park: float, g_rule: float) -> float | None:
    """D = (G - G_park) / (G_rule - G_park) on the same seeds: 0 drives as well as a car
    that only slows down (parks), 1 as well as the region's best scripted rule. A mean
    return says little on its own (the mapped reward pays a parked car too); D puts it on
    that scale. None where the rule does no better than parking (no scale to read)."""
    span = g_rule - g_park
    if not (math.isfinite(span) and span > 0 and math.isfinite(g)):
        return None
    return (g - g_park) / span


def better_rule(summaries: dict[str, dict], rules) -> str:
    """Of the scripted ``rules``, the one whose summary has the higher mean return: D's 1
    and the collision bar the learned drivers are held to (the first of a tie)."""
    return max(rules, key=lambda name: summaries[name]["mean_return"])


def driving_scores(returns: dict[str, float], rules, park: str) -> dict[str, float | None]:
    """D of every policy in ``returns`` (mean returns on the same seeds), against the
    parked car ``park`` and the best of the scripted ``rules`` there (whose D is 1)."""
    g_rule = max(returns[r] for r in rules)
    return {name: driving_score(g, returns[park], g_rule) for name, g in returns.items()}


def pass_line(region) -> float | None:
    """Where an episode passes a region (a ``regions.Region``): the end of its conflict
    zone along the ego's route; None where the manifest declares no zone (no pass rate)."""
    end = float(region.ego.conflict_zone[1])
    return end if end > 0 else None


def driving(episodes, zone_end: float | None) -> dict[str, float | None]:
    """The driving of episodes (``runner.EpisodeStats``): mean speed (m/s, over their
    decisions), distance travelled along the route (m: the ego's route position at the
    end minus at the start) and the share that pass the region. An episode passes when
    the ego's route position at its end lies past the end of the region's conflict zone
    (``pass_line``: the manifest's ``ego.conflict_zone[1]``) and it had no collision;
    ``zone_end`` None (no zone declared, a stand-in env without regions) leaves it None."""
    ends = [] if zone_end is None else [(e.crashed, e.route_end) for e in episodes]
    passed = [not crashed and end > zone_end for crashed, end in ends]
    return {
        "mean_speed": float(np.mean([e.mean_speed for e in episodes])),
        "distance": float(np.mean([e.route_end - e.route_start for e in episodes])),
        "pass_rate": float(np.mean(passed)) if passed else None,
    }


def shares_of(actions) -> dict[str, float] | None:
    """Each action's share of a sequence of action indices (None if it is empty)."""
    taken = np.asarray(actions, dtype=np.int64)
    if not taken.size:
        return None
    counts = np.bincount(taken, minlength=len(ACTIONS)) / taken.size
    return {name: float(counts[i]) for i, name in enumerate(ACTIONS)}


def choices(episodes, before: int = PRECURSOR_DECISIONS) -> dict[str, dict]:
    """What a policy chose over episodes (``runner.EpisodeStats``): each action's share of
    all decisions (all 0 with none), and per crash kind how many of the decisions among
    the last ``before`` of its crashes chose each action (kinds with no crash left out;
    a count of decisions, not crashes: ``crashes.tally`` has those). A crash rate alone
    cannot tell an ego that braked in front of its follower from one hit while holding."""
    if before < 1:
        raise ValueError(f"choices: before must be at least 1, got {before}")
    taken = [a for e in episodes for a in e.actions]
    shares = shares_of(taken) or dict.fromkeys(ACTIONS, 0.0)
    before_crash: dict[str, dict[str, int]] = {}
    for e in episodes:
        if e.crash is None:
            continue
        counts = before_crash.setdefault(e.crash["kind"], dict.fromkeys(ACTIONS, 0))
        for a in e.actions[-before:]:
            counts[ACTIONS[a]] += 1
    known = [kind for kind in KINDS if kind in before_crash]  # KINDS' order, then any other
    order = known + [kind for kind in before_crash if kind not in KINDS]
    return {"action_shares": shares, "actions_before_crash": {k: before_crash[k] for k in order}}


def paired_winner(diff, names: tuple[str, str], level: float = CI_LEVEL) -> dict:
    """The paired difference ``diff`` (return of names[0] minus names[1], per seed): its
    mean, standard error and ``level`` interval, and the winner only where the interval
    excludes 0 (None: no clear winner, one episode included: no interval)."""
    d = np.asarray(diff, dtype=float)
    mean, half = mean_ci(d, level)
    if d.size < 2:  # no interval from one episode: JSON's null, not NaN
        return {"diff": mean, "diff_se": None, "diff_ci": None, "ci_level": level, "winner": None}
    se = float(d.std(ddof=1) / math.sqrt(d.size))
    winner = (names[0] if mean > 0 else names[1]) if abs(mean) > half else None
    return {"diff": mean, "diff_se": se, "diff_ci": half, "ci_level": level, "winner": winner}
