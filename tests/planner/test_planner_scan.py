"""Scan completion (the surfaces between beams) and the followed boundary."""

import math

import numpy as np

from planner.boundary_following import connected_boundary, tracked_boundary
from planner.scan import beam_spacing, complete_scan


def _wall_scan(x=3.0, deg=range(0, 40)):
    a = np.radians(np.asarray(list(deg), dtype=float))
    return np.stack([np.full(len(a), x), x * np.tan(a)], axis=1)


def test_same_surface_filled_and_edges_extended_to_next_beam():
    pts = _wall_scan()
    out = complete_scan(pts, (0.0, 0.0))
    assert np.allclose(out[:len(pts)], pts)  # originals first
    assert np.allclose(out[:, 0], 3.0)  # everything stays on the wall
    gaps = np.diff(np.sort(out[:, 1]))
    assert gaps.max() <= 0.04 + 1e-9
    # the wall end lies between the last beam (39 deg) and the next (40 deg): covered
    assert out[:, 1].max() >= 3.0 * math.tan(math.radians(40.0)) - 1e-6
    assert out[:, 1].min() <= 3.0 * math.tan(math.radians(-1.0)) + 1e-6


def test_real_gap_not_closed():
    # two walls 0.6 m apart along the same line: the gap stays open (link 0.3 m)
    left = np.stack([np.linspace(-3, -0.3, 100), np.full(100, 2.0)], axis=1)
    right = np.stack([np.linspace(0.3, 3, 100), np.full(100, 2.0)], axis=1)
    out = complete_scan(np.vstack([left, right]), (0.0, 0.0), spacing_rad=math.radians(1.0))
    inside = (np.abs(out[:, 0]) < 0.3 - 2.0 * math.radians(1.0) * 3.0 - 1e-9)
    assert not inside.any()


def test_beam_spacing_estimate():
    b = np.radians(np.arange(0.0, 90.0, 1.0))
    assert math.isclose(beam_spacing(b[::1]), math.radians(1.0), rel_tol=1e-6)


def test_connected_boundary_and_tracking():
    wall = np.stack([np.full(50, 1.0), np.linspace(-2, 2, 50)], axis=1)
    rock = np.array([[-0.5, 0.0], [-0.55, 0.05]])
    pts = np.vstack([wall, rock])
    seeds = np.zeros(len(pts), dtype=bool)
    seeds[0] = True
    comp = connected_boundary(pts, seeds, 0.5)
    assert comp[:50].all() and not comp[50:].any()
    tracked = tracked_boundary(pts, wall[20:30], np.zeros(2), 0.5, 0.3, 5.0)
    assert len(tracked) == 50  # the wall, not the nearer rock


def test_convex_corner_between_beams_recovered():
    # a block with a right-angled corner at (2, 0) pointing at the scanner at the origin;
    # beams 1 deg apart, none through the corner
    pts = []
    for deg in np.arange(-10.0, 10.0, 1.0) + 0.5:  # no beam hits the corner itself
        a = math.radians(deg)
        d = np.array([math.cos(a), math.sin(a)])
        # faces: y = 2 - x (below, for a < 0) and y = x - 2 (above, for a > 0)
        t = 2.0 / (d[0] + d[1]) if deg < 0 else 2.0 / (d[0] - d[1])
        pts.append(t * d)
    pts = np.array(pts)
    out = complete_scan(pts, (0.0, 0.0), spacing_rad=math.radians(1.0))
    assert np.min(np.hypot(out[:, 0] - 2.0, out[:, 1])) < 1e-6  # the corner itself
    assert np.min(out[:, 0]) >= 2.0 - 1e-9  # nothing in front of the corner
