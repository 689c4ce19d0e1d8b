"""Bug2 ends every run on a generated building: where its follower lost the boundary it hit
and went round a loop of its own path, or back and forth in a corner, it ran out of its
decisions before (planner/README.md, "Baselines: Bug2 and APF")."""

import pytest


@pytest.mark.parametrize("seed, why", [(1011, "twice round a loop of its own path"),
                                       (1026, "went back and forth within 1.5 m")])
def test_bug2_ends_unreachable_where_its_follower_cycles(seed, why, run_generated):
    result, _ = run_generated(seed, "bug2")
    assert result["status"] == "unreachable", result["status"]
    assert why in result["unreachable_reason"]
    assert result["decisions"] < 500
