"""A robot hemmed in by its scan in a generated building (planner/README.md, "Hemmed in"):
it drives back along its own record instead of standing still, and a shuttle between the
same poses there is a deadlock, so the run ends within its budget with a verdict of the
planner's (before: 40 decisions standing still, "stuck")."""

import pytest


@pytest.mark.slow
def test_a_hemmed_in_narrow_shape_does_not_stand_still_until_stuck(run_generated,
                                                                    monkeypatch):
    # generated building 1003: the "d" runs into the corner of a room at (8.2, 11.0) where
    # no candidate, no step back and no route through the scan is admissible. The gap
    # route at a deadlock (planner/README.md) takes the robot another way there, so it is
    # turned off for this test: every route's passage counts as driven before
    from planner.record import DrivenPath

    monkeypatch.setattr(DrivenPath, "drove_near", lambda self, points, shapes: True)
    result, sim = run_generated(1003)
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
