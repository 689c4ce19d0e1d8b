"""The batched checks give what the per-pose definitions give, on random cases."""

import math

import numpy as np
import pytest

from planner.footprint import Footprint
from planner.geometry import (
    Placement,
    PointView,
    box_excess,
    excess,
    footprint_clearance,
    min_box_distance,
    placed,
    rectangle_signed_distance,
    side_clearances,
    turn_is_clear,
)
from planner.params import PlannerParams
from planner.reaching_goal import generate_candidates, motion_admissible
from planner.scan import complete_scan
from planner.scenarios import EXAMPLE_FOOTPRINTS

SHAPES = EXAMPLE_FOOTPRINTS + (Footprint("off", "1111", 1.2, 0.5, (0.5, 0.3)),)


def _case(seed, n=120, k=12):
    rng = np.random.default_rng(seed)
    pts = rng.normal(size=(n, 2)) * rng.uniform(0.5, 3.0)
    pos = rng.normal(size=(k, 2)) * 0.5
    heads = rng.uniform(-math.pi, math.pi, k)
    return rng, pts, pos, heads


@pytest.mark.parametrize("seed", range(6))
def test_min_box_distance_is_the_table_minimum(seed):
    _, pts, pos, heads = _case(seed)
    for fp in SHAPES:
        table = rectangle_signed_distance(pts, pos, heads, fp)
        assert np.array_equal(footprint_clearance(pts, pos, heads, fp), table.min(axis=1))
        back = np.linspace(-1.0, 1.0, len(pos))
        table = rectangle_signed_distance(pts, pos, heads, fp, back)
        local = placed(PointView(pts, (0.0, 0.0)).z, pos, heads)
        # the points' order does not matter, nor are other rows or points involved
        assert np.array_equal(min_box_distance(*box_excess(local, fp, back)),
                              table.min(axis=1))
        # points inside the rectangle: the largest (negative) excess
        inside = pos[:1] + 0.01
        assert footprint_clearance(np.vstack([pts, inside]), pos[:1], heads[:1], fp)[0] < 0


@pytest.mark.parametrize("seed", range(4))
def test_rows_do_not_depend_on_the_batch(seed):
    _, pts, pos, heads = _case(seed)
    fp = SHAPES[seed]
    view = PointView(pts, pos[0])
    frames = Placement(view, pos, heads)
    full = min_box_distance(*box_excess(frames.local(len(view)), fp))
    for i in range(len(pos)):
        one = placed(view.z, pos[i:i + 1], heads[i:i + 1])
        assert min_box_distance(*box_excess(one, fp))[0] == full[i]
    rows = np.array([3, 0, 7])
    sub = frames.subset(rows)
    assert np.array_equal(min_box_distance(*box_excess(sub.local(50), fp)),
                          min_box_distance(*box_excess(placed(view.z[:50], pos[rows],
                                                              heads[rows]), fp)))
    # several shapes at once (shapes x poses x points) give each shape's own table
    fps = SHAPES[:4]
    cx = np.array([f.offset_m[0] for f in fps])[:, None, None]
    cy = np.array([f.offset_m[1] for f in fps])[:, None, None]
    hx = np.array([f.half_extent_m[0] for f in fps])[:, None, None]
    hy = np.array([f.half_extent_m[1] for f in fps])[:, None, None]
    many = min_box_distance(*excess(frames.local(len(view))[None], cx, cy, hx, hy))
    for s, f in enumerate(fps):
        assert np.array_equal(many[s], footprint_clearance(pts, pos, heads, f))


@pytest.mark.parametrize("seed", range(4))
def test_masked_sides_match_the_definition(seed):
    _, pts, pos, heads = _case(seed)
    for fp in SHAPES[:5]:
        left, right = side_clearances(pts, pos, heads, fp)
        table = rectangle_signed_distance(pts, pos, heads, fp)
        c, s = np.cos(heads)[:, None], np.sin(heads)[:, None]
        yl = -s * (pts[None, :, 0] - pos[:, :1]) + c * (pts[None, :, 1] - pos[:, 1:])
        lside = yl > fp.offset_m[1]
        # the side split may differ from this independent frame at the last bit only on
        # the centre line; the values agree to rounding
        assert left == pytest.approx(np.where(lside, table, np.inf).min(axis=1), abs=1e-12)
        assert right == pytest.approx(np.where(lside, np.inf, table).min(axis=1), abs=1e-12)


def _turn_reference(pts, position, heading, turn, fp, tol, clear):
    """Every sampled heading of one turn, checked on its own."""
    radius = fp.bounding_radius_m
    step = max(2.0 * tol / radius, 1e-3)
    n = min(math.ceil(abs(turn) / step), math.ceil(math.pi / step))
    limit = tol if abs(turn) <= math.radians(5.0) else tol + clear
    k = np.arange(n + 1) * (1.0 if turn >= 0 else -1.0)
    d = footprint_clearance(pts, np.repeat(position[None, :], len(k), 0),
                            heading + k * step, fp)
    return bool((d > limit).all())


@pytest.mark.parametrize("seed", range(5))
def test_turn_check_with_the_shared_clearances(seed):
    rng = np.random.default_rng(seed)
    pts = rng.normal(size=(80, 2)) * 1.2
    position = np.array([0.1, -0.2])
    fp = SHAPES[seed]
    view = PointView(pts, position)
    turns = rng.uniform(-math.pi, math.pi, 10)
    turns[0], turns[1] = 0.03, -0.05  # small turns
    batch = turn_is_clear(view, position, 0.4, turns, fp, 0.02, 0.06)
    single = [turn_is_clear(view, position, 0.4, turns[i:i + 1], fp, 0.02, 0.06)[0]
              for i in range(len(turns))]  # from the kept clearances
    fresh = [_turn_reference(pts, position, 0.4, t, fp, 0.02, 0.06) for t in turns]
    assert list(batch) == single == fresh


@pytest.mark.parametrize("seed", range(5))
def test_motion_check_with_shared_frames_matches_a_fresh_one(seed):
    rng = np.random.default_rng(seed)
    pts = rng.normal(size=(200, 2)) * 1.5 + np.array([1.0, 0.0])
    q = np.array([0.0, 0.0])
    p = PlannerParams()
    pts = pts[np.hypot(*pts.T) > 0.8]
    cand = generate_candidates(pts, q, 0.2, np.array([5.0, 0.0]), p, rng)
    fp = SHAPES[0]
    view = PointView(complete_scan(pts, q), q)
    frames = Placement(view, cand.positions, cand.body_headings)
    shared = motion_admissible(view, q, 0.2, cand.positions, cand.body_headings, cand.turns,
                               fp, p, frames=frames)
    plain = motion_admissible(view.points[::-1].copy(), q, 0.2, cand.positions,
                              cand.body_headings, cand.turns, fp, p)
    assert np.array_equal(shared[0], plain[0]) and np.array_equal(shared[1], plain[1])
    # one pose at a time
    for i in range(len(cand.positions)):
        d, ok = motion_admissible(view.points, q, 0.2, cand.positions[i],
                                  cand.body_headings[i:i + 1], cand.turns[i:i + 1], fp, p)
        assert d[0] == shared[0][i] and ok[0] == shared[1][i]
