"""Turning margins, the executor's feedback on reconfigurations, the back-off step."""

import math

import numpy as np
import pytest

from planner import make_planner
from planner.footprint import Footprint
from planner.geometry import turn_is_clear
from planner.params import PlannerParams
from planner.planar_world import PlanarWorld
from planner.reaching_goal import goal_cost, motion_admissible
from planner.scenarios import box

SQUARE = Footprint("sq", "0", 1.0, 1.0)  # corners 0.707 m from the centre


def test_turn_clearance_parameter_validated():
    assert PlannerParams().turn_clearance_m == pytest.approx(0.06)
    with pytest.raises(ValueError, match="turn_clearance_m"):
        PlannerParams(turn_clearance_m=-0.01)
    with pytest.raises(ValueError, match="turn_weight_m_per_rad"):
        PlannerParams(turn_weight_m_per_rad=-1)


def test_turn_keeps_turn_clearance():
    # a point 0.04 m outside the circle the square's corners sweep
    pts = np.array([[0.0, 0.707 + 0.04]])
    turn = np.array([math.pi / 2])
    assert turn_is_clear(pts, np.zeros(2), 0.0, turn, SQUARE, 0.02, 0.0)[0]
    assert not turn_is_clear(pts, np.zeros(2), 0.0, turn, SQUARE, 0.02, 0.06)[0]
    p = PlannerParams()
    end = np.array([[0.0, -0.3]])  # a move needing a quarter turn
    _, ok = motion_admissible(pts, np.zeros(2), 0.0, end, np.array([-math.pi / 2]), turn * -1,
                              SQUARE, p)
    assert not ok[0]
    _, ok = motion_admissible(pts, np.zeros(2), 0.0, end, np.array([-math.pi / 2]), turn * -1,
                              SQUARE, p.replace(turn_clearance_m=0.0))
    assert ok[0]


def test_turn_weight_breaks_near_ties():
    p = PlannerParams()
    pos = np.array([[1.0, 0.0], [1.0, 0.0]])
    cost = goal_cost(np.array([1.0, 1.0]), pos, np.array([3.0, 0.0]), p, np.array([0.0, 1.0]))
    assert cost[0] < cost[1]
    assert cost[1] - cost[0] == pytest.approx(p.turn_weight_m_per_rad)


def _gap_world():
    return PlanarWorld([box(1.0, -3.0, 1.2, -0.35), box(1.0, 0.35, 1.2, 3.0)], (-5, -4, 6, 4))


def test_failed_reconfiguration_not_requested_again_here(catalogue):
    world = _gap_world()
    goal = (4.0, 0.0)
    pose = (-0.6, 0.0, 0.0)
    pl = make_planner("shape-shifting", catalogue, seed=0)
    pl.reset(pose, goal, "T")
    dec = pl.decide(world.observe(pose, "T", goal))
    assert dec.configuration == "d"
    assert len(pl.memory) == 1
    # the executor reports the change failed: the robot is still T at the same place
    for i in range(5):
        obs = world.observe(pose, "T", goal, last_reconfiguration_ok=False if i == 0 else None)
        dec = pl.decide(obs)
        assert dec.configuration != "d"
        if dec.configuration != "T":
            break
        if i == 0:
            assert "reconfiguration_failed" in (dec.reason or "")
            assert len(pl.memory) == 0  # the row of the failed change is dropped
    # once the block has run out (or far away) it may be tried again
    far = make_planner("shape-shifting", catalogue, seed=0, params={"failed_block_decisions": 1})
    far.reset(pose, goal, "T")
    assert far.decide(world.observe(pose, "T", goal)).configuration == "d"
    far.decide(world.observe(pose, "T", goal, last_reconfiguration_ok=False))
    assert far.decide(world.observe(pose, "T", goal)).configuration == "d"


def test_backs_off_when_nothing_is_admissible(catalogue):
    # one candidate (c3 = 1), straight ahead, into a wall: the robot steps back on its axis
    world = PlanarWorld([box(0.5, -2.0, 0.8, 2.0)], (-5, -5, 5, 5))
    params = {"c3": 1, "c4": 1000.0, "perturbation_m": 0.0, "passage_probes": False}
    pl = make_planner("fixed", catalogue, params, seed=0)
    pl.reset((0.0, 0.0, 0.0), (3.0, 0.0), "T")
    dec = pl.decide(world.observe((0.0, 0.0, 0.0), "T", (3.0, 0.0)))
    assert dec.reason == "back_off"
    assert dec.target_xy[0] == pytest.approx(-PlannerParams().backoff_step_m)
    assert dec.target_xy[1] == pytest.approx(0.0)
    off = make_planner("fixed", catalogue, {**params, "backoff_step_m": 0.0}, seed=0)
    off.reset((0.0, 0.0, 0.0), (3.0, 0.0), "T")
    # without the step back, a route through the scan (round the wall) is the way on
    dec = off.decide(world.observe((0.0, 0.0, 0.0), "T", (3.0, 0.0)))
    assert "scan_route" in dec.reason and dec.info.get("scan_route")


def _decide_beside(catalogue, obstacle):
    """The fixed T's first decision at the origin beside ``obstacle`` (on its right), the
    goal beyond it: the one candidate heads into it."""
    world = PlanarWorld([obstacle], (-6, -6, 6, 6))
    params = {"c3": 1, "c4": 1000.0, "perturbation_m": 0.0, "passage_probes": False}
    pl = make_planner("fixed", catalogue, params, seed=0)
    goal = (0.0, -3.0)
    pl.reset((0.0, 0.0, 0.0), goal, "T")
    return pl.decide(world.observe((0.0, 0.0, 0.0), "T", goal))


def test_recovers_from_a_drift_inside_d_s_beside_a_wall(catalogue):
    # the executor left the T 0.07 m beside a long wall (inside d_s): no step along the
    # axis opens the clearance, a small turn away and a drive does
    y_wall = -(catalogue["T"].width_m / 2 + 0.07)
    dec = _decide_beside(catalogue, box(-4.0, y_wall - 0.2, 4.0, y_wall))
    assert dec.reason is not None and "back_off" in dec.reason
    assert dec.clearance_m > 0.07 + 0.01  # farther out than it was
    assert abs(dec.heading_rad) <= math.radians(30.0) + 1e-9


def test_recovers_when_wedged_closer_than_the_tolerances(catalogue):
    """Physics pushed the T to 9 mm from a post beside it (below the sweep tolerance and the
    turn clearance, where no motion passed those checks and the robot stayed until the run
    ended stuck): a drive past the post that never comes closer gets it out."""
    y_post = -(catalogue["T"].width_m / 2 + 0.009)
    dec = _decide_beside(catalogue, box(-0.2, y_post - 0.3, 0.2, y_post))
    assert dec.reason is not None and "back_off" in dec.reason
    assert dec.clearance_m > 0.009 + 0.01
    assert math.dist(dec.target_xy, (0.0, 0.0)) > 0.05
