"""The bad-input sweep (tests/bad_input_sweep.py) under pytest: the cases whose commands
start in under a second run by default, those that import torch only with ``-m slow``."""

from __future__ import annotations

import pytest
from bad_input_sweep import CASES, run_case

FAST = [c for c in CASES if not c.slow]
SLOW = [c for c in CASES if c.slow]


def test_the_sweep_covers_enough_kinds():
    assert len(CASES) >= 40
    assert len({c.name for c in CASES}) == len(CASES)


@pytest.mark.parametrize("case", FAST, ids=[c.name for c in FAST])
def test_bad_input_is_refused_in_one_line(case, road_region, tmp_path):
    assert run_case(case, road_region, tmp_path) is None


@pytest.mark.slow
@pytest.mark.parametrize("case", SLOW, ids=[c.name for c in SLOW])
def test_bad_cli_value_is_refused_in_one_line(case, road_region, tmp_path):
    assert run_case(case, road_region, tmp_path) is None
