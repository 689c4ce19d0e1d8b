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


def test_a_gap_route_the_scan_blocks_at_once_falls_back_to_following(monkeypatch):
    # every route move inadmissible: the gap route ends at its first move, and the robot
    # follows the boundary of its deadlock (it crashed with no episode to follow before)
    from amoeba_bullet.scene import generate_building
    from amoeba_bullet.simulation import Simulation
    from planner.state_scan_route import ScanRouteState

    def blocked(self, s, xy, head, config):
        return xy, head, 0.0, False

    monkeypatch.setattr(ScanRouteState, "_route_move", blocked)
    scene, _ = generate_building(5003)
    with Simulation(scene, planner="shape-shifting", engine="planar", max_decisions=40) as sim:
        sim.run()
    moves = sim.planner.transitions
    first = next(k for k, t in enumerate(moves) if t.reason == "DL")
    assert [t.reason for t in moves[first:first + 3]] == ["DL", "scan_route",
                                                          "scan_route_blocked"]
    back = [t for t in moves[first + 2:first + 4] if t.to_state.value == "boundary_following"]
    assert back and back[0].decision_index == moves[first].decision_index
