"""Factory, bad input, reproducibility, the oracle."""

import numpy as np
import pytest

from planner import PLANNER_NAMES, make_planner
from planner.footprint import Footprint, FootprintCatalogue
from planner.observation import Observation
from planner.oracle import Oracle
from planner.planar_world import run_episode
from planner.scenarios import fig9_narrow_gap, fig10_trap_and_room


def test_factory_builds_every_name(catalogue):
    world = fig9_narrow_gap().world()
    for name in PLANNER_NAMES:
        kw = {"world": world} if name == "oracle" else {}
        pl = make_planner(name, catalogue, seed=1, **kw)
        pl.reset((0.0, 0.0, 0.0), (9.0, 0.0), "T")
        dec = pl.decide(world.observe((0.0, 0.0, 0.0), "T", (9.0, 0.0)))
        assert dec.configuration in catalogue
    fixed = make_planner("fixed", catalogue, configuration="d")
    assert fixed.allowed == ["d"]


def test_unknown_planner_name(catalogue):
    with pytest.raises(ValueError, match="unknown planner 'astar'; valid names: shape-shifting"):
        make_planner("astar", catalogue)


def test_empty_catalogue_and_bad_entries():
    with pytest.raises(ValueError, match="empty"):
        FootprintCatalogue([])
    with pytest.raises(ValueError, match="empty"):
        make_planner("shape-shifting", {})
    with pytest.raises(ValueError, match="code"):
        Footprint("T", "2", 1.0, 1.0)
    with pytest.raises(ValueError, match="width_m"):
        Footprint("T", "00", 1.0, -1.0)
    with pytest.raises(ValueError, match="share code"):
        FootprintCatalogue([Footprint("T", "00", 1, 1), Footprint("d", "00", 1, 1)])


def test_single_entry_catalogue_works():
    cat = {"X": Footprint("X", "0", 0.6, 0.6)}
    pl = make_planner("shape-shifting", cat)
    world = fig9_narrow_gap().world()
    rec = run_episode(world, pl, (0.0, 0.0, 0.0), (2.0, 0.0), max_decisions=50)
    assert rec.status == "reached"


def test_goal_outside_world(catalogue):
    world = fig9_narrow_gap().world()
    with pytest.raises(ValueError, match="outside the world"):
        run_episode(world, make_planner("fixed", catalogue), (0, 0, 0), (50.0, 0.0))
    oracle = Oracle.from_world(world, catalogue)
    with pytest.raises(ValueError, match="outside the grid"):
        oracle.plan((0.0, 0.0), (50.0, 0.0))


def test_bad_observation():
    with pytest.raises(ValueError, match=r"shape \(N, 2\)"):
        Observation((0, 0, 0), "T", np.zeros((3, 3)), (1, 1))
    with pytest.raises(ValueError, match="pose"):
        Observation((0, 0), "T", np.zeros((0, 2)), (1, 1))


def test_reproducible_decisions(catalogue):
    sc = fig9_narrow_gap()
    world = sc.world()
    runs = []
    for _ in range(2):
        rec = run_episode(world, make_planner("shape-shifting", catalogue, seed=7),
                          sc.start_pose, sc.goal, max_decisions=200)
        runs.append(rec)
    assert np.array_equal(runs[0].path, runs[1].path)
    assert runs[0].states == runs[1].states
    other = run_episode(world, make_planner("shape-shifting", catalogue, seed=8),
                        sc.start_pose, sc.goal, max_decisions=200)
    assert not np.array_equal(other.path, runs[0].path)


def test_oracle_reachability_and_shapes(catalogue):
    sc = fig10_trap_and_room()
    oracle = Oracle.from_world(sc.world(), catalogue, resolution_m=0.1)
    reach = oracle.reachable(sc.start_pose[:2], sc.goal)
    assert reach["any"] and reach["d"] and not reach["T"]
    assert "d" in oracle.shapes_needed(sc.start_pose[:2], sc.goal, "T")
    length = oracle.path_length(sc.start_pose[:2], sc.goal, "T")
    assert np.isfinite(length) and length > np.hypot(*np.subtract(sc.goal, sc.start_pose[:2]))


def test_oracle_fig9_lengths(catalogue):
    sc = fig9_narrow_gap()
    oracle = Oracle.from_world(sc.world(), catalogue)
    with_d = oracle.path_length(sc.start_pose[:2], sc.goal, "T")
    t_only = oracle.path_length(sc.start_pose[:2], sc.goal, "T", ["T"])
    assert with_d < t_only < np.inf
