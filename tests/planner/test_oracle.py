"""The lattice oracle: its plans obey the motion model and execute in the planar world."""

import math

import numpy as np
import pytest

from planner import make_planner
from planner.footprint import Footprint, FootprintCatalogue
from planner.lattice import footprint_corners, grown_hull, heading_steps, polygon_runs
from planner.oracle import Oracle, OraclePath, plan_moves
from planner.planar_world import PlanarWorld, run_episode
from planner.scenarios import box, fig9_narrow_gap, wall_with_gap


def two_shapes() -> FootprintCatalogue:
    """A travelling shape T and a long narrow d (the simulation's sizes, rounded)."""
    return FootprintCatalogue([Footprint("T", "00", 0.67, 1.08),
                               Footprint("d", "01", 2.56, 0.32)], travelling="T")


def run_oracle(world, cat, start, goal, cfg="T", **kw):
    planner = make_planner("oracle", cat, world=world, **kw)
    return planner, run_episode(world, planner, start, goal, cfg, max_decisions=400)


def test_heading_steps_are_lattice_vectors_counter_clockwise():
    for n in (8, 16, 32):
        steps = heading_steps(n)
        ang = np.unwrap(np.arctan2(steps[:, 1], steps[:, 0]))
        assert len(steps) == n and np.all(np.diff(ang) > 0) and ang[-1] - ang[0] < 2 * math.pi
    with pytest.raises(ValueError, match="headings must be one of"):
        heading_steps(12)


def test_kernel_holds_the_cells_within_the_margin():
    rng = np.random.default_rng(0)
    fp = Footprint("C", "1", 1.6, 0.7, (0.2, 0.1))
    r, margin = 0.05, 0.07
    u = np.linspace(-r / 2, r / 2, 9)
    for _ in range(10):
        th, delta = rng.uniform(-math.pi, math.pi), rng.uniform(-r / 2, r / 2, 2)
        rows, b0, b1 = polygon_runs(grown_hull(footprint_corners(fp, th), margin, r / 2), r,
                                    delta)
        inside = {(int(a), int(b)) for a, lo, hi in zip(rows, b0, b1, strict=True)
                  for b in range(lo, hi + 1)}
        # brute force: cells (centres k r - delta) whose square, sampled, comes within the
        # margin of the rectangle
        for a in range(-25, 26):
            for b in range(-25, 26):
                px, py = np.meshgrid(b * r - delta[0] + u, a * r - delta[1] + u)
                lx = px * math.cos(th) + py * math.sin(th) - fp.offset_m[0]
                ly = -px * math.sin(th) + py * math.cos(th) - fp.offset_m[1]
                qx = np.maximum(np.abs(lx) - fp.length_m / 2, 0)
                qy = np.maximum(np.abs(ly) - fp.width_m / 2, 0)
                d = float(np.hypot(qx, qy).min())
                if d <= margin - 1e-6:
                    assert (a, b) in inside  # never missed (conservative)
                if (a, b) in inside:
                    assert d <= 1.03 * margin + 0.01  # and not much more


def test_turn_kernel_holds_every_sampled_footprint():
    fp = Footprint("d", "01", 2.56, 0.32)
    world = PlanarWorld([], (0.0, 0.0, 4.0, 4.0))
    lat = Oracle.from_world(world, two_shapes()).lattice
    union = lat.runs(lat.turn_corners(fp, 0.3, 0.25), 0.05)
    cells = {(a, b) for a, lo, hi in zip(*union, strict=True) for b in range(lo, hi + 1)}
    for c in lat.turn_corners(fp, 0.3, 0.25):
        one = lat.runs(c, 0.05)
        assert {(a, b) for a, lo, hi in zip(*one, strict=True)
                for b in range(lo, hi + 1)} <= cells
    # and it is not the convex hull: the middle of the long sides stays near the body
    rows = dict(zip(union[0].tolist(), zip(union[1].tolist(), union[2].tolist(),
                                           strict=True), strict=True))
    assert max(abs(a) for a in rows if rows[a][0] <= 0 <= rows[a][1]) * lat.r < 0.45


def test_open_field_path_is_near_the_straight_line():
    world = PlanarWorld([], (-1.0, -3.0, 11.0, 3.0))
    oracle = Oracle.from_world(world, two_shapes())
    # a goal off every lattice heading: the path zig-zags between neighbouring headings
    path = oracle.plan((0.5, 0.0, 0.0), (9.5, 1.7), "T")
    straight = math.dist((0.5, 0.0), (9.5, 1.7)) - oracle.goal_tolerance
    assert straight - 1e-6 <= path.length_m <= 1.01 * straight + 0.05
    assert path.reconfigurations == 0


def test_long_shape_cannot_turn_into_a_side_corridor():
    # an L-shaped corridor 0.8 m wide: d fits along each leg but cannot turn at the corner
    polys = [box(0.0, 0.8, 6.0, 5.0), box(6.8, 0.8, 8.0, 8.0), box(0.0, -1.0, 8.0, 0.0),
             box(0.0, 5.0, 6.0, 8.0)]
    world = PlanarWorld(polys, (0.0, -1.0, 8.0, 8.0))
    cat = two_shapes()
    oracle = Oracle.from_world(world, cat)
    assert oracle.plan((2.0, 0.4, 0.0), (6.4, 6.0), "d", ["d"]) is None
    # the 2-D inflation of the former oracle called it reachable: the corridor is wide enough
    assert 0.8 > cat["d"].width_m + 2 * 0.1


def test_reconfiguration_needs_room_for_the_sweep():
    # T in a corridor 1.6 m wide closed by a wall with a 0.85 m gap: d passes the gap, but
    # the change T -> d sweeps 2.56 x 1.08 m, so it is made where the corridor has room
    cat = two_shapes()
    polys = [box(0.0, 0.8, 12.0, 3.0), box(0.0, -3.0, 12.0, -0.8)]
    polys += wall_with_gap(6.0, 0.2, -0.8, 0.8, 0.0, 0.85)
    world = PlanarWorld(polys, (0.0, -3.0, 12.0, 3.0))
    oracle = Oracle.from_world(world, cat)
    path = oracle.plan((1.5, 0.0, 0.0), (10.5, 0.0), "T")
    assert path is not None and "d" in path.configurations
    env = cat.sweep("T", "d")
    k = path.configurations.index("d")
    pos, head = path.points[k], path.headings[k]
    assert world.clearance(pos, env, head) >= oracle.margin - 1e-9
    planner, rec = run_oracle(world, cat, (1.5, 0.0, 0.0), (10.5, 0.0))
    assert rec.status == "reached" and rec.reconfiguration_count >= 1


@pytest.mark.slow
def test_every_state_of_the_plan_keeps_the_margin_in_the_true_geometry():
    sc = fig9_narrow_gap()
    world = sc.world()
    cat = two_shapes()
    oracle = Oracle.from_world(world, cat)
    path = oracle.plan(sc.start_pose, sc.goal, "T")
    assert path is not None and "d" in path.configurations
    for p, h, c in zip(path.points[1:], path.headings[1:], path.configurations[1:],
                       strict=True):
        assert world.clearance(p, cat[c], h) >= oracle.margin - 1e-9


@pytest.mark.slow
def test_plan_executes_in_the_planar_world():
    sc = fig9_narrow_gap()
    world = sc.world()
    cat = two_shapes()
    planner, rec = run_oracle(world, cat, sc.start_pose, sc.goal)
    assert rec.status == "reached"
    assert rec.min_true_clearance_m > 0
    assert rec.path_length_m == pytest.approx(planner.path.length_m, abs=1e-3)  # rounded
    assert planner.replans == 0
    # far fewer decisions than lattice states: straight steps and turns are merged
    assert rec.decisions < len(planner.path.points) / 3


@pytest.mark.slow
def test_closed_room_is_unreachable():
    cat = two_shapes()
    polys = [box(5.0, -3.0, 5.3, 3.0), box(8.0, -3.0, 8.3, 3.0), box(5.0, 2.7, 8.3, 3.0),
             box(5.0, -3.0, 8.3, -2.7)]
    world = PlanarWorld(polys, (-1.0, -4.0, 10.0, 4.0))
    oracle = Oracle.from_world(world, cat)
    assert oracle.reachable((1.0, 0.0, 0.0), (6.6, 0.0)) == {"T": False, "d": False,
                                                              "any": False}
    _, rec = run_oracle(world, cat, (1.0, 0.0, 0.0), (6.6, 0.0))
    assert rec.status == "unreachable" and "oracle" in rec.unreachable_reason
    assert rec.decisions == 1


@pytest.mark.slow
def test_reachable_per_shape_and_for_the_shape_shifting_robot():
    sc = fig9_narrow_gap()
    oracle = Oracle.from_world(sc.world(), two_shapes())
    # both can go round the wall; only d passes the gap; the gap makes the way shorter
    assert oracle.reachable(sc.start_pose, sc.goal) == {"T": True, "d": True, "any": True}
    with_d = oracle.path_length(sc.start_pose, sc.goal, "T")
    t_only = oracle.path_length(sc.start_pose, sc.goal, "T", ["T"])
    assert with_d < t_only < math.inf


def test_a_larger_margin_closes_a_gap_the_default_margin_passes():
    # T is 1.08 m wide; a 1.45 m gap leaves it 0.18 m a side: enough for the default
    # margin (d_s less half a cell, 0.05 m) and for d_s itself, not for 0.15 m
    cat = FootprintCatalogue([Footprint("T", "00", 0.67, 1.08)], travelling="T")
    world = PlanarWorld(wall_with_gap(5.0, 0.2, -3.0, 3.0, 0.0, 1.45), (0.0, -3.0, 10.0, 3.0))

    def length(**kw):
        return Oracle.from_world(world, cat, **kw).path_length((2.0, 0.0, 0.0), (8.0, 0.0),
                                                               "T")
    assert Oracle.from_world(world, cat).margin == pytest.approx(0.05)
    assert length() < math.inf
    assert length(resolution_m=0.05, margin_m=0.1, lattice_m=0.1) < math.inf
    assert length(margin_m=0.15) == math.inf
    for bad in (0.0, -0.1, float("nan"), "0.1"):
        with pytest.raises(ValueError, match="margin_m must be a number > 0"):
            Oracle.from_world(world, cat, margin_m=bad)


def test_plan_moves_merge_turns_and_drives():
    pts = np.array([[0, 0], [0, 0], [0, 0], [0.1, 0.1], [0.2, 0.2], [0.2, 0.2]])
    heads = np.array([0.0, 0.2, math.pi / 4, math.pi / 4, math.pi / 4, math.pi / 4])
    cfgs = ["T", "T", "T", "T", "T", "d"]
    moves = plan_moves(OraclePath(pts.astype(float), cfgs, 0.28, 1, heads))
    assert [(m.target, round(m.heading, 3), m.configuration) for m in moves] == [
        ((0.2, 0.2), round(math.pi / 4, 3), "T"), ((0.2, 0.2), round(math.pi / 4, 3), "d")]


def test_bad_arguments():
    world = PlanarWorld([], (0.0, 0.0, 5.0, 5.0))
    with pytest.raises(ValueError, match="safe_distance_m must be > 0"):
        Oracle.from_world(world, two_shapes(), safe_distance_m=0.0)
    with pytest.raises(ValueError, match="turn_cost_m_per_rad must be a finite number >= 0"):
        Oracle.from_world(world, two_shapes(), turn_cost_m_per_rad=-1)
    oracle = Oracle.from_world(world, two_shapes())
    with pytest.raises(ValueError, match="start must be"):
        oracle.plan((1.0, 1.0, 0.0, 4.0), (4.0, 4.0))
    with pytest.raises(ValueError, match="unknown configuration 'X'"):
        oracle.plan((1.0, 1.0), (4.0, 4.0), "X")
