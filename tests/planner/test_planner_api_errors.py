"""Bad input at the planner's public API: one clear ValueError line naming the value."""

import math

import numpy as np
import pytest

from planner.params import PlannerParams


def one_line(err) -> None:
    assert "\n" not in str(err.value)


# --- PlannerParams ---------------------------------------------------------------------
@pytest.mark.parametrize("values, message", [
    ({"c1": "0.5"}, r"c1 \(step_gain\) must be a real number, got '0.5' \(str\)"),
    ({"K": None}, r"K \(distance_factor_m\) must be a real number, got None"),
    ({"max_step_m": True}, r"max_step_m must be a real number, got True \(bool\)"),
    ({"d_s": [0.1]}, r"d_s \(safe_distance_m\) must be a real number"),
    ({"c1": math.nan}, r"c1 \(step_gain\) must be a finite number > 0, got nan"),
    ({"l": math.inf}, r"l \(memory_radius_m\) must be a finite number > 0, got inf"),
    ({"perturbation_m": math.nan}, "perturbation_m must be a finite number >= 0"),
    ({"phi": math.nan}, r"phi \(deadlock_angle_deg\) must be in \(0, 180\]"),
    ({"c3": 2.5}, r"c3 \(candidate_count\) must be an integer, got 2.5 \(float\)"),
    ({"c3": "16"}, r"c3 \(candidate_count\) must be an integer, got '16'"),
    ({"c3": True}, r"c3 \(candidate_count\) must be an integer, got True \(bool\)"),
    ({"c3": math.inf}, r"c3 \(candidate_count\) must be an integer, got inf"),
    ({"c3": math.nan}, r"c3 \(candidate_count\) must be an integer, got nan"),
    ({"deadlock_window": 2.5}, "deadlock_window must be an integer, got 2.5"),
    ({"deadlock_reversals": 1.5}, "deadlock_reversals must be an integer, got 1.5"),
    ({"perturbation_retries": 0.5}, "perturbation_retries must be an integer, got 0.5"),
    ({"memory_patience": "5"}, "memory_patience must be an integer, got '5'"),
    ({"failed_block_decisions": 2.2}, "failed_block_decisions must be an integer, got 2.2"),
    ({"travelling_configuration": 3}, "travelling_configuration must be a non-empty name"),
])
def test_params_wrong_type_or_non_finite(values, message):
    with pytest.raises(ValueError, match=message) as err:
        PlannerParams.from_mapping(values)
    one_line(err)


@pytest.mark.parametrize("mapping", [[("c1", 0.5)], "c1=0.5", 0.5, ("c1",)])
def test_params_from_non_mapping(mapping):
    with pytest.raises(ValueError, match="planner parameters must be a mapping name -> value.*"
                                         f"got {type(mapping).__name__}") as err:
        PlannerParams.from_mapping(mapping)
    one_line(err)


@pytest.mark.parametrize("key, value", [
    ("c3", 2.0), ("candidate_count", np.float64(24.0)), ("deadlock_window", 4.0),
    ("perturbation_retries", 0.0), ("memory_patience", np.int64(3)),
])
def test_params_integral_count_becomes_int(key, value):
    p = PlannerParams.from_mapping({key: value})
    stored = getattr(p, PlannerParams.ALIASES.get(key, key))
    assert stored == value and isinstance(stored, int | np.integer)
    assert not isinstance(stored, float)


def test_params_real_numbers_kept_as_given():
    p = PlannerParams.from_mapping({"c1": 1, "K": np.float64(2.0), "phi": 90})
    assert (p.step_gain, p.distance_factor_m, p.deadlock_angle_deg) == (1, 2.0, 90)
    assert PlannerParams().replace(c3=8.0).candidate_count == 8
