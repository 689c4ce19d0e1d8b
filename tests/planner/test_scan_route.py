"""The route through the current scan (planner/scan_route.py, planner/state_scan_route.py):
the grid made of one scan, routes through openings the shape fits, none out of a closed
room, and the paper's method using it where both sides of a boundary closed."""

import math
from pathlib import Path

import numpy as np
import pytest

from planner import make_planner
from planner.footprint import Footprint, FootprintCatalogue
from planner.geometry import footprint_clearance
from planner.oracle import Oracle
from planner.planar_world import PlanarWorld, ScannerLayout, run_episode
from planner.scan_route import plan_scan_route, scan_grid
from planner.scenarios import box


def wall(x0, y0, x1, y1, step=0.05):
    n = int(math.hypot(x1 - x0, y1 - y0) / step) + 1
    return np.stack([np.linspace(x0, x1, n), np.linspace(y0, y1, n)], axis=1)


def test_scan_grid_marks_the_points_and_covers_robot_and_goal():
    pts = np.array([[1.0, 1.0], [2.0, -1.0]])
    grid, origin = scan_grid(pts, (0.0, 0.0), (5.0, 3.0), resolution_m=0.05, pad_m=1.0)
    assert grid.sum() == 2
    x1 = origin[0] + grid.shape[1] * 0.05
    y1 = origin[1] + grid.shape[0] * 0.05
    assert origin[0] <= -1.0 and origin[1] <= -2.0 and x1 >= 6.0 and y1 >= 4.0
    i, j = int((1.0 - origin[0]) / 0.05), int((1.0 - origin[1]) / 0.05)
    assert grid[j, i]


def test_route_through_a_doorway_keeps_its_distance(catalogue):
    # a wall across the way with a 1.5 m doorway well off the straight line to the goal
    pts = np.vstack([wall(3.0, -6.0, 3.0, 1.5), wall(3.0, 3.0, 3.0, 8.0)])
    goal = (7.0, -2.0)
    path = plan_scan_route(pts, (0.0, -2.0, 0.0), "T", goal, catalogue, ["T"], 0.1, 0.2)
    assert path is not None
    assert math.dist(path.points[-1], goal) <= 0.2 + 1e-9
    crossing = [p for a, p in zip(path.points[:-1], path.points[1:], strict=True)
                if (a[0] - 3.0) * (p[0] - 3.0) <= 0]
    assert crossing and all(1.5 < p[1] < 3.0 for p in crossing)
    fp = catalogue["T"]
    d = footprint_clearance(pts, path.points, path.headings, fp)
    assert d.min() >= 0.1 - 0.025 - 1e-9  # d_s less half a cell at worst


def test_no_route_out_of_a_closed_room(catalogue):
    pts = np.vstack([wall(-3, -2, 3, -2), wall(3, -2, 3, 2), wall(3, 2, -3, 2),
                     wall(-3, 2, -3, -2)])
    assert plan_scan_route(pts, (0.0, 0.0, 0.0), "T", (6.0, 0.0), catalogue,
                           ["T", catalogue.narrow], 0.1, 0.2) is None


def test_route_uses_the_narrow_shape_where_only_it_fits(catalogue):
    narrow = catalogue.narrow
    gap = catalogue[narrow].width_m + 0.4  # the narrow shape fits, the T does not
    assert gap < catalogue["T"].width_m + 0.2
    # a 6 x 6 m room whose only opening, in its east wall, only the narrow shape fits
    pts = np.vstack([wall(3.0, -3.0, 3.0, -gap / 2), wall(3.0, gap / 2, 3.0, 3.0),
                     wall(-3.0, 3.0, 3.0, 3.0), wall(-3.0, -3.0, 3.0, -3.0),
                     wall(-3.0, -3.0, -3.0, 3.0)])
    goal = (8.0, 0.0)
    assert plan_scan_route(pts, (-1.0, 0.0, 0.0), "T", goal, catalogue, ["T"], 0.1, 0.2) \
        is None
    path = plan_scan_route(pts, (-1.0, 0.0, 0.0), "T", goal, catalogue, ["T", narrow],
                           0.1, 0.2)
    assert path is not None and path.reconfigurations >= 1
    assert narrow in path.configurations


def test_a_routes_change_of_shape_keeps_more_room_than_its_drives(catalogue):
    # the sweep masks keep their own margin (d_s plus half a cell for a route: the change
    # is made where the robot stands and checked there against d_s to the points); the
    # drives' and turns' masks keep d_s less half a cell as before
    from planner.lattice import Lattice

    pts = np.vstack([wall(-3.0, -1.2, 3.0, -1.2), wall(-3.0, 1.3, 3.0, 1.3),
                     wall(0.5, -1.2, 0.5, -0.4)])
    grid, origin = scan_grid(pts, (0.0, 0.0), (2.0, 0.0), resolution_m=0.05, pad_m=1.0)
    shapes = ["T", catalogue.narrow]

    def masks(sweep_margin):
        return Lattice(grid, origin, 0.05, catalogue, shapes, 0.075, 16, stride=2,
                       share=False, sweep_margin_m=sweep_margin).masks()

    same, wider = masks(None), masks(0.125)
    assert np.array_equal(same.free, wider.free) and np.array_equal(same.turn, wider.turn)
    assert same.sweep.keys() == wider.sweep.keys()
    fewer = 0
    for k in same.sweep:
        assert not (wider.sweep[k] & ~same.sweep[k]).any(), k  # a subset
        fewer += int(same.sweep[k].sum() - wider.sweep[k].sum())
    assert fewer > 0


@pytest.mark.slow
def test_closed_room_still_ends_unreachable_with_the_route(catalogue):
    world = PlanarWorld([box(-3.2, -2.2, 3.2, -2.0), box(-3.2, 2.0, 3.2, 2.2),
                         box(-3.2, -2.2, -3.0, 2.2), box(3.0, -2.2, 3.2, 2.2)], (-6, -6, 8, 6))
    rec = run_episode(world, make_planner("shape-shifting", catalogue, seed=1),
                      (0.0, 0.0, 0.0), (6.0, 0.0), max_decisions=1500,
                      layout=ScannerLayout())
    assert rec.status == "unreachable"
    assert "the scan holds no route" in rec.unreachable_reason


def _first_side(world, catalogue, start, goal):
    """The side of the first boundary the fixed robot follows, and its episode record."""
    planner = make_planner("fixed", catalogue, seed=0)
    sides = []
    start_following = planner._start_following

    def watched(s, reason):
        start_following(s, reason)
        sides.append(planner.follow_side)

    planner._start_following = watched
    record = run_episode(world, planner, start, goal, max_decisions=600)
    return sides[0] if sides else None, record


def test_the_side_followed_is_the_way_round_the_scan_shows(catalogue, monkeypatch):
    """A wall across the way whose near end (up) leads under a low ceiling the T does not
    pass (0.8 m) and whose far end (down, 3 m) leads round: the route through the scan at
    the deadlock goes down, so the wall is followed on the left; the wall ends alone
    chose the near end, and the longer way."""
    import planner.state_scan_route as state_scan_route

    world = PlanarWorld([box(3.0, -3.0, 3.2, 1.0), box(-1.0, 1.8, 6.0, 2.0)],
                        (-4.0, -7.0, 10.0, 6.0))
    side, record = _first_side(world, catalogue, (0.0, 0.0, 0.0), (7.0, 0.0))
    assert side == "left"
    assert record.status == "reached"
    monkeypatch.setattr(state_scan_route, "SIDE_PLANS", 0)  # the wall ends decide
    side_ends, record_ends = _first_side(world, catalogue, (0.0, 0.0, 0.0), (7.0, 0.0))
    assert side_ends == "right"
    assert record.path_length_m < record_ends.path_length_m


def test_a_follow_far_longer_than_the_route_seen_gives_way_to_the_route(catalogue,
                                                                        monkeypatch):
    """Sent round the side the route through the scan does not take (forced), the
    follower gives that side up once it has driven DETOUR_FACTOR x the route the scan
    showed at the hit point (plus the slack), and takes a route from there: a shorter run
    than following the side on."""
    import planner.state_scan_route as state_scan_route

    # one wall across the way, its near end 3 m below the hit point and its far end 30 m
    # above it: the forced side climbs the long wall (no dead end turns it round there)
    world = PlanarWorld([box(3.0, -3.0, 3.2, 30.0)], (-4.0, -7.0, 10.0, 33.0))
    route_side = state_scan_route.ScanRouteState._route_side

    def wrong_way(self, s):
        route_side(self, s)  # plans the route and keeps its length
        return "right"

    monkeypatch.setattr(state_scan_route.ScanRouteState, "_route_side", wrong_way)

    def run():
        planner = make_planner("fixed", catalogue, seed=0)
        record = run_episode(world, planner, (0.0, 0.0, 0.0), (7.0, 0.0), max_decisions=600)
        return planner, record

    planner, record = run()
    reasons = [d.reason or "" for d in record.decision_list]
    assert any(state_scan_route.DETOUR in r for r in reasons)
    assert record.status == "reached"
    monkeypatch.setattr(state_scan_route, "DETOUR_FACTOR", math.inf)
    _, record_on = run()
    assert not any(state_scan_route.DETOUR in (d.reason or "") for d in record_on.decision_list)
    assert record.path_length_m < record_on.path_length_m


def test_a_point_under_the_body_does_not_hold_the_robot(catalogue):
    """A scan point deep inside the robot's own footprint (a chunk under the body, between
    the tracks, as physics lets happen) is not an obstacle to it: the robot moves on to
    the goal; the wall points around still count."""
    from planner.observation import Observation

    planner = make_planner("shape-shifting", catalogue, seed=0)
    planner.reset((0.0, 0.0, 0.0), (3.0, 0.0))
    wall_pts = np.vstack([wall(-2.0, -1.5, 6.0, -1.5), wall(-2.0, 1.5, 6.0, 1.5)])
    pts = np.vstack([wall_pts, [[0.05, 0.02], [-0.1, 0.1]]])  # two points under the body
    decision = planner.decide(Observation((0.0, 0.0, 0.0), "T", pts, (3.0, 0.0)))
    assert math.dist(decision.target_xy, (0.0, 0.0)) > 0.1
    assert decision.target_xy[0] > 0.1  # towards the goal
    fp = catalogue[decision.configuration]
    d = footprint_clearance(wall_pts, np.array([decision.target_xy]),
                            np.array([decision.heading_rad]), fp)
    assert d.min() > 0.1  # d_s kept to the real walls


@pytest.mark.parametrize("kind", ["change", "turn"])
def test_a_route_move_a_few_cm_off_is_made_where_the_robot_stands(catalogue, kind):
    """An executor that stops a few centimetres from a route's lattice point (PyBullet's
    stops within 5 cm) is not sent a drive of those centimetres before a turn, nor refused
    the change of shape planned at that point: the move is made in place, checked there."""
    from planner.observation import Observation
    from planner.oracle import _Move
    from planner.state_scan_route import IN_PLACE_M

    planner = make_planner("shape-shifting", catalogue, seed=0)
    planner.reset((0.0, 0.0, 0.0), (6.0, 0.0))
    pts = np.vstack([wall(-3.0, -3.0, 9.0, -3.0), wall(-3.0, 3.0, 9.0, 3.0)])
    off = (0.03, 0.02)
    assert math.hypot(*off) < IN_PLACE_M
    narrow = catalogue.narrow
    move = _Move(off, 0.0, narrow) if kind == "change" else _Move(off, 0.6, "T")
    planner._route = [move]
    planner._best_block = 0.0  # the route is not left for Reaching The Goal at once
    decision = planner.decide(Observation((0.0, 0.0, 0.0), "T", pts, (6.0, 0.0)))
    assert math.dist(decision.target_xy, (0.0, 0.0)) < 1e-9
    if kind == "change":
        assert decision.configuration == narrow
    else:
        assert decision.configuration == "T" and decision.heading_rad == pytest.approx(0.6)


def test_a_start_too_tight_to_turn_leaves_by_the_tight_start_manoeuvres():
    """Recorded in generated building 1012: the T stands 0.11 m from rubble, so no turn at
    the start keeps the margin plus half a turn sample, and the straight drives that do lead
    nowhere; the route through the scan was "none" and the run ended `unreachable`. With
    the oracle's ``tight_start`` (start manoeuvres at a quarter of the margin when no path
    leaves with it) the scan holds the route it has."""
    cat = FootprintCatalogue([Footprint("T", "00", 0.67, 1.08),
                              Footprint("d", "01", 2.56, 0.32)], travelling="T")
    pts = np.loadtxt(Path(__file__).parent / "data" / "scan-building-1012-tight-start.csv",
                     delimiter=",")
    pose, goal = (7.92436, 5.03579, -1.58542), (16.784, 2.083)
    path = plan_scan_route(pts, pose, "T", goal, cat, ["T", "d"], 0.1, 0.2)
    assert path is not None and path.length_m < 15.0
    assert footprint_clearance(pts, np.array(pose[:2]), pose[2], cat["T"])[0] > 0.1
    grid, origin = scan_grid(pts, pose[:2], goal)
    strict = Oracle(grid, origin, 0.05, cat, 0.1, configurations=["T", "d"], headings=32,
                    goal_tolerance_m=0.2, goal_directed=True)
    assert strict.plan(pose, goal, "T") is None  # the margin at the start: no way out
