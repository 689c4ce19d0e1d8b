"""A robot hemmed in by its scan in a generated building (planner/README.md, "Hemmed in"):
it drives back along its own record instead of standing still, and a shuttle between the
same poses there is a deadlock, so the run ends within its budget with a verdict of the
planner's (before: 40 decisions standing still, "stuck")."""

import pytest


@pytest.mark.slow
def test_a_hemmed_in_narrow_shape_does_not_stand_still_until_stuck(run_generated):
    # generated building 1015: twice the robot is left with no admissible candidate, no
    # step back and no route through the scan, and drives back along its record. (Building
    # 1003 showed this until the follower came to turn round at a dead end of the contour:
    # it no longer runs into the room's corner there.)
    result, sim = run_generated(1015)
    reasons = [t.reason for t in sim.planner.transitions]
    decided = [r.reason or "" for r in sim.episode.decisions]
    assert result["status"] in ("reached", "unreachable"), result["status"]
    assert result["decisions"] < 1000, result["decisions"]
    assert any("retrace" in r for r in decided)
    assert "DL" in reasons


@pytest.mark.slow
def test_building_1003_ends_with_a_verdict_within_its_budget(run_generated):
    # with the gap route the robot is not hemmed in there; no route keeps d_s to the goal
    result, _ = run_generated(1003)
    assert result["status"] in ("reached", "unreachable"), result["status"]
    assert result["decisions"] < 1000, result["decisions"]
