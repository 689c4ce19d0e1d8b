"""Each equation of the paper on hand-made cases."""

import math

import numpy as np
import pytest

from planner.boundary_following import (
    DeadlockDetector,
    select_following,
    tracking_distance,
)
from planner.footprint import Footprint
from planner.geometry import (
    footprint_clearance,
    rectangle_ray_distance,
    rectangle_signed_distance,
    side_clearances,
)
from planner.memory import MemoryEntry, MemoryTable
from planner.narrow_space import both_sides_blocked, shape_fits
from planner.params import PlannerParams
from planner.reaching_goal import (
    candidate_headings,
    generate_candidates,
    goal_cost,
    motion_admissible,
    perturb,
    step_length,
)

SQUARE = Footprint("sq", "0", 1.0, 1.0)


def test_rectangle_distances_hand_made():
    pts = np.array([[1.5, 0.0], [0.0, 0.8], [1.5, 1.5], [0.2, 0.1]])
    d = rectangle_signed_distance(pts, np.zeros((1, 2)), np.zeros(1), SQUARE)[0]
    assert d[:3] == pytest.approx([1.0, 0.3, math.hypot(1.0, 1.0)])
    assert d[3] < 0  # inside
    # the paper's d_Xk(j): from where segment x p_j leaves R_X to p_j (eq. 4)
    ray = rectangle_ray_distance(pts[:3], np.zeros((1, 2)), np.zeros(1), SQUARE)[0]
    assert ray == pytest.approx([1.0, 0.3, math.hypot(1.0, 1.0)])
    # for an elongated shape the ray distance overestimates the clearance at the side
    rod = Footprint("d", "01", 2.56, 0.32)
    p = np.array([[1.0, 0.2]])
    eu = rectangle_signed_distance(p, np.zeros((1, 2)), np.zeros(1), rod)[0, 0]
    rr = rectangle_ray_distance(p, np.zeros((1, 2)), np.zeros(1), rod)[0, 0]
    assert eu == pytest.approx(0.04) and rr > 4 * eu


def test_heading_rotates_rectangle():
    rod = Footprint("d", "01", 2.0, 0.2)
    p = np.array([[0.0, 0.8]])
    along_x = footprint_clearance(p, np.zeros(2), np.array([0.0]), rod)[0]
    along_y = footprint_clearance(p, np.zeros(2), np.array([math.pi / 2]), rod)[0]
    assert along_x == pytest.approx(0.7) and along_y < 0


def test_eq2_step_and_eq3_clip():
    p = PlannerParams(step_gain=0.5, step_disturbance=0.0)
    rng = np.random.default_rng(0)
    assert step_length(2.0, 10.0, p, rng) == pytest.approx(1.0)  # c1 * min|q - p_j|
    assert step_length(2.0, 0.3, p, rng) == pytest.approx(0.3)  # eq. (3)
    assert step_length(math.inf, 10.0, p, rng) == pytest.approx(p.max_step_m)
    p2 = PlannerParams(step_gain=0.5, step_disturbance=0.2)
    lam = [step_length(2.0, 10.0, p2, np.random.default_rng(s)) for s in range(50)]
    assert min(lam) >= 0.6 - 1e-9 and max(lam) <= 1.4 + 1e-9  # c2 disturbance


def test_eq2_headings_start_forward():
    p = PlannerParams(candidate_count=8, heading_disturbance_divisor=1e6)
    th = candidate_headings(0.3, p, np.random.default_rng(0))
    assert th[0] == pytest.approx(0.3, abs=1e-5)
    assert np.diff(th) == pytest.approx(np.full(7, 2 * math.pi / 8), abs=1e-5)


def test_eq4_candidate_abolished_at_ds():
    p = PlannerParams(safe_distance_m=0.25, tracking_distance_m=0.5, sweep_tolerance_m=0.01)
    pts = np.array([[2.0, 0.0]])
    ends = np.array([[1.25, 0.0], [1.125, 0.0], [1.375, 0.0]])  # clearance 0.25, 0.375, 0.125
    d, ok = motion_admissible(pts, np.zeros(2), 0.0, ends, np.zeros(3), np.zeros(3), SQUARE, p)
    assert d == pytest.approx([0.25, 0.375, 0.125])
    assert ok.tolist() == [False, True, False]  # d_Xk(1) <= d_s is abolished


def test_eq5_cost_ranking():
    p = PlannerParams(distance_factor_m=1.0)
    target = np.array([10.0, 0.0])
    pos = np.array([[1.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    cost = goal_cost(np.array([0.2, 2.0, 2.0]), pos, target, p)
    assert cost[0] == pytest.approx(1 / 1.04 + 9.0)  # K / (1 + D^2) + d_goal
    assert np.argsort(cost).tolist() == [1, 0, 2]


def test_eq7_perturbation_never_breaks_ds():
    p = PlannerParams(perturbation_m=0.5, safe_distance_m=0.1)
    pts = np.array([[1.0 + 0.5 + 0.105, y] for y in np.linspace(-2, 2, 81)])  # wall
    for seed in range(30):
        q, h, d = perturb(pts, np.zeros(2), 0.0, np.array([1.0, 0.0]), SQUARE, p,
                          np.random.default_rng(seed))
        assert d > p.safe_distance_m
        assert footprint_clearance(pts, q, np.array([h]), SQUARE)[0] > p.safe_distance_m


def _gap_points(width, x=1.5, thickness=0.3, span=3.0, step=0.02):
    ys = np.arange(-span, span, step)
    ys = ys[np.abs(ys) >= width / 2]
    xs = np.arange(x, x + thickness + 1e-9, step)
    return np.array([[a, b] for a in (x, x + thickness) for b in ys]
                    + [[a, s * width / 2] for a in xs for s in (-1, 1)])


@pytest.mark.parametrize("gap, expected", [(0.8, True), (0.5, False)])
def test_narrow_space_constraint(catalogue, gap, expected):
    p = PlannerParams()
    pts = _gap_points(gap)
    cand = np.array([[1.4, 0.0]])
    # the travelling shape is blocked on both sides there (line 1)
    left, right = side_clearances(pts, cand, np.zeros(1), catalogue["T"])
    assert both_sides_blocked(left, right, p)[0]
    ok, d_k = shape_fits(pts, np.array([1.0, 0.0]), 0.0, cand, np.zeros(1), np.zeros(1),
                         catalogue["d"], p, reconfigure_from=catalogue["T"])
    assert ok[0] == expected  # line 2: d fits a 0.8 m gap, not a 0.5 m one
    if expected:
        assert d_k[0] == pytest.approx((0.8 - 0.32) / 2, abs=0.01)


def test_narrow_space_region_ad_must_be_free(catalogue):
    p = PlannerParams()
    pts = np.vstack([_gap_points(0.8), [[2.6, 0.0]]])  # an obstacle right behind the gap
    ok, _ = shape_fits(pts, np.array([1.0, 0.0]), 0.0, np.array([[1.4, 0.0]]), np.zeros(1),
                       np.zeros(1), catalogue["d"], p, reconfigure_from=catalogue["T"])
    assert not ok[0]


def test_deadlock_detected_at_phi():
    p = PlannerParams(deadlock_angle_deg=100, deadlock_reversals=1)
    det = DeadlockDetector(p)
    assert not det.push(math.radians(99.9))
    assert det.push(math.radians(100.0))
    det2 = DeadlockDetector(PlannerParams(deadlock_reversals=2, deadlock_window=3))
    assert not det2.push(math.radians(150))
    assert det2.push(math.radians(-150))


def test_tracking_distance_and_choice():
    p = PlannerParams(tracking_distance_m=0.4, tracking_tolerance_m=0.1)
    assert tracking_distance(0.45, p) == pytest.approx(0.45)  # kept inside D_fo +- xi
    assert tracking_distance(0.7, p) == pytest.approx(0.4)  # reset to D_fo
    d_ro = np.array([0.40, 0.41, 0.2, 0.4])
    turns = np.radians([60.0, 10.0, 0.0, 150.0])
    ok = np.ones(4, dtype=bool)
    # 0 and 1 tie within 0.02 m: the smaller turn wins; 3 is beyond phi
    assert select_following(d_ro, turns, ok, 0.4, math.radians(100), 0.02) == 1
    assert select_following(d_ro, turns, ok, 0.4, math.radians(100), 0.0) == 0


def test_exit_at_dblock(catalogue):
    from planner.observation import Observation, PlannerState
    from planner.record import FollowEpisode
    from planner.shape_shifting import ShapeShiftingPlanner

    pl = ShapeShiftingPlanner(catalogue, {"visible_leave": False}, seed=0)  # the paper's
    pl.reset((0, 0, 0), (10, 0), "T")
    pl.mode = PlannerState.BOUNDARY_FOLLOWING
    pl.state = PlannerState.BOUNDARY_FOLLOWING
    pl.d_block = 8.0
    pl.follow_side = "right"
    # D_block 8 m, leave below D_block - exit_margin_m
    pl.episode = FollowEpisode((0.0, 0.0), 8.0, 8.0 - pl.params.exit_margin_m, "right", 0, 0.0)
    pl.decide(Observation((1.9, 3.0, 0.0), "T", np.zeros((0, 2)), (10, 0)))  # D_rG = 8.6
    assert pl.mode == PlannerState.BOUNDARY_FOLLOWING
    pl.decide(Observation((2.2, 0.5, 0.0), "T", np.zeros((0, 2)), (10, 0)))  # D_rG = 7.82
    assert pl.mode == PlannerState.BOUNDARY_FOLLOWING  # below D_block, not by the margin
    dec = pl.decide(Observation((3.0, 0.5, 0.0), "T", np.zeros((0, 2)), (10, 0)))  # 7.02
    assert pl.mode == PlannerState.REACHING_GOAL
    assert dec.reason == "D_rG<D_block"


def test_visible_leave_drives_to_a_point_below_dblock(catalogue):
    from planner.observation import Observation, PlannerState
    from planner.record import FollowEpisode
    from planner.shape_shifting import ShapeShiftingPlanner

    def following(params):
        pl = ShapeShiftingPlanner(catalogue, params, seed=0)
        pl.reset((0, 0, 0), (10, 0), "T")
        pl.mode = pl.state = PlannerState.BOUNDARY_FOLLOWING
        pl.d_block, pl.follow_side = 8.0, "right"
        pl.episode = FollowEpisode((0.0, 0.0), 8.0, 8.0 - pl.params.exit_margin_m, "right", 0,
                                   0.0)
        return pl

    # a wall across the way at x = 3.5 from y = 0.5 to 6: the robot at (1.9, 3.0), D_rG 8.6,
    # sees free space below D_block - margin (7.7 m) round the wall's lower end
    wall = np.stack([np.full(120, 3.5), np.linspace(0.5, 6.0, 120)], axis=1)
    obs = Observation((1.9, 3.0, 0.0), "T", wall, (10, 0))
    pl = following({})
    dec = pl.decide(obs)
    assert "visible_leave" in dec.reason
    # a drive longer than max_step_m is made in stops at most that far apart, each keeping
    # d_s, and each checked against the scan of its own decision
    stops = [np.array(dec.target_xy)] + [np.array(m.target) for m in (pl._route or [])]
    end = stops[-1]
    assert len(stops) > 1
    assert np.hypot(*(end - (10, 0))) < 7.7
    assert math.dist(end, (1.9, 3.0)) <= 4.0 + 1e-9
    hops = np.hypot(*np.diff(np.vstack([(1.9, 3.0)] + stops), axis=0).T)
    assert hops.max() <= pl.params.max_step_m + 1e-9
    assert dec.clearance_m > 0.1
    nxt = pl.decide(Observation((*dec.target_xy, dec.heading_rad), "T", wall, (10, 0)))
    assert math.dist(nxt.target_xy, stops[1]) < 0.1  # on along the same drive
    for _ in stops[2:]:
        nxt = pl.decide(Observation((*nxt.target_xy, nxt.heading_rad), "T", wall, (10, 0)))
    assert math.dist(nxt.target_xy, end) < 0.1
    pl.decide(Observation((*nxt.target_xy, nxt.heading_rad), "T", wall, (10, 0)))
    assert pl._route is None  # the leave is over; Reaching The Goal goes on, no new state
    assert [t.reason for t in pl.transitions] == ["visible_leave"]
    pl = following({"visible_leave": False})
    pl.decide(obs)
    assert pl.mode == PlannerState.BOUNDARY_FOLLOWING
    # the wall reaches across everything within 4 m: nothing below the threshold is free
    wall = np.stack([np.full(400, 3.5), np.linspace(-12.0, 12.0, 400)], axis=1)
    dec = following({}).decide(Observation((1.9, 3.0, 0.0), "T", wall, (10, 0)))
    assert dec.reason is None or "visible_leave" not in dec.reason


def test_memory_rule1_and_rule2():
    table = MemoryTable()
    e = table.store(MemoryEntry((0.0, 0.0), "01", "d", "T"))
    assert table.return_target((4.0, 0.0), 5.0) is e  # within l
    assert table.return_target((6.0, 0.0), 5.0) is None  # beyond l
    assert not table.banned((0.5, 0.0), 2.0)
    e.eta = 1  # reached: rule 2 forbids reconfiguring there again
    assert table.return_target((4.0, 0.0), 5.0) is None
    assert table.banned((0.5, 0.0), 2.0) and not table.banned((3.0, 0.0), 2.0)
    table.store(MemoryEntry((10.0, 0.0), "01", "d", "T"))  # a new entry lifts the ban
    assert not table.banned((0.5, 0.0), 2.0)
    assert table.as_rows()[0]["C_mi"] == "01" and table.as_rows()[0]["eta_mi"] == 1


def test_candidates_eq1_polar_form():
    p = PlannerParams(candidate_count=16, step_disturbance=0.0)
    pts = np.array([[3.0, 0.0]])
    cand = generate_candidates(pts, np.zeros(2), 0.0, np.array([10.0, 0.0]), p,
                               np.random.default_rng(0))
    assert cand.positions.shape == (16, 2)
    assert np.hypot(*cand.positions.T) == pytest.approx(np.full(16, 1.5))
