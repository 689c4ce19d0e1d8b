"""The Boundary Following and memory rules where the paper is open: the followed side's
contour, the side from the wall ends, loop closure on the driven path, "unreachable", and
the return to P_mi along the driven path."""

import math

import numpy as np
import pytest

from planner import make_planner
from planner.boundary_following import followed_side_points, wall_end_side
from planner.claims import run_many
from planner.memory import MemoryEntry, MemoryTable
from planner.planar_world import PlanarWorld, StepResult, run_episode
from planner.record import DrivenPath
from planner.scenarios import box


def wall(x0, y0, x1, y1, step=0.05):
    n = int(math.hypot(x1 - x0, y1 - y0) / step) + 1
    return np.stack([np.linspace(x0, x1, n), np.linspace(y0, y1, n)], axis=1)


def test_followed_side_points_keep_only_the_followed_side():
    pts = np.vstack([wall(-2, 1, 2, 1), wall(-2, -1, 2, -1), [[1.0, 0.0]]])
    left = followed_side_points(pts, np.zeros(2), 0.0, "left", 0.3, 5.0)
    right = followed_side_points(pts, np.zeros(2), 0.0, "right", 0.3, 5.0)
    assert (left[:, 1] >= -0.3).all() and (right[:, 1] <= 0.3).all()
    assert [1.0, 0.0] in left.tolist() and [1.0, 0.0] in right.tolist()  # ahead: both
    # the direction of following turns the frame: heading west, "left" is the south wall
    west = followed_side_points(pts, np.zeros(2), math.pi, "left", 0.3, 5.0)
    assert (west[:, 1] <= 0.3).all()


def test_wall_end_side_heads_for_the_cheaper_end():
    # a wall across the way to the goal, its upper end near, its lower end far
    pts = wall(2, -6, 2, 1)
    goal = np.array([5.0, 0.0])
    assert wall_end_side(pts, np.zeros(2), goal, 0.8) == "right"  # ccw end: wall on right
    assert wall_end_side(pts * [1, -1], np.zeros(2), goal, 0.8) == "left"
    # surrounded as far as the scan shows: no end
    t = np.linspace(0, 2 * math.pi, 400, endpoint=False)
    ring = np.stack([3 * np.cos(t), 3 * np.sin(t)], axis=1)
    assert wall_end_side(ring, np.zeros(2), goal, 0.8) is None


def test_loop_closure_needs_out_and_back_the_same_way():
    path = DrivenPath()
    for a in np.linspace(0, 2 * math.pi, 40):  # a circle of radius 2 m, counter-clockwise
        path.append((2 * math.cos(a), 2 * math.sin(a)), a + math.pi / 2, "T")
    assert path.closes_loop(0)
    dither = DrivenPath()
    for k in range(40):  # back and forth over 0.8 m: never 1.5 m away
        dither.append((0.4 * (k % 3), 0.0), 0.0, "T")
    assert not dither.closes_loop(0)
    corridor = DrivenPath()  # into a dead end along one wall, out along the other
    for x in np.arange(0, 4, 0.3):
        corridor.append((x, 0.0), 0.0, "T")
    for x in np.arange(4, -0.1, -0.3):
        corridor.append((x, 0.4), math.pi, "T")
    assert not corridor.closes_loop(0)


def test_dithering_is_caught_where_no_loop_closes():
    shuttle = DrivenPath()
    for k in range(80):  # back and forth along 1 m of wall: never 1.5 m away, no loop
        shuttle.append((0.25 * (k % 5), 0.0), 0.0, "T")
    assert not shuttle.closes_loop(0)
    assert shuttle.dithers(0, 60)
    assert not shuttle.dithers(30, 60)  # not 60 rows since the episode began
    walk = DrivenPath()
    for k in range(80):  # along a wall: gets somewhere
        walk.append((0.3 * k, 0.0), 0.0, "T")
    assert not walk.dithers(0, 60)


def test_drove_near_looks_along_the_moves_in_that_shape():
    path = DrivenPath()
    path.append((0.0, 0.0), 0.0, "T")
    path.append((1.0, 0.0), 0.0, "T")  # here the robot changes to d, then drives 3 m
    path.append((4.0, 0.0), 0.0, "d")
    path.append((4.0, 3.0), 0.0, "T")  # changed back to T at (4, 0), then drove north
    assert path.drove_near([(2.5, 0.4)], "d")  # beside the d's move, 1.5 m from its rows
    assert not path.drove_near([(2.5, 0.7)], "d")  # LOOP_CLOSE_M = 0.6
    assert not path.drove_near([(4.0, 1.5)], "d") and path.drove_near([(4.0, 1.5)], "T")
    assert not path.drove_near([(0.3, 0.0)], "d") and path.drove_near([(0.3, 0.0)], "T")
    assert path.drove_near([(2.5, 0.4)], {"s", "d"}) and not path.drove_near([(2.5, 0.4)],
                                                                              ["s", "T"])
    assert not path.drove_near(np.zeros((0, 2)), "d") and not DrivenPath().drove_near(
        [(0.0, 0.0)], "T")


def test_memory_table_methods():
    table = MemoryTable()
    a = table.store(MemoryEntry((0.0, 0.0), "01", "d", "T", decision_index=3, path_row=3))
    table.store(MemoryEntry((4.0, 0.0), "01", "d", "T", decision_index=9, path_row=9))
    table.forget_after(a)
    assert len(table) == 1
    table.mark_reached(a)
    assert a.eta == 1 and table.banned((0.5, 0.0), 2.0)
    assert table.lift_ban() and not table.banned((0.5, 0.0), 2.0)
    assert not table.lift_ban()  # once
    table.forget(3)
    assert len(table) == 0


def test_fixed_shape_ends_unreachable_in_a_closed_room(catalogue):
    # a closed 6 x 4 m room, the goal outside: the T follows the walls round both ways and
    # ends "unreachable", long before the decision budget
    world = PlanarWorld([box(-3.2, -2.2, 3.2, -2.0), box(-3.2, 2.0, 3.2, 2.2),
                         box(-3.2, -2.2, -3.0, 2.2), box(3.0, -2.2, 3.2, 2.2)], (-6, -6, 8, 6))
    pl = make_planner("fixed", catalogue, seed=0)
    rec = run_episode(world, pl, (0.0, 0.0, 0.0), (6.0, 0.0), max_decisions=1500)
    assert rec.status == "unreachable"
    assert len(rec.path) < 600
    assert "closed on themselves" in rec.unreachable_reason


def test_fig10_fixed_ends_unreachable_quick(catalogue):
    # Fig. 10's room only the narrow shape enters: the fixed T reports it instead of
    # circling until the budget runs out (before: 0 of 20 reached, ~780 BF decisions each)
    fixed = run_many("fig10", "fixed", catalogue, range(2), max_decisions=800)
    assert [r.status for r in fixed.records] == ["unreachable", "unreachable"]
    assert max(len(r.path) for r in fixed.records) < 600  # of the 800 allowed


def test_memory_return_retraces_the_path_and_undoes_the_change(catalogue):
    # Fig. 11: after the gap, a deadlock within l sends the robot back to C; every return
    # move ends on a pose of the way out (or a straight admissible shortcut to one), and the
    # robot is back in the shape it had at C
    pl = make_planner("shape-shifting", catalogue, seed=1)
    sc_world = run_many.__globals__["SCENARIOS"]["fig11"]()
    world = sc_world.world()
    decisions = []
    orig = pl.decide

    def record(obs):
        d = orig(obs)
        decisions.append((obs, d, pl.mode.value))
        return d

    pl.decide = record
    rec = run_episode(world, pl, sc_world.start_pose, sc_world.goal, max_decisions=800)
    assert rec.status == "reached" and rec.memory_returns >= 1
    returns = [i for i, (_, d, _) in enumerate(decisions)
               if d.reason and "memory_return" in d.reason]
    first = returns[0]
    arrived = next(i for i in range(first, len(decisions))
                   if decisions[i][1].reason and "memory_target_reached" in decisions[i][1].reason)
    entry = pl.memory_table.entries[0]
    assert entry.eta == 1
    obs_at_arrival = decisions[arrived][0]
    assert math.dist(obs_at_arrival.position, entry.position) < 1e-6
    assert obs_at_arrival.configuration == entry.from_configuration
    way_out = [tuple(np.round(o.position, 9)) for o, _, _ in decisions[:first]]
    for _, d, _ in decisions[first:arrived]:
        assert tuple(np.round(d.target_xy, 9)) in way_out
    # the row keeps the passage it came back out of (rule 2 reads it): from P_mi to the
    # deadlock, although the driven path beyond P_mi is dropped
    deadlock = decisions[first][0].position
    assert math.dist(entry.passage[0], entry.position) < 1e-6
    assert min(math.dist(p, deadlock) for p in entry.passage) < 1e-6


def _rows_of(decisions):
    """The distinct poses the robot held before the first memory return, in order."""
    first = next(i for i, (_, d) in enumerate(decisions)
                 if d.reason and "memory_return" in d.reason)
    rows = []
    for o, _ in decisions[:first + 1]:
        xy = tuple(np.round(o.position, 9))
        if not rows or rows[-1] != xy:
            rows.append(xy)
    return first, rows


def test_memory_return_takes_exact_reverse_steps_after_a_blocked_shortcut(catalogue):
    # Fig. 11's return, with its first straight shortcut (a motion to a pose of the way out
    # that skips rows) blocked by something the scan does not show: the robot stays where it
    # was, as the physics leaves a blocked turn. From there the return drives back row by
    # row along the way out, skipping none, and still arrives at P_mi; the goal is reached
    pl = make_planner("shape-shifting", catalogue, seed=1)
    sc = run_many.__globals__["SCENARIOS"]["fig11"]()
    decisions, blocked = [], []
    world = sc.world()
    free_step = world.step

    def step(pose, configuration, decision, cat, tolerance_m=0.02):
        if not blocked and pl.mode.value == "reconfiguration_memory":
            _, rows = _rows_of(decisions)
            here = tuple(np.round(pose[:2], 9))
            there = tuple(np.round(decision.target_xy, 9))
            if here in rows and there in rows and rows.index(there) < rows.index(here) - 1:
                blocked.append(len(decisions) - 1)
                return StepResult(tuple(pose), configuration, True, None, 0.0)
        return free_step(pose, configuration, decision, cat, tolerance_m)

    world.step = step
    orig = pl.decide

    def record(obs):
        d = orig(obs)
        decisions.append((obs, d))
        return d

    pl.decide = record
    rec = run_episode(world, pl, sc.start_pose, sc.goal, max_decisions=800)
    assert blocked, "the return took no shortcut to block"
    assert rec.status == "reached"
    _, way_out = _rows_of(decisions)
    arrived = next(i for i in range(blocked[0], len(decisions)) if decisions[i][1].reason
                   and "memory_target_reached" in decisions[i][1].reason)
    rows = [way_out.index(tuple(np.round(d.target_xy, 9)))
            for _, d in decisions[blocked[0] + 1:arrived]]
    assert len(rows) >= 2
    assert all(0 <= a - b <= 1 for a, b in zip(rows, rows[1:], strict=False)), rows
    start = tuple(np.round(decisions[blocked[0]][0].position, 9))
    assert rows[0] == way_out.index(start) - 1, (rows, way_out.index(start))


@pytest.mark.parametrize("side", ["left", "right"])
def test_follow_side_parameter_is_kept(catalogue, side):
    world = PlanarWorld([box(2.0, -3.0, 2.3, 3.0)], (-5, -5, 8, 5))
    pl = make_planner("fixed", catalogue, {"follow_side": side}, seed=0)
    run_episode(world, pl, (0.0, 0.0, 0.0), (5.0, 0.0), max_decisions=60)
    assert any(t.reason == "DL" for t in pl.transitions)
    assert pl.follow_side == side  # the wall has two ends: no loop, no switch
