"""The studies' policies, described by what they are: the paper study's (Table II), the
scaling study's and the hidden-style pair study's (``HIDDEN``). Plans, runs, tables and
the analysis figures branch on these properties, never on a policy's name, so a new
policy is its agent (``agents/factory.py``) plus one entry here.

A policy's ``variants`` are the tests it gets beyond ``default`` (the weights as trained,
with the local data of the region driven): ``nolocal`` (no local data) and ``swapped``
(another region's data: a held-out one in the scaling study, the pair's other region in
``HIDDEN``); only a policy that uses local data has them. Its ``apr_reference`` makes
its mean return a denominator of APR: ``own`` for the region(s) it trains on alone (the
own-region optimum: LM_1, LM_2; LM_own on each held-out region), ``all`` over all the
regions it trains on (GM: the paper's second normalisation; the scaling study's on its
training regions). Its ``context`` is what it is told of the region beyond the
observation: ``region`` (the region's one-hot: the oracle, the context gap's top; issue
24), ``latent`` (the region's true behaviour probabilities: the oracle of a continuum,
meaningful on a held-out region too), ``history`` (its last observations); a policy that
uses local data infers it too. A
set with an oracle gets the context-gap table (``study/gap.py``): G against its one
context-free LM over all regions (``gap_policies``), and the share each context method
closes.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Literal

from dle_sumo.errors import DLEError

VARIANTS = ("default", "swapped", "nolocal")
VARIANT_NAMES = {"nolocal": "no local data", "swapped": "another region's local data"}
REFERENCES = (None, "own", "all")
CONTEXTS = (None, "region", "latent", "history")


@dataclass(frozen=True)
class Policy:
    """One policy of a study."""

    name: str  # its rows in the tables, its folder of runs
    agent: str  # the learner (a key of ``agents.factory.AGENTS``)
    colour: str  # in the analysis figures (a matplotlib colour)
    trains_on: tuple[int, ...] = (0, 1)  # the paper study: indices of the pair's regions
    uses_local: bool = False  # reads a region's local data (DLE)
    experts_per_region: bool = False  # one expert per training region (GM): grows with n_s
    apr_reference: Literal["own", "all"] | None = None  # the module's docstring
    variants: tuple[str, ...] = ("default",)  # its tests, of VARIANTS
    case_study: bool = False  # the paper study records its case-study episode
    context: Literal["region", "latent", "history"] | None = None  # the module's docstring

    def __post_init__(self):
        where = f"policy {self.name}"
        if self.apr_reference not in REFERENCES:
            raise DLEError(f"{where}: apr_reference must be one of {REFERENCES}")
        if self.context not in CONTEXTS:
            raise DLEError(f"{where}: context must be one of {CONTEXTS}")
        if not self.variants or self.variants[0] != "default" or set(self.variants) - set(VARIANTS):
            raise DLEError(f"{where}: variants must be 'default' then some of {VARIANTS[1:]}")
        if len(self.variants) > 1 and not self.uses_local:
            raise DLEError(f"{where}: only a policy that uses local data is tested without")

    @property
    def plain(self) -> bool:
        """One network, no experts and no local data (an LM): the smallest, fastest model."""
        return not (self.uses_local or self.experts_per_region)

    @property
    def oracle(self) -> bool:
        """Told the region (its one-hot or its true parameter): what knowing it is worth,
        the context gap's top."""
        return self.context in ("region", "latent")

    @property
    def infers_context(self) -> bool:
        """Infers the region from what it sees (local data, its history): a context method,
        whose share of the gap is reported."""
        return self.uses_local or self.context == "history"

    @property
    def model(self) -> str:
        """Its learner's label in the parameter counts (params.json): GM, DLE, LM."""
        return self.agent.upper()

    def label(self, variant: str) -> str:
        """Its name in a table's row of one test variant: "DLE (no local data)"."""
        return self.name if variant == "default" else f"{self.name} ({VARIANT_NAMES[variant]})"


def registry(*policies: Policy) -> dict[str, Policy]:
    """Name -> policy, in table order; a name given twice is refused."""
    names = [p.name for p in policies]
    if len(set(names)) != len(names):
        raise DLEError(f"study policies: names {names} repeat")
    return {p.name: p for p in policies}


LM_COLOUR = "tab:purple"
GM = Policy("GM", "gm", "tab:blue", experts_per_region=True, apr_reference="all")

# Table II: the pair's own-region LMs, the LM of both regions, GM and DLE
STUDY: dict[str, Policy] = registry(
    Policy("LM_1", "lm", "tab:orange", trains_on=(0,), apr_reference="own"),
    Policy("LM_2", "lm", "tab:green", trains_on=(1,), apr_reference="own"),
    Policy("LM_12", "lm", LM_COLOUR, case_study=True),
    GM,
    Policy(
        "DLE", "dle", "tab:red", uses_local=True, variants=("default", "nolocal"), case_study=True
    ),  # fmt: skip
)

# the scaling study: each trains on the n_s training regions, but an own-region reference
# (LM_own), which trains on each held-out region alone; LM_oracle, told each region's true
# parameter, only on a family with a latent field (``Family.latent``: scale_plan.py)
SCALE: dict[str, Policy] = registry(
    Policy("DLE", "dle", "tab:red", uses_local=True, variants=VARIANTS),
    GM,
    Policy("LM_all", "lm", LM_COLOUR),
    Policy("LM_oracle", "latent_oracle", "tab:olive", context="latent"),
    Policy("LM_own", "lm", "tab:gray", apr_reference="own"),
)


# the hidden-style pair study (issue 24; ``reproduce --policies hidden``, or a pair whose
# manifests say hidden_context): Table II's policies bracketed by two context baselines,
# LM told the region (LM_oracle: an upper bound for what knowing the region is worth) and
# LM with in-episode memory (LM_hist: what four observations reveal without local data);
# DLE also gets the pair's other region's data
HIDDEN: dict[str, Policy] = registry(
    *(STUDY[name] for name in ("LM_1", "LM_2", "LM_12")),
    Policy("LM_oracle", "oracle", "tab:olive", context="region"),
    Policy("LM_hist", "hist", "tab:cyan", context="history"),
    GM,
    replace(STUDY["DLE"], variants=("default", "nolocal", "swapped")),
)


def the_reference(policies: dict[str, Policy], kind: str, trains_on: tuple | None = None):
    """The one policy whose mean return is APR's ``kind`` reference (of those trained on
    ``trains_on``, if given)."""
    found = [
        p
        for p in policies.values()
        if p.apr_reference == kind and (trains_on is None or p.trains_on == trains_on)
    ]
    if len(found) != 1:
        raise DLEError(f"study policies: {len(found)} {kind}-region references, not one")
    return found[0]


def learners(policies: dict[str, Policy]) -> list[Policy]:
    """The scaling study's policies trained on the training regions (not a reference
    trained on a held-out region alone)."""
    return [p for p in policies.values() if p.apr_reference != "own"]


def size_policies(policies: dict[str, Policy]) -> list[Policy]:
    """One policy per learner, the one trained on the most regions, the bigger models
    first: what the parameter count against n_s compares (labelled by its agent)."""
    widest: dict[str, Policy] = {}
    for p in policies.values():
        if p.agent not in widest or len(p.trains_on) > len(widest[p.agent].trains_on):
            widest[p.agent] = p
    return sorted(widest.values(), key=lambda p: p.plain)


def gap_policies(policies: dict[str, Policy]) -> tuple[Policy, Policy, list[Policy]] | None:
    """(the context-free LM over all the regions, the oracle, the context methods): the
    context gap's terms; None in a set without an oracle (no gap to measure)."""
    oracles = [p for p in policies.values() if p.oracle]
    if not oracles:
        return None
    bases = [p for p in policies.values()
             if p.plain and p.context is None and len(p.trains_on) > 1]  # fmt: skip
    if len(oracles) != 1 or len(bases) != 1:
        raise DLEError(
            f"study policies: {len(oracles)} oracles and {len(bases)} context-free LMs over "
            "all the regions; the context gap needs one of each"
        )
    return bases[0], oracles[0], [p for p in policies.values() if p.infers_context]


def case_policies(policies: dict[str, Policy] = STUDY) -> tuple[str, ...]:
    """A study's case study compares these (in table order)."""
    return tuple(p.name for p in policies.values() if p.case_study)


def colours() -> dict[str, str]:
    """Policy name -> colour in the figures, of every study."""
    return {p.name: p.colour for p in (*STUDY.values(), *SCALE.values(), *HIDDEN.values())}
