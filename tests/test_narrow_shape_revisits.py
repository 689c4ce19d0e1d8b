"""A robot that keeps coming back to the same pose without getting closer to its target
(planner/README.md, "Deadlock in a narrow-space shape" and "The last metre"): a narrow
shape shuttling along its axis is in a deadlock (before, only the stall test, after 60
decisions, ended it), and near the goal a route through the scan takes over."""

import math

from planner.record import DrivenPath


def test_revisits_count_the_same_pose_in_the_same_shape():
    path = DrivenPath()
    for k in range(9):  # a d shuttling between two poses 0.3 m apart, facing north
        path.append((0.0, 0.3 * (k % 2)), math.pi / 2, "d")
    assert path.revisits(0) == 4  # rows 0, 2, 4, 6 hold the newest row's pose
    assert path.revisits(5) == 1  # only since row 5: row 6
    path.append((0.0, 0.0), math.pi / 2 + math.radians(30), "d")
    assert path.revisits(0) == 0  # turned by 30 deg: another pose
    path.append((0.0, 0.0), math.pi / 2, "T")
    assert path.revisits(0) == 0  # another shape
    walk = DrivenPath()
    for k in range(20):
        walk.append((0.3 * k, 0.0), 0.0, "d")
    assert walk.revisits(0) == 0


def test_a_narrow_shape_shuttling_at_a_wall_deadlocks_within_a_few_moves(run_generated):
    # generated building 2020 (not a study building): the robot reaches a gap in d and
    # cannot line up with it; it went back and forth along its axis for about 50
    # decisions twice (368 decisions, 112 m, 8.9 x the oracle)
    result, _ = run_generated(2020)
    assert result["status"] == "reached", result["status"]
    assert result["path_length_m"] < 0.6 * 111.9, result["path_length_m"]
    assert result["decisions"] < 250, result["decisions"]


def test_circling_round_the_goal_plans_the_last_metre_through_the_scan(run_generated):
    # generated building 3007 (not a study building): the goal lies beside a wall where
    # the T's centre gets within the tolerance only from the narrow shape; the eq. (5)
    # steps circled round it for about 200 m (671 decisions) before, and the route's
    # change of shape there was refused route after route while it kept d_s less half a
    # cell to the cells
    result, sim = run_generated(3007)
    reasons = [t.reason for t in sim.planner.transitions]
    assert result["status"] == "reached", result["status"]
    assert result["decisions"] < 200, result["decisions"]
    assert "scan_route" in reasons
