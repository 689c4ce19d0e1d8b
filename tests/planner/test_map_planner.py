"""The mapping planner: a map from its own scans, the lattice on it, the local rule."""

import dataclasses
import math

import numpy as np
import pytest

from planner import PLANNER_NAMES, make_planner
from planner.episode import ARRIVAL_SLACK_M
from planner.footprint import Footprint, FootprintCatalogue
from planner.geometry import points_in_region
from planner.map_planner import BACK_OUTS_IN_ROW, MapPlanner, MapPlannerParams
from planner.mapping import OccupancyGrid
from planner.narrow_space import region_size
from planner.planar_world import PlanarWorld, run_episode
from planner.scenarios import box, wall_with_gap


def two_shapes() -> FootprintCatalogue:
    """A travelling shape T and a long narrow d (the simulation's sizes, rounded)."""
    return FootprintCatalogue([Footprint("T", "00", 0.67, 1.08),
                               Footprint("d", "01", 2.56, 0.32)], travelling="T")


def drive(world, planner, start, goal, cfg="T", max_decisions=300, reset=True):
    """The sense-plan-act loop by hand (the planner is reset unless ``reset`` is False):
    returns (status, decisions, configurations used, poses). Asserts no collision."""
    if reset:
        planner.reset(start, goal, cfg)
    pose, ok, used, poses = tuple(start), None, [cfg], [tuple(start)]
    for k in range(max_decisions):
        obs = world.observe(pose, cfg, goal, last_reconfiguration_ok=ok)
        dec = planner.decide(obs)
        if dec.unreachable:
            return "unreachable", k + 1, used, poses
        if math.dist(pose[:2], goal) <= planner.params.goal_tolerance_m + ARRIVAL_SLACK_M:
            return "reached", k + 1, used, poses
        if dec.configuration != cfg or math.dist(dec.target_xy, pose[:2]) > 1e-9:
            assert dec.clearance_m > planner.params.safe_distance_m
        res = world.step(pose, cfg, dec, planner.catalogue)
        assert not res.collided, (k, pose, dec)
        pose, cfg, ok = res.pose, res.configuration, res.reconfiguration_ok
        used.append(cfg)
        poses.append(pose)
    return "timeout", max_decisions, used, poses


def test_beams_mark_free_cells_and_hits_occupied():
    grid = OccupancyGrid((0.0, 0.0, 4.0, 2.0), 0.1)
    new_occ, _ = grid.integrate((0.55, 1.05), np.array([[3.05, 1.05]]))
    row = grid.log_odds[10]
    assert (row[5:30] < 0).all()          # crossed: free
    assert row[30] > 0 and grid.occupied[10, 30]  # the hit
    assert (row[31:] == 0).all()          # beyond the hit: unknown
    assert list(new_occ) == [10 * grid.nx + 30]
    # a hit seen once, then crossed by beams of later scans, turns free again
    for _ in range(3):
        _, freed = grid.integrate((0.55, 1.05), np.array([[3.95, 1.05]]))
        if len(freed):
            break
    assert not grid.occupied[10, 30] and list(freed) == [10 * grid.nx + 30]


def test_registered_by_name_and_never_given_the_world():
    assert "shape-shifting-map" in PLANNER_NAMES
    planner = make_planner("shape-shifting-map", two_shapes(), bounds=(0, 0, 8, 4))
    assert isinstance(planner, MapPlanner)
    with pytest.raises(ValueError, match="world"):
        make_planner("shape-shifting-map", two_shapes(), world=PlanarWorld([], (0, 0, 8, 4)))
    with pytest.raises(ValueError, match="bounds"):
        MapPlanner(two_shapes(), bounds=(0, 0, -1, 4))
    with pytest.raises(ValueError, match="step_m"):
        MapPlannerParams(step_m=0.0)
    with pytest.raises(ValueError, match="unknown map planner parameter"):
        MapPlanner(two_shapes(), map_params={"grid": 0.1})
    planner.reset((1.0, 2.0, 0.0), (7.0, 2.0))
    log_odds, origin, res = planner.occupancy()
    assert log_odds.shape == (80, 160) and origin == (0.0, 0.0) and res == 0.05
    assert not log_odds.any()  # nothing seen yet: all unknown
    with pytest.raises(ValueError, match="outside the map bounds"):
        planner.reset((1.0, 2.0, 0.0), (9.0, 2.0))


def test_obstacle_only_the_scans_reveal_is_avoided():
    # the planner plans in an empty room; then a wall appears across the straight line
    # (the planner is never told): its scans show it, it replans around and never collides
    cat = two_shapes()
    empty = PlanarWorld([], (0.0, -3.0, 10.0, 3.0))
    blocked = PlanarWorld([box(4.5, -1.5, 4.8, 3.0)], (0.0, -3.0, 10.0, 3.0))
    planner = MapPlanner(cat, bounds=(0.0, -3.0, 10.0, 3.0))
    planner.reset((1.0, 0.0, 0.0), (8.5, 0.0), "T")
    first = planner.decide(empty.observe((1.0, 0.0, 0.0), "T", (8.5, 0.0)))
    assert first.unreachable is None and planner.replans == 1
    assert np.abs(planner.path.points[:, 1]).max() < 0.3  # straight at the goal
    # the first decision was not executed: the robot is still at the start
    status, n, _, poses = drive(blocked, planner, (1.0, 0.0, 0.0), (8.5, 0.0), reset=False)
    assert status == "reached"
    assert min(p[1] for p in poses) < -1.5  # went round the wall's free end
    assert planner.replans >= 2
    # the wall is in the map, learnt from the scans
    log_odds, (x0, y0), r = planner.occupancy()
    assert (log_odds[int((0.0 - y0) / r), int((4.5 - x0) / r):int((4.8 - x0) / r) + 1] > 0).any()


def test_goal_behind_a_closed_rooms_narrow_door():
    # a room closed but for a 0.8 m door: only d passes it, with the change made where the
    # sweep has room and eq. (8)'s region A_d ahead is free
    cat = two_shapes()
    polys = wall_with_gap(6.0, 0.2, -3.0, 3.0, 0.0, 0.8)
    polys += [box(6.0, 2.8, 11.0, 3.0), box(6.0, -3.0, 11.0, -2.8), box(10.8, -3.0, 11.0, 3.0)]
    world = PlanarWorld(polys, (0.0, -4.0, 12.0, 4.0))
    planner = MapPlanner(cat, bounds=(0.0, -4.0, 12.0, 4.0))
    status, _, used, poses = drive(world, planner, (1.5, 0.0, 0.0), (9.0, 0.0))
    assert status == "reached"
    assert "d" in used
    # every change into d: A_d ahead of the pose held no occupied cell of the map
    log_odds, origin, r = planner.occupancy()
    occ = np.argwhere(log_odds > 0)
    centres = np.stack([origin[0] + (occ[:, 1] + 0.5) * r,
                        origin[1] + (occ[:, 0] + 0.5) * r], axis=1)
    length, width = region_size(cat["d"], planner.params)
    for k in range(1, len(used)):
        if used[k] == "d" and used[k - 1] != "d":
            pos, head = np.array(poses[k][:2]), poses[k][2]
            # the region shrunk by a cell's reach: the map's cells fill it to their edges
            assert not points_in_region(centres, pos[None], np.array([head]),
                                        length - r, width - 2 * r)[0]


def test_closed_room_ends_unreachable():
    cat = two_shapes()
    polys = [box(5.0, -2.0, 5.2, 2.0), box(8.0, -2.0, 8.2, 2.0), box(5.0, 1.8, 8.2, 2.0),
             box(5.0, -2.0, 8.2, -1.8)]
    world = PlanarWorld(polys, (0.0, -3.0, 10.0, 3.0))
    planner = MapPlanner(cat, bounds=(0.0, -3.0, 10.0, 3.0))
    status, n, _, _ = drive(world, planner, (1.0, 0.0, 0.0), (6.6, 0.0))
    assert status == "unreachable"
    assert n < 200


def test_pocket_needs_the_memory_of_the_map():
    # a U-shaped pocket opening towards the robot with the goal behind it: the robot sees
    # the pocket's back, turns away and goes round without coming back to it
    cat = two_shapes()
    polys = [box(5.0, -1.6, 5.2, 1.6), box(2.8, 1.4, 5.2, 1.6), box(2.8, -1.6, 5.2, -1.4)]
    world = PlanarWorld(polys, (0.0, -5.0, 10.0, 5.0))
    planner = MapPlanner(cat, bounds=(0.0, -5.0, 10.0, 5.0))
    status, n, _, poses = drive(world, planner, (1.0, 0.0, 0.0), (8.0, 0.0))
    assert status == "reached"
    assert max(abs(p[1]) for p in poses) > 1.6  # round the pocket's side


@pytest.mark.slow
def test_long_detour_through_two_doorways():
    # two walls, the first open at its top end, the second at its bottom end
    cat = two_shapes()
    polys = wall_with_gap(4.0, 0.2, -4.0, 4.0, 2.8, 1.6)
    polys += wall_with_gap(8.0, 0.2, -4.0, 4.0, -2.8, 1.6)
    world = PlanarWorld(polys, (0.0, -4.0, 12.0, 4.0))
    planner = MapPlanner(cat, bounds=(0.0, -4.0, 12.0, 4.0))
    status, _, _, poses = drive(world, planner, (1.5, 0.0, 0.0), (10.5, 0.0), max_decisions=400)
    assert status == "reached"
    xy = np.array([p[:2] for p in poses])
    assert xy[:, 1].max() > 2.0 and xy[:, 1].min() < -2.0


def test_runs_in_the_episode_loop():
    cat = two_shapes()
    world = PlanarWorld([box(4.5, -1.0, 4.8, 1.0)], (0.0, -3.0, 10.0, 3.0))
    planner = make_planner("shape-shifting-map", cat, bounds=(0.0, -3.0, 10.0, 3.0))
    rec = run_episode(world, planner, (1.0, 0.0, 0.0), (8.5, 0.0), "T", max_decisions=200)
    assert rec.status == "reached"
    assert rec.min_clearance_m > planner.params.safe_distance_m
    # most decisions do not plan
    assert planner.replans < rec.decisions


@pytest.mark.parametrize("centre", [0.0, 0.03])
def test_a_gap_the_default_lattice_closes_is_passed_on_a_finer_one(centre):
    """A 1.38 m gap leaves the 1.08 m wide T 0.15 m a side, more than d_s; the plans' margin
    (d_s + half a cell + extra_margin_m to the cells' squares) closes it on the map, so the
    goal is "unreachable" until the planner tries the finer lattices (REFINEMENTS)."""
    only_t = FootprintCatalogue([Footprint("T", "00", 0.67, 1.08)], travelling="T")
    world = PlanarWorld(wall_with_gap(4.0, 0.2, -3.0, 3.0, centre, 1.38), (0.0, -3.0, 8.0, 3.0))
    start, goal = (1.0, centre, 0.0), (7.0, centre)
    coarse = MapPlanner(only_t, bounds=(0, -3, 8, 3), map_params={"refine": False})
    assert drive(world, coarse, start, goal)[0] == "unreachable"
    planner = MapPlanner(only_t, bounds=(0, -3, 8, 3))
    status, _, _, poses = drive(world, planner, start, goal)
    assert status == "reached" and planner.refinements >= 1
    assert max(p[0] for p in poses) > 4.2  # through the gap, not round the wall's ends


def test_a_gap_the_cells_close_is_passed_on_the_hits():
    """A 1.315 m gap leaves the 1.08 m wide T 0.1175 m a side; a wall's face lies anywhere
    in its 0.05 m cells, so even the oracle's margin d_s - r/2 to the cells' squares closes
    the gap for every lattice row; on the hits kept to 1/4 of a cell (``hit_subdivision``),
    with d_s + extra_margin_m to those, a row on the gap's centre line passes it."""
    only_t = FootprintCatalogue([Footprint("T", "00", 0.67, 1.08)], travelling="T")
    centre = 0.05625  # a lattice row of the hits' raster (origin y = -3, 0.1 m rows)
    world = PlanarWorld(wall_with_gap(4.0, 0.2, -3.0, 3.0, centre, 1.315), (0.0, -3.0, 8.0, 3.0))
    start, goal = (1.0, centre, 0.0), (7.0, centre)
    cells = MapPlanner(only_t, bounds=(0, -3, 8, 3), map_params={"hit_subdivision": 1})
    assert drive(world, cells, start, goal)[0] == "unreachable"
    planner = MapPlanner(only_t, bounds=(0, -3, 8, 3))
    status, _, _, poses = drive(world, planner, start, goal)
    assert status == "reached" and planner.oracle is planner.oracles[(32, "hits")]
    assert max(p[0] for p in poses) > 4.2  # through the gap


def test_hits_are_kept_within_their_cells():
    grid = OccupancyGrid((0.0, 0.0, 2.0, 1.0), 0.1, hit_subdivision=4)
    with pytest.raises(ValueError, match="hit_subdivision"):
        OccupancyGrid((0.0, 0.0, 2.0, 1.0), 0.1).hit_raster()
    with pytest.raises(ValueError, match="hit_subdivision must be an integer >= 1, got 0"):
        OccupancyGrid((0.0, 0.0, 2.0, 1.0), 0.1, hit_subdivision=0)
    grid.integrate((0.55, 0.55), np.array([[1.51, 0.58], [1.599, 0.5]]))
    hits, r = grid.hit_raster()
    assert r == pytest.approx(0.025) and hits.shape == (40, 80)
    # both hits in cell (5, 15); within it, fine cells (23, 60) and (20, 63)
    assert grid.occupied[5, 15] and grid.occupied.sum() == 1
    assert sorted(map(tuple, np.argwhere(hits))) == [(20, 63), (23, 60)]
    # a cell that turns free forgets its hits; one marked occupied again has none of them
    for _ in range(10):
        grid.integrate((0.55, 0.55), np.array([[1.95, 0.55]]))
    assert not grid.occupied[5, 15] and not grid.hits[20:24, 60:64].any()
    grid.mark_occupied(np.array([[1.55, 0.55]]), dilate=True)
    hits, _ = grid.hit_raster()
    assert grid.occupied[4:7, 14:17].all()  # the dilation marks cells, not hits
    assert sorted(map(tuple, np.argwhere(hits))) == [(22, 62), (22, 78)]  # and 1.95 m's


def test_a_refused_moves_points_grow_by_a_cell():
    grid = OccupancyGrid((0.0, 0.0, 2.0, 2.0), 0.1)
    changed = grid.mark_occupied(np.array([[1.05, 1.05]]), dilate=True)
    assert len(changed) == 9 and grid.occupied[9:12, 9:12].all()
    assert grid.occupied.sum() == 9
    assert len(grid.mark_occupied(np.array([[1.05, 1.05]]))) == 0  # nothing new


@pytest.mark.parametrize("name", ["shape-shifting-map", "oracle"])
def test_a_move_the_engine_left_undone_is_not_issued_again(name):
    # an engine that takes a move as done within its own tolerances (or cannot execute
    # it) leaves the robot where it stands: the planner plans again from there, and the
    # same first move must not come back, or the run loops until it ends "stuck"
    cat = two_shapes()
    world = PlanarWorld([box(4.5, -1.0, 4.8, 1.0)], (0.0, -3.0, 10.0, 3.0))
    kw = {"bounds": (0.0, -3.0, 10.0, 3.0)} if name != "oracle" else {"world": world}
    planner = make_planner(name, cat, seed=0, **kw)
    start, goal = (1.03, 0.02, math.radians(4.0)), (8.5, 0.0)
    planner.reset(start, goal, "T")
    obs = world.observe(start, "T", goal)
    first = planner.decide(obs)
    again = planner.decide(obs)  # nothing moved
    assert first.unreachable is None and again.unreachable is None
    assert (again.target_xy, again.heading_rad) != (first.target_xy, first.heading_rad)
    # a robot that did move gets its plan's next move as before
    status, n, _, _ = drive(world, make_planner(name, cat, seed=0, **kw), start, goal)
    assert status == "reached"


def test_a_robot_left_closer_than_d_s_gets_clear_and_goes_on():
    # physics can leave the robot nearer an obstacle than any plan put it (here 1 cm
    # beside a post, under the sweep tolerance): the lattice has no way out that keeps its
    # margin, so the planner backs off along its axis as the paper's method does, to a
    # pose the local rule admits, and plans on from there instead of calling the goal
    # unreachable
    cat = two_shapes()
    world = PlanarWorld([box(0.9, 0.55, 1.1, 0.7)], (0.0, -3.0, 10.0, 3.0))
    planner = MapPlanner(cat, bounds=(0.0, -3.0, 10.0, 3.0))
    start, goal = (1.0, 0.0, 0.0), (8.5, 0.0)
    planner.reset(start, goal, "T")
    first = planner.decide(world.observe(start, "T", goal))
    assert first.unreachable is None
    assert first.info.get("back_out") and planner.back_outs == 1
    assert first.clearance_m > planner.params.safe_distance_m
    status, _, _, _ = drive(world, MapPlanner(cat, bounds=(0.0, -3.0, 10.0, 3.0)), start,
                            goal)
    assert status == "reached"
    # an engine that keeps the robot there gets BACK_OUTS_IN_ROW back-offs, then the goal
    # is unreachable from there (never backing off until the budget ends)
    planner.reset(start, goal, "T")
    obs = world.observe(start, "T", goal)
    decisions = [planner.decide(obs) for _ in range(BACK_OUTS_IN_ROW + 1)]
    assert all(d.info.get("back_out") for d in decisions[:-1])
    assert decisions[-1].unreachable and planner.back_outs == BACK_OUTS_IN_ROW


def test_points_inside_the_footprint_leave_the_moves_that_get_clear():
    # a low obstacle the scan shows under the body: no motion keeps d_s to it, so the
    # local rule checks the motion against the other points and asks d_s of the end pose
    cat = two_shapes()
    world = PlanarWorld([], (0.0, -3.0, 10.0, 3.0))
    planner = MapPlanner(cat, bounds=(0.0, -3.0, 10.0, 3.0))
    start, goal = (1.0, 0.0, 0.0), (8.5, 0.0)
    planner.reset(start, goal, "T")
    obs = world.observe(start, "T", goal)
    under = np.array([[0.8, 0.1], [0.8, 0.12]])
    obs = dataclasses.replace(obs, obstacle_points=np.vstack([obs.obstacle_points, under]))
    dec = planner.decide(obs)
    assert dec.unreachable is None
    assert dec.clearance_m > planner.params.safe_distance_m
