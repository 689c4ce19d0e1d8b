"""Incremental lattice updates and the goal-directed search agree with a full rebuild."""

import math

import numpy as np
import pytest

from planner.footprint import Footprint, FootprintCatalogue
from planner.lattice import Lattice
from planner.map_planner import MapPlanner
from planner.oracle import Oracle
from planner.planar_world import PlanarWorld
from planner.scenarios import box, wall_with_gap

RES = 0.05


def three_shapes() -> FootprintCatalogue:
    """T, the long narrow d and an offset shape (its sweeps are not symmetric)."""
    return FootprintCatalogue([Footprint("T", "00", 0.67, 1.08),
                               Footprint("d", "01", 2.56, 0.32),
                               Footprint("S", "11", 1.2, 0.5, (0.2, 0.05))], travelling="T")


GATES = {"d": np.array([[0.0, -0.16], [2.66, -0.16], [2.66, 0.16], [0.0, 0.16]]),
         "S": np.array([[0.0, -0.25], [1.3, -0.25], [1.3, 0.25], [0.0, 0.25]])}


def lattice(grid, gates=GATES, share=False, headings=8):
    return Lattice(grid, (0.0, 0.0), RES, three_shapes(), ["T", "d", "S"], 0.1, headings,
                   stride=2, gates=gates, share=share)


def assert_same_masks(a: Lattice, b: Lattice) -> None:
    ma, mb = a.masks(), b.masks()
    assert np.array_equal(ma.free, mb.free)
    assert np.array_equal(ma.turn, mb.turn)
    assert ma.sweep.keys() == mb.sweep.keys()
    for k in mb.sweep:
        assert np.array_equal(ma.sweep[k], mb.sweep[k]), k
    for ea, eb in zip(a.edges([0, 1, 2], 0.1, 2.0), b.edges([0, 1, 2], 0.1, 2.0), strict=True):
        assert np.array_equal(ea, eb)


def random_change(rng, grid) -> np.ndarray:
    """Add a few wall pieces and blobs and clear a few cells (a scan's effect on a map)."""
    g = grid.copy()
    ny, nx = g.shape
    for _ in range(rng.integers(1, 4)):
        j, i = rng.integers(0, ny), rng.integers(0, nx)
        if rng.random() < 0.5:
            g[j, i:i + rng.integers(3, 25)] = True
        else:
            g[j:j + rng.integers(3, 25), i] = True
    occ = np.argwhere(g)
    if len(occ):
        for j, i in occ[rng.choice(len(occ), size=min(len(occ), 8), replace=False)]:
            g[j, i] = False
    g[rng.integers(0, ny, 5), rng.integers(0, nx, 5)] = True
    return g


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_incremental_masks_equal_a_full_rebuild(seed):
    rng = np.random.default_rng(seed)
    grid = np.zeros((70, 110), dtype=bool)
    grid[30, :50] = grid[:40, 70] = True
    lat = lattice(grid)
    lat.masks()
    for _ in range(5):
        grid = random_change(rng, grid)
        assert lat.update(grid) > 0
        assert_same_masks(lat, lattice(grid))
    assert lat.update(grid) == 0  # nothing changed: nothing to do


def test_update_leaves_the_shared_masks_of_other_lattices():
    grid = np.zeros((60, 90), dtype=bool)
    grid[20, 10:60] = True
    a, b = lattice(grid, share=True), lattice(grid, share=True)
    assert a.masks() is b.masks()
    before = a.masks().free.copy()
    grid2 = grid.copy()
    grid2[40, 20:70] = True
    b.update(grid2)
    assert b.masks() is not a.masks()
    assert np.array_equal(a.masks().free, before)
    assert_same_masks(b, lattice(grid2))
    assert not np.array_equal(b.masks().free, before)


def test_update_refuses_another_grid_shape():
    lat = lattice(np.zeros((40, 60), dtype=bool))
    with pytest.raises(ValueError, match="keep the shape"):
        lat.update(np.zeros((40, 61), dtype=bool))


def walls(rng) -> PlanarWorld:
    """A field with two walls, each with a gap at a random height (some only d passes)."""
    polys = []
    for x in (2.5, 5.0):
        polys += wall_with_gap(x, 0.2, 0.0, 4.0, float(rng.uniform(0.8, 3.2)),
                               float(rng.choice([0.5, 1.4])))
    y = float(rng.uniform(0.5, 3.0))
    polys.append(box(6.5, y, 6.9, y + 0.6))
    return PlanarWorld(polys, (0.0, 0.0, 8.0, 4.0))


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_goal_directed_search_finds_the_full_searchs_cost(seed):
    rng = np.random.default_rng(seed)
    world = walls(rng)
    grid, origin, res = world.to_grid(RES)
    kw = dict(configurations=["T", "d"], headings=16, lattice_m=0.1,
              reconfiguration_cost_m=2.0, gates={"d": GATES["d"]})
    full = Oracle(grid, origin, res, three_shapes(), 0.16, **kw)
    near = Oracle(grid, origin, res, three_shapes(), 0.16, share=False, goal_directed=True,
                  **kw)
    for start, goal in [((1.0, 2.0, 0.0), (7.2, 2.0)), ((1.0, 0.8, 1.0), (3.7, 3.3)),
                        ((7.0, 3.0, math.pi), (1.0, 1.0))]:
        a = full.plan(start, goal, "T")
        b = near.plan(start, goal, "T")
        assert (a is None) == (b is None)
        if a is not None:
            assert b.cost == pytest.approx(a.cost, abs=1e-9)
            assert b.length_m <= a.cost + 1e-9


def test_map_planner_masks_after_a_run_equal_a_rebuild_on_its_map():
    cat = FootprintCatalogue([Footprint("T", "00", 0.67, 1.08),
                              Footprint("d", "01", 2.56, 0.32)], travelling="T")
    polys = wall_with_gap(4.0, 0.2, -3.0, 3.0, 0.0, 0.8) + [box(6.0, -1.0, 6.4, 3.0)]
    world = PlanarWorld(polys, (0.0, -3.0, 9.0, 3.0))
    planner = MapPlanner(cat, bounds=(0.0, -3.0, 9.0, 3.0))
    pose, cfg, goal = (1.0, 0.0, 0.0), "T", (8.0, 0.0)
    planner.reset(pose, goal, cfg)
    for _ in range(40):
        dec = planner.decide(world.observe(pose, cfg, goal))
        if dec.unreachable or math.dist(pose[:2], goal) < 0.3:
            break
        res = world.step(pose, cfg, dec, cat)
        pose, cfg = res.pose, res.configuration
    assert planner.replans >= 2  # the lattice was updated, not rebuilt
    planner._plan(world.observe(pose, cfg, goal))  # brings the lattice to the final map
    o = planner.oracle  # the lattice that planned (a refined one if the first found none)
    level = next(k for k, v in planner.oracles.items() if v is o)
    grid = planner.grid.hit_raster()[0] if level[1] == "hits" else planner.grid.occupied
    lat = o.lattice
    fresh = Lattice(grid, o.origin, o.resolution, cat, o.names, o.margin,
                    lat.H, lat.stride, gates=planner._gates(), share=False)
    ma, mb = lat.masks(), fresh.masks()
    assert np.array_equal(ma.free, mb.free) and np.array_equal(ma.turn, mb.turn)
    assert all(np.array_equal(ma.sweep[k], mb.sweep[k]) for k in mb.sweep)


def test_start_check_decides_which_start_manoeuvres_may_be_taken():
    world = PlanarWorld([box(3.0, 0.0, 3.2, 1.5)], (0.0, 0.0, 8.0, 4.0))
    grid, origin, res = world.to_grid(RES)
    oracle = Oracle(grid, origin, res, three_shapes(), 0.16, configurations=["T", "d"],
                    headings=16, share=False, goal_directed=True)
    start, goal = (1.03, 2.02, 0.0), (7.0, 2.0)  # off the lattice: the start must move
    free = oracle.plan(start, goal, "T")
    assert free is not None
    asked = []

    def no_straight(x, y, heading, name):
        asked.append((x, y, heading, name))
        return abs(heading) > 0.2

    oracle.set_start_check(no_straight)
    bent = oracle.plan(start, goal, "T")
    assert asked and all(name == "T" for *_, name in asked)
    assert bent is not None and abs(bent.headings[1]) > 0.2  # the turn at the start
    oracle.set_start_check(lambda *a: False)
    assert oracle.plan(start, goal, "T") is None
    with pytest.raises(ValueError, match="start_check"):
        oracle.set_start_check(3)
