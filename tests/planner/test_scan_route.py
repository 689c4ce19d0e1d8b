"""The route through the current scan (planner/scan_route.py, planner/state_scan_route.py):
the grid made of one scan, routes through openings the shape fits, none out of a closed
room, and the paper's method using it where both sides of a boundary closed."""

import math

import numpy as np
import pytest

from planner import make_planner
from planner.geometry import footprint_clearance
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


@pytest.mark.slow
def test_closed_room_still_ends_unreachable_with_the_route(catalogue):
    world = PlanarWorld([box(-3.2, -2.2, 3.2, -2.0), box(-3.2, 2.0, 3.2, 2.2),
                         box(-3.2, -2.2, -3.0, 2.2), box(3.0, -2.2, 3.2, 2.2)], (-6, -6, 8, 6))
    rec = run_episode(world, make_planner("shape-shifting", catalogue, seed=1),
                      (0.0, 0.0, 0.0), (6.0, 0.0), max_decisions=1500,
                      layout=ScannerLayout())
    assert rec.status == "unreachable"
    assert "the scan holds no route" in rec.unreachable_reason
