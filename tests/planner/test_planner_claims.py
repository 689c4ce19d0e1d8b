"""The paper's claims on planar versions of Figs. 9-11, over seeds, and the safety invariant."""

import numpy as np
import pytest

from planner import make_planner
from planner.claims import run_many
from planner.params import PlannerParams
from planner.planar_world import PlanarWorld, run_episode
from planner.scenarios import box

D_S = PlannerParams().safe_distance_m
SCAN_SAMPLING_M = 0.01  # 1 deg beams: an unsampled obstacle corner may sit this much closer


def assert_safe(summary):
    """No decided position closer than d_s to a scan point (the planner's D_k), and the true
    geometry within the scan-sampling allowance."""
    assert summary.min_planner_clearance_m > D_S
    assert summary.min_true_clearance_m > D_S - SCAN_SAMPLING_M
    assert all(r.contacts_with_scene == 0 for r in summary.records)


def test_fig9_shape_shifting_passes_gap_fixed_goes_round(catalogue):
    seeds = range(20)
    ss = run_many("fig9", "shape-shifting", catalogue, seeds)
    fixed = run_many("fig9", "fixed", catalogue, seeds)
    assert ss.success_rate >= 0.9
    passed = [r.status == "reached" and r.reconfiguration_count > 0 and
              r.boundary_following_decisions == 0 for r in ss.records]
    assert np.mean(passed) >= 0.9  # through the gap, no boundary following
    assert fixed.success_rate >= 0.9
    assert all(r.reconfiguration_count == 0 for r in fixed.records)
    assert all(r.boundary_following_decisions > 0 for r in fixed.records)
    assert ss.mean_path_m < fixed.mean_path_m
    # every run through the gap is shorter than every fixed-shape run
    through = [r.path_length_m for r in ss.records if r.reconfiguration_count and
               r.boundary_following_decisions == 0 and r.status == "reached"]
    assert through and max(through) < min(r.path_length_m for r in fixed.records)
    assert_safe(ss)
    assert_safe(fixed)


def test_trap_escaped_by_boundary_following(catalogue):
    trap = [box(3.0, -2.0, 3.3, 2.0), box(1.5, 2.0, 3.3, 2.3), box(1.5, -2.3, 3.3, -2.0)]
    world = PlanarWorld(trap, (-2.0, -6.0, 10.0, 6.0))
    statuses, bf = [], []
    for seed in range(20):
        rec = run_episode(world, make_planner("fixed", catalogue, seed=seed), (0.0, 0.0, 0.0),
                          (7.0, 0.0), max_decisions=400)
        statuses.append(rec.status)
        bf.append(rec.boundary_following_decisions)
        assert rec.min_planner_clearance_m > D_S
    assert statuses.count("reached") >= 18
    assert min(bf) > 0  # every escape used boundary following


def test_memory_reduces_boundary_following_quick(catalogue):
    seeds = range(3)
    mem = run_many("fig11", "shape-shifting", catalogue, seeds, max_decisions=300)
    nomem = run_many("fig11", "shape-shifting-no-memory", catalogue, seeds, max_decisions=300)
    # Fig. 11: back at C the robot escapes the dead end at once; without the memory it
    # follows the dead end's walls until they close and a route through the scan takes it
    # out: it gets there too, by a longer path (the paper's "shorter path length")
    assert mem.mean_memory_returns > 0 and nomem.mean_memory_returns == 0
    assert mem.success_rate >= nomem.success_rate
    assert mem.mean_path_m < nomem.mean_path_m
    assert_safe(mem)


@pytest.mark.slow
def test_fig11_memory_claim_20_seeds(catalogue):
    seeds = range(20)
    mem = run_many("fig11", "shape-shifting", catalogue, seeds)
    nomem = run_many("fig11", "shape-shifting-no-memory", catalogue, seeds)
    assert mem.success_rate >= 0.9 and mem.success_rate >= nomem.success_rate
    assert mem.mean_path_m < 0.85 * nomem.mean_path_m
    assert np.mean([len(r.path) for r in mem.records]) < \
        np.mean([len(r.path) for r in nomem.records])  # decisions
    assert_safe(mem)
    assert_safe(nomem)


@pytest.mark.slow
def test_fig10_only_shape_shifting_reaches_the_room(catalogue):
    seeds = range(20)
    ss = run_many("fig10", "shape-shifting", catalogue, seeds)
    nomem = run_many("fig10", "shape-shifting-no-memory", catalogue, seeds)
    fixed = run_many("fig10", "fixed", catalogue, seeds, max_decisions=800)
    # 15 of 20: five runs follow the room's outside wall round both ways without the
    # narrow-space candidate at its gap and end "unreachable" (planner/README.md)
    assert ss.success_rate >= 0.7
    assert ss.success_rate >= nomem.success_rate  # the memory does not cost success
    assert fixed.success_rate == 0.0
    assert all(r.status == "unreachable" for r in fixed.records)  # reported, not circled
    reached = [r for r in ss.records if r.status == "reached"]
    # every run deadlocks at the room's wall and changes shape to get in: by following
    # the wall to the gap, or by the route through the gap the scan shows at the deadlock
    assert all(r.reconfiguration_count > 0 and r.deadlock_count > 0 for r in reached)
    assert sum(r.boundary_following_decisions > 0 for r in reached) >= len(reached) // 2
    assert_safe(ss)
    assert_safe(fixed)
