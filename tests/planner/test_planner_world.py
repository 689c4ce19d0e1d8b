"""The planar world: ray casting, observation, collisions, grids, bad input."""

import math

import numpy as np
import pytest

from planner.footprint import Footprint
from planner.observation import Decision, PlannerState
from planner.planar_world import PlanarWorld, ScannerLayout
from planner.scenarios import box


def test_ray_casting_hits_a_wall():
    w = PlanarWorld([box(2.0, -1.0, 3.0, 1.0)], (-5, -5, 5, 5))
    d = w.cast_rays((0.0, 0.0), np.array([0.0, math.atan2(0.5, 2.0), math.pi]), 8.0)
    assert d[0] == pytest.approx(2.0)
    assert d[1] == pytest.approx(math.hypot(2.0, 0.5))
    assert d[2] == pytest.approx(5.0)  # the walled bounds


def test_scan_layout_and_noise():
    w = PlanarWorld([box(2.0, -1.0, 3.0, 1.0)], (-20, -20, 20, 20))
    pts = w.scan((0.0, 0.0, 0.0), ScannerLayout(beams=360, max_range_m=8.0))
    assert pts.shape[1] == 2 and 0 < len(pts) < 360  # far walls out of range
    assert np.hypot(*pts.T).min() == pytest.approx(2.0)
    lay = ScannerLayout(noise_sigma_m=0.01)
    with pytest.raises(ValueError, match="Generator"):
        w.scan((0, 0, 0), lay)
    a = w.scan((0, 0, 0), lay, np.random.default_rng(1))
    b = w.scan((0, 0, 0), lay, np.random.default_rng(1))
    assert np.array_equal(a, b)


def test_observation_matches_interface(catalogue):
    w = PlanarWorld([box(2.0, -1.0, 3.0, 1.0)], (-5, -5, 5, 5))
    obs = w.observe((0.0, 0.0, 0.0), "T", (4.0, 0.0), 1.5)
    assert obs.obstacle_points.shape == (360, 2)
    assert obs.configuration == "T" and obs.time_s == 1.5


def test_step_reports_collision_instead_of_passing(catalogue):
    w = PlanarWorld([box(2.0, -1.0, 2.3, 1.0)], (-5, -5, 5, 5))
    dec = Decision((4.0, 0.0), "T", PlannerState.REACHING_GOAL, heading_rad=0.0)
    res = w.step((0.0, 0.0, 0.0), "T", dec, catalogue)
    assert res.collided
    assert res.pose[0] < 2.0 - 0.335 + 1e-6  # stopped in front of the wall
    free = Decision((1.0, 0.0), "T", PlannerState.REACHING_GOAL, heading_rad=0.0)
    assert not w.step((0.0, 0.0, 0.0), "T", free, catalogue).collided


def test_turn_collision_for_long_shape(catalogue):
    # d (2.56 m long) in a 0.8 m corridor cannot turn across it
    w = PlanarWorld([box(-3, 0.4, 3, 1.0), box(-3, -1.0, 3, -0.4)], (-5, -5, 5, 5))
    dec = Decision((0.0, 0.0), "d", PlannerState.NARROW_SPACE, heading_rad=math.pi / 2)
    dec.target_xy = (0.0, 0.01)
    assert w.step((0.0, 0.0, 0.0), "d", dec, catalogue).collided


def test_from_grid_and_to_grid():
    grid = np.zeros((20, 20), dtype=bool)
    grid[:, 10] = True
    w = PlanarWorld.from_grid(grid, (0.0, 0.0), 0.1)
    d = w.cast_rays((0.5, 1.0), np.array([0.0]), 8.0)
    assert d[0] == pytest.approx(0.5)
    assert w.inside_obstacle(np.array([[1.05, 1.0], [0.5, 1.0]])).tolist() == [True, False]
    occ, origin, res = w.to_grid(0.1)
    assert occ.shape == (20, 20) and occ[5, 10]
    with pytest.raises(ValueError, match="2-D"):
        PlanarWorld.from_grid(np.zeros(5, dtype=bool), (0, 0), 0.1)


def test_clearance_helper():
    w = PlanarWorld([box(2.0, -1.0, 3.0, 1.0)], (-5, -5, 5, 5))
    sq = Footprint("sq", "0", 1.0, 1.0)
    assert w.clearance((1.0, 0.0), sq, 0.0) == pytest.approx(0.5, abs=0.01)
    assert w.clearance((2.5, 0.0), sq, 0.0) < 0


def test_bad_polygon_and_bounds():
    with pytest.raises(ValueError, match="polygon 0"):
        PlanarWorld([np.zeros((2, 2))], (0, 0, 1, 1))
    with pytest.raises(ValueError, match="bounds"):
        PlanarWorld([], (0, 0, 0, 1))
