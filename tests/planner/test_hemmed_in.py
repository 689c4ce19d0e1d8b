"""A robot hemmed in by its scan: the retrace along its own record, and the deadlock when
the ways out only shuttle between the same poses."""

import math

import numpy as np

from planner.observation import Observation
from planner.shape_shifting import ShapeShiftingPlanner


def box(xy, heading, hx, hy, spacing_m=0.02) -> np.ndarray:
    """Points every ``spacing_m`` on the rectangle of half sizes (hx, hy) at (xy, heading)."""
    xs = np.arange(-hx, hx + 1e-9, spacing_m)
    ys = np.arange(-hy, hy + 1e-9, spacing_m)
    local = np.vstack([np.stack([xs, np.full_like(xs, hy)], 1),
                       np.stack([xs, np.full_like(xs, -hy)], 1),
                       np.stack([np.full_like(ys, hx), ys], 1),
                       np.stack([np.full_like(ys, -hx), ys], 1)])
    c, s = math.cos(heading), math.sin(heading)
    return local @ np.array([[c, s], [-s, c]]) + np.asarray(xy, dtype=float)


def ring(xy, heading, fp, offset_m=0.05) -> np.ndarray:
    """Points on the rectangle ``offset_m`` outside the footprint at (xy, heading)."""
    return box(xy, heading, fp.length_m / 2 + offset_m, fp.width_m / 2 + offset_m)


def test_hemmed_in_robot_retraces_its_last_drive(catalogue):
    pl = ShapeShiftingPlanner(catalogue, {}, seed=0)
    pl.reset((0.0, 0.0, 0.0), (10.0, 0.0), "T")
    first = pl.decide(Observation((0.0, 0.0, 0.0), "T", np.zeros((0, 2)), (10.0, 0.0)))
    b, hb = first.target_xy, first.heading_rad
    assert math.dist(b, (0.0, 0.0)) > 0.5
    # closed in at b, closer than d_s all round: no candidate, no step back, no route
    pts = ring(b, hb, catalogue["T"])
    dec = pl.decide(Observation((*b, hb), "T", pts, (10.0, 0.0)))
    assert "retrace" in dec.reason
    assert math.dist(dec.target_xy, (0.0, 0.0)) < 1e-9  # back where it came from ...
    assert dec.heading_rad == hb  # ... straight back along the drive, body heading kept
    assert dec.configuration == "T"
    # hemmed in there too, with nothing further back on the record: it stays
    again = pl.decide(Observation((0.0, 0.0, hb), "T", ring((0.0, 0.0), hb, catalogue["T"]),
                                  (10.0, 0.0)))
    assert again.target_xy == (0.0, 0.0)
    assert "no_admissible_candidate" in again.reason


def test_retrace_does_not_cross_a_change_of_shape(catalogue):
    pl = ShapeShiftingPlanner(catalogue, {}, seed=0)
    pl.reset((0.0, 0.0, 0.0), (10.0, 0.0), "T")
    pl.path.append((-1.0, 0.0), 0.0, "d")  # recorded in another shape before
    pl.path.append((0.0, 0.0), 0.0, "d")
    pts = ring((0.0, 0.0), 0.0, catalogue["T"])
    dec = pl.decide(Observation((0.0, 0.0, 0.0), "T", pts, (10.0, 0.0)))
    assert "retrace" not in (dec.reason or "")
    assert dec.target_xy == (0.0, 0.0)


def test_hemmed_in_shuttle_is_a_deadlock(catalogue):
    """Stepping back and forth in a closed box with nothing admissible is a deadlock:
    Boundary Following starts, then its dithering test ends the run "unreachable", in
    bounded decisions (it stepped back and forth until the budget ended)."""
    pl = ShapeShiftingPlanner(catalogue, {}, seed=0)
    pl.reset((0.0, 0.0, 0.0), (10.0, 0.0), "T")
    fp = catalogue["T"]
    # a closed box 1.7 m long, 0.12 m beside the robot: room for quarter-metre steps only
    pts = box((0.0, 0.0), 0.0, 0.85, fp.width_m / 2 + 0.12)
    pose = (0.0, 0.0, 0.0)
    states, reasons = [], []
    for _ in range(400):
        dec = pl.decide(Observation(pose, "T", pts, (10.0, 0.0)))
        states.append(pl.mode.value)
        reasons.append(dec.reason or "")
        if dec.unreachable:
            break
        pose = (*dec.target_xy, dec.heading_rad)
    assert "back_off" in reasons[0]
    assert any("DL" in r.split(";") for r in reasons)
    assert "boundary_following" in states
    assert dec.unreachable, reasons[-5:]
    assert len(reasons) <= 3 * pl.params.stall_decisions
