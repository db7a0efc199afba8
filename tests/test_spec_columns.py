"""The vehicle columns are one table (spec.VEHICLE_COLUMNS): the indices, the count, the
scales and the relative mask derive from it, and the builder's rows follow it."""

import math

import numpy as np
import pytest

from dle_sumo import spec
from dle_sumo.env.observation import vehicle_rows


def test_indices_count_scales_and_mask_derive_from_the_table():
    names = [c.name for c in spec.VEHICLE_COLUMNS]
    assert spec.VEHICLE_FEATURES == len(names) == 6
    indices = [spec.V_S, spec.V_L, spec.V_SPEED, spec.V_LAT_SPEED, spec.V_HEADING]
    assert [names[i] for i in [*indices, spec.V_IS_EGO]] == [
        "s", "l", "speed", "lateral_speed", "heading", "is_ego"
    ]  # fmt: skip
    assert spec.VEHICLE_SCALES.tolist() == pytest.approx(
        [spec.S_SCALE, spec.L_SCALE, spec.DV_SCALE, spec.VLAT_SCALE, math.pi, 1.0]
    )
    assert spec.VEHICLE.ego_scales[spec.V_SPEED] == spec.V_SCALE
    assert spec.VEHICLE_RELATIVE.tolist() == [True, True, True, False, True, False]
    assert spec.observation_space()["vehicles"].shape == (spec.N_VEHICLES, len(names))


def test_observation_keys_are_the_spaces():
    assert set(spec.Observation.__annotations__) == set(spec.observation_space().spaces)


def test_rows_follow_the_table():
    """The ego row on its own scales; the others relative to it where the table says so,
    the lateral speed absolute; angles wrapped; is_ego kept."""
    values = np.array(
        [
            [10.0, 1.0, 12.0, 0.5, 0.1, 1.0],  # the ego: heading against its lane
            [30.0, -2.0, 8.0, -1.0, 3.5, 0.0],  # heading already against the ego's
        ]
    )
    rows = vehicle_rows(values)
    assert rows.dtype == np.float32
    ego, other = rows
    assert ego.tolist() == pytest.approx([10 / 50, 1 / 10, 12 / 20, 0.5 / 2, 0.1 / math.pi, 1])
    wrapped = (3.5 + math.pi) % (2 * math.pi) - math.pi
    assert other.tolist() == pytest.approx(
        [20 / 50, -3 / 10, -4 / 5, -1 / 2, wrapped / math.pi, 0], rel=1e-6
    )
