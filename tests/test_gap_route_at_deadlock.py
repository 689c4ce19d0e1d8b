"""A deadlock in front of a gap only another shape fits (planner/README.md, "Which side"):
the route through the scan from there changes shape within its first metres, so it names
no side of a boundary; the robot drives it instead of following a wall round the room."""

def test_a_deadlock_before_a_gap_in_another_shape_takes_the_route_through_it(run_generated):
    # generated building 5003 (not a study building): the T deadlocks at 9.7, 4.7 before a
    # gap only "d" fits; read as a side, the route's back-out to where it changes shape
    # sent the robot round its room: 60.9 m and 47 boundary-following decisions (the
    # oracle's path is 11.9 m)
    result, sim = run_generated(5003)
    assert result["status"] == "reached", result["status"]
    moves = sim.planner.transitions
    first = next(k for k, t in enumerate(moves) if t.reason == "DL")
    assert moves[first + 1].reason == "scan_route"
    assert moves[first + 1].decision_index == moves[first].decision_index
    changes = [r for r in result["reconfigurations"] if r["ok"]]
    assert changes and changes[0]["decision"] > moves[first].decision_index
    assert result["path_length_m"] < 0.5 * 60.9, result["path_length_m"]
    assert result["boundary_following_decisions"] < 10
    assert result["min_clearance_m"] > 0.1
