"""PlannerParams: aliases, validation of the paper's constraints, round trip."""

import pytest

from planner.params import PlannerParams


def test_defaults_valid_and_paper_values():
    p = PlannerParams()
    assert p.deadlock_angle_deg == 100.0  # phi = 100 deg in all the paper's experiments
    assert p.memory_radius_m == 5.0  # l = 5 m
    assert p.tracking_distance_m - p.tracking_tolerance_m >= p.safe_distance_m


def test_aliases_and_field_names_accepted():
    p = PlannerParams.from_mapping({"c1": 0.4, "c3": 24, "K": 2.0, "d_s": 0.15, "phi_deg": 90,
                                    "D_fo": 0.5, "xi": 0.1, "l": 4.0, "delta": 0.3,
                                    "step_disturbance": 0.2})
    assert (p.step_gain, p.candidate_count, p.distance_factor_m) == (0.4, 24, 2.0)
    assert (p.safe_distance_m, p.deadlock_angle_deg, p.memory_arrival_m) == (0.15, 90, 0.3)
    assert p.step_disturbance == 0.2
    assert PlannerParams.from_mapping(p.to_dict()) == p


def test_unknown_key_names_key_and_lists_valid():
    with pytest.raises(ValueError, match="unknown planner parameter 'c9'.*step_gain"):
        PlannerParams.from_mapping({"c9": 1})


def test_key_given_twice():
    with pytest.raises(ValueError, match="given twice"):
        PlannerParams.from_mapping({"c1": 0.4, "step_gain": 0.5})


@pytest.mark.parametrize("values, message", [
    ({"D_fo": 0.3, "xi": 0.25, "d_s": 0.1}, "D_fo - xi must be >= d_s"),
    ({"c3": 0}, "c3"),
    ({"c3": 2.5}, "c3"),
    ({"d_s": -0.1}, "d_s"),
    ({"phi_deg": 0}, "phi"),
    ({"c2": 1.5}, "c2"),
    ({"clearance_metric": "manhattan"}, "clearance_metric"),
    ({"follow_side": "up"}, "follow_side"),
    ({"gap_probes": 2}, "gap_probes must be True or False, got 2"),
    ({"follow_one_boundary": "no"}, "follow_one_boundary"),
])
def test_constraint_violations_rejected(values, message):
    with pytest.raises(ValueError, match=message) as err:
        PlannerParams.from_mapping(values)
    assert "\n" not in str(err.value)


def test_replace_validates():
    p = PlannerParams().replace(c3=32)
    assert p.candidate_count == 32
    with pytest.raises(ValueError):
        p.replace(d_s=-1)


def test_readme_parameter_table_lists_every_field():
    import dataclasses
    from pathlib import Path

    from planner.params import PlannerParams

    text = (Path(__file__).resolve().parents[2] / "planner" / "README.md").read_text()
    missing = [f.name for f in dataclasses.fields(PlannerParams) if f"`{f.name}`" not in text]
    assert not missing, f"planner/README.md parameter table lacks {missing}"


def test_readme_lists_every_transition_reason():
    from pathlib import Path

    from planner.observation import Reason

    text = (Path(__file__).resolve().parents[2] / "planner" / "README.md").read_text()
    listed = text.split("reasons are", 1)[1].split("\n\n", 1)[0]
    missing = [r.value for r in Reason if f"`{r.value}`" not in listed]
    assert not missing, f"planner/README.md's list of transition reasons lacks {missing}"
