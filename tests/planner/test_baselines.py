"""Bug2 and APF end a run "unreachable" where their algorithms conclude so."""

import pytest

from planner import make_planner
from planner.footprint import Footprint, FootprintCatalogue
from planner.planar_world import PlanarWorld, run_episode
from planner.scenarios import box, fig9_narrow_gap


def travelling_only() -> FootprintCatalogue:
    return FootprintCatalogue([Footprint("T", "00", 0.67, 1.08)], travelling="T")


def closed_room() -> PlanarWorld:
    """A closed 3 x 3 m room (walls 0.3 m) in a walled field; the goal will be inside."""
    return PlanarWorld([box(5.0, -1.5, 5.3, 1.5), box(8.0, -1.5, 8.3, 1.5),
                        box(5.0, 1.5, 8.3, 1.8), box(5.0, -1.8, 8.3, -1.5)],
                       (-2.0, -5.0, 12.0, 5.0))


@pytest.mark.parametrize("name, reason", [("bug2", "closed on itself"),
                                          ("apf", "local minimum")])
def test_goal_in_a_closed_room_is_unreachable(name, reason):
    planner = make_planner(name, travelling_only())
    rec = run_episode(closed_room(), planner, (0.0, 0.0, 0.0), (6.6, 0.0), "T",
                      max_decisions=1500)
    assert rec.status == "unreachable"
    assert reason in rec.unreachable_reason and rec.unreachable_reason.startswith(name)
    assert rec.decisions < 1500


@pytest.mark.parametrize("name", ["bug2", "apf"])
def test_wall_with_an_opening_is_passed(name):
    # T (1.08 m wide) fits with room on both sides; APF's repulsion needs a wide opening
    sc = fig9_narrow_gap(gap_width_m=3.0)
    planner = make_planner(name, travelling_only())
    rec = run_episode(sc.world(), planner, sc.start_pose, sc.goal, "T", max_decisions=1500)
    assert rec.status == "reached"
    assert rec.min_clearance_m > 0


def test_bug2_goes_round_a_wall_without_opening():
    sc = fig9_narrow_gap(gap_width_m=0.4)  # nothing passes the gap: round an end
    planner = make_planner("bug2", travelling_only())
    rec = run_episode(sc.world(), planner, sc.start_pose, sc.goal, "T", max_decisions=1500)
    assert rec.status == "reached"


def test_apf_progress_window_is_checked():
    with pytest.raises(ValueError, match="progress_window must be an integer >= 1, got 0"):
        make_planner("apf", travelling_only(), progress_window=0)
