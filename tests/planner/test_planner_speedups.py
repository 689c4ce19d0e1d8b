"""The planner's speed-ups change no result: each fast path against the straightforward
one on random inputs, and whole runs and routes pinned to what the code before them made.

The pinned figures (decisions rounded to 1e-6 and hashed, routes' costs and lengths) come
from the code before the speed-ups (routes through the scan: kernels made per lattice, strided
views of the row sums, every start-edge check in order)."""

import hashlib
import json
import math

import numpy as np
import pytest

import planner.lattice as lattice_mod
from planner import make_planner
from planner.footprint import Footprint, FootprintCatalogue
from planner.lattice import Lattice, RowPrefix
from planner.planar_world import run_episode
from planner.scan_route import plan_scan_route
from planner.scenarios import SCENARIOS


def _rows_hash(rows) -> str:
    return hashlib.sha256(json.dumps(rows).encode()).hexdigest()[:16]


def _decisions(res) -> list:
    return [(round(d.target_xy[0], 6), round(d.target_xy[1], 6), d.configuration,
             str(d.state.value), round(d.heading_rad, 6)) for d in res.decision_list]


def _small_lattice(seed: int = 0, stride: int = 2) -> Lattice:
    rng = np.random.default_rng(seed)
    grid = rng.random((60, 80)) < 0.004
    cat = FootprintCatalogue([Footprint("T", "00", 0.67, 1.08), Footprint("d", "01", 2.56, 0.32)],
                             travelling="T")
    return Lattice(grid, (0.0, 0.0), 0.05, cat, ["T", "d"], 0.075, 16, stride, share=False)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_search_graph_equals_the_one_built_at_once(seed):
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import dijkstra

    lat = _small_lattice()
    n = lat.n_states
    rng = np.random.default_rng(seed)
    nodes = rng.choice(n, size=300, replace=False)
    src = nodes[rng.integers(0, len(nodes), 3000)]  # with duplicate edges, summed
    dst = nodes[rng.integers(0, len(nodes), 3000)]
    cost = rng.integers(0, 4, len(src)).astype(float)  # ties, and zeros made tiny
    keys = rng.choice(nodes, size=7, replace=False)
    starts = {int(k): float(c) for k, c in zip(keys, [0.0, 1.0, 1.0, 2.0, 0.5, 3.0, 0.0],
                                                strict=True)}
    graph = lat._graph((src, dst, cost), starts)
    # as the search built it before: every edge, the start edges last, in one matrix
    k = np.array(list(starts), dtype=np.int64)
    ref = csr_matrix((np.maximum(np.concatenate([cost, list(starts.values())]), 1e-12),
                      (np.concatenate([src, np.full(len(k), n)]), np.concatenate([dst, k]))),
                     shape=(n + 1, n + 1))
    for a, b in ((graph.indptr, ref.indptr), (graph.indices, ref.indices),
                 (graph.data, ref.data)):
        np.testing.assert_array_equal(a, b)
    for limit in (np.inf, 3.0):
        dist, pred, _ = lat._dijkstra((src, dst, cost), starts, limit)
        ref_d, ref_p = dijkstra(ref, directed=True, indices=n, return_predecessors=True,
                                limit=limit)
        np.testing.assert_array_equal(dist, ref_d)
        np.testing.assert_array_equal(pred, ref_p)
        assert np.isfinite(dist).sum() > 8


@pytest.mark.parametrize("stride", [1, 2, 3])
def test_blocked_grid_equals_cell_by_cell_test(stride):
    rng = np.random.default_rng(stride)
    occ = rng.random((23, 31)) < 0.05
    pre = RowPrefix(occ, 8)
    padded = np.pad(occ, 8, constant_values=True)
    rows = np.arange(-3, 4)
    b0 = rng.integers(-4, 1, len(rows))
    b1 = b0 + rng.integers(0, 6, len(rows))
    first = stride // 2
    shape = ((23 - first + stride - 1) // stride, (31 - first + stride - 1) // stride)
    for corner in ((0, 0), (1, 2)):
        sub = (shape[0] - corner[0], shape[1] - corner[1])
        got = pre.blocked_grid((rows, b0, b1), first, stride, sub, corner)
        want = np.zeros(sub, dtype=bool)
        for J in range(sub[0]):
            for I in range(sub[1]):  # noqa: E741
                j = first + stride * (J + corner[0])
                i = first + stride * (I + corner[1])
                want[J, I] = any(padded[8 + j + a, 8 + i + c0:8 + i + c1 + 1].any()
                                 for a, c0, c1 in zip(rows, b0, b1, strict=True))
        np.testing.assert_array_equal(got, want)


def test_kernels_shared_across_lattices_give_the_same_masks():
    lattice_mod._KERNELS.clear()
    first = _small_lattice(0).masks()
    assert lattice_mod._KERNELS  # the first lattice left its kernels
    again = _small_lattice(1)  # another grid: its kernels come from the cache
    masks = again.masks()
    lattice_mod._KERNELS.clear()
    fresh = _small_lattice(1).masks()
    np.testing.assert_array_equal(masks.free, fresh.free)
    np.testing.assert_array_equal(masks.turn, fresh.turn)
    assert masks.sweep.keys() == fresh.sweep.keys()
    for k in masks.sweep:
        np.testing.assert_array_equal(masks.sweep[k], fresh.sweep[k])
    assert masks.free.any() and masks.turn.any() and not masks.free.all()
    assert not np.array_equal(first.free, masks.free)  # the grids differ


def _wall(x0, y0, x1, y1, step=0.05):
    n = int(math.hypot(x1 - x0, y1 - y0) / step) + 1
    return np.stack([np.linspace(x0, x1, n), np.linspace(y0, y1, n)], axis=1)


def _path_figures(path):
    return (len(path.points), round(path.cost, 9), round(path.length_m, 9),
            _rows_hash([[round(v, 6) for v in p] for p in path.points]),
            _rows_hash([round(v, 6) for v in path.headings]))


def test_routes_through_the_scan_as_before(catalogue):
    pts = np.vstack([_wall(3.0, -6.0, 3.0, 1.5), _wall(3.0, 3.0, 3.0, 8.0)])
    path = plan_scan_route(pts, (0.0, -2.0, 0.0), "T", (7.0, -2.0), catalogue, ["T"], 0.1, 0.2)
    assert _path_figures(path) == (61, 11.396962134, 11.082802869, "59c9680de1760f09",
                                   "19b4a3d0f29239e7")
    assert set(path.configurations) == {"T"}
    narrow = catalogue.narrow
    gap = catalogue[narrow].width_m + 0.4
    pts = np.vstack([_wall(3.0, -3.0, 3.0, -gap / 2), _wall(3.0, gap / 2, 3.0, 3.0),
                     _wall(-3.0, -3.0, 3.0, -3.0), _wall(-3.0, 3.0, 3.0, 3.0),
                     _wall(-3.0, -3.0, -3.0, 3.0)])
    path = plan_scan_route(pts, (0.0, 0.5, 0.3), "T", (6.0, 0.0), catalogue, ["T", narrow],
                           0.1, 0.2)
    # the same cost and length as on the 1.5 m pad and with Dijkstra's search; A* settles
    # the states in another order and picks another path of that cost and length
    assert _path_figures(path) == (47, 7.022975009, 5.943979276, "73e375290992de96",
                                   "e9641079d1123ccd")
    assert path.configurations[:4] == ["T"] * 4 and path.configurations[-1] == narrow
    assert path.reconfigurations == 1


def _run(preset, name, catalogue):
    sc = SCENARIOS[preset]()
    pl = make_planner(name, catalogue, {}, seed=0)
    return run_episode(sc.world(), pl, sc.start_pose, sc.goal, max_decisions=600)


def test_fig9_run_decides_as_before(catalogue):
    res = _run("fig9", "shape-shifting", catalogue)
    rows = _decisions(res)
    assert res.status == "reached" and len(rows) == 12
    assert rows[2] == (3.949815, 0.000502, "d", "narrow_space", 0.182315)
    assert _rows_hash(rows) == "59aa29dbd4a62f0c"


def test_runs_with_routes_through_the_scan_decide_as_before(catalogue):
    # Fig. 10 without the memory plans four routes through the scan (about 1 s). (Fig. 11
    # without the memory was pinned here until the follower came to turn round at a dead
    # end of the contour: it now follows the pocket's other wall out and plans no route.)
    res = _run("fig10", "shape-shifting-no-memory", catalogue)
    assert sum("scan_route" in (d.reason or "") for d in res.decision_list) == 4
    assert (res.status, len(res.decision_list)) == ("reached", 32)
    assert _rows_hash(_decisions(res)) == "876ae399e681177e"


def _passages_unpruned(points, position, footprint, params, step_m, free_m, step_deg=2.0):
    """passage_probes with every point in every corridor (no distance pruning)."""
    n = int(round(360.0 / step_deg))
    theta = np.radians(step_deg) * np.arange(n)
    dx, dy = points[:, 0] - position[0], points[:, 1] - position[1]
    c, s = np.cos(theta), np.sin(theta)
    along = np.outer(c, dx) + np.outer(s, dy)
    lat = np.abs(np.outer(c, dy) - np.outer(s, dx))
    half = 0.5 * footprint.width_m + abs(footprint.offset_m[1]) + params.safe_distance_m
    along[along <= 0] = np.inf
    free = np.where(lat < half, along, np.inf).min(axis=1) >= free_m
    if free.all() or not free.any():
        return np.zeros((0, 2))
    start = int(np.argmin(free))
    idx = np.flatnonzero(np.roll(free, -start))
    runs = np.split(idx, np.flatnonzero(np.diff(idx) > 1) + 1)
    mids = (np.array([r[len(r) // 2] for r in runs]) + start) % n
    return position[None, :] + step_m * np.stack([c[mids], s[mids]], axis=1)


@pytest.mark.parametrize("seed", range(6))
def test_passage_probes_pruning_drops_only_points_that_cannot_block(catalogue, seed):
    from planner.narrow_space import passage_probes
    from planner.params import PlannerParams

    rng = np.random.default_rng(seed)
    params = PlannerParams()
    # walls round the robot with random doorways, and points just at the pruning bound
    ang = rng.uniform(0, 2 * np.pi, 600)
    rad = rng.uniform(0.8, 4.0, 600)
    pts = np.stack([rad * np.cos(ang), rad * np.sin(ang)], axis=1) + [1.0, -2.0]
    position = np.array([1.0, -2.0])
    fp = catalogue["T" if seed % 2 else "d"]
    free_m = 1.0 + 0.4 * seed
    half = 0.5 * fp.width_m + abs(fp.offset_m[1]) + params.safe_distance_m
    edge = math.sqrt(free_m ** 2 + half ** 2)
    ring = np.radians(rng.uniform(0, 360, 60))
    pts = np.vstack([pts[rng.random(600) < (0.03 if seed % 2 else 0.15)], position + (edge + 1e-12)
                     * np.stack([np.cos(ring), np.sin(ring)], axis=1)])
    got = passage_probes(pts, position, fp, params, 1.0, free_m)
    want = _passages_unpruned(pts, position, fp, params, 1.0, free_m)
    np.testing.assert_array_equal(got, want)


def test_turn_corners_equal_each_heading_on_its_own(catalogue):
    from planner.lattice import footprint_corners

    lat = _small_lattice()
    rng = np.random.default_rng(5)
    for name in ("T", "d", "L"):
        fp = catalogue[name]
        for h0, turn in zip(rng.uniform(-4, 4, 20), rng.uniform(-3.2, 3.2, 20), strict=True):
            got = lat.turn_corners(fp, float(h0), float(turn))
            n = len(got) - 1
            assert n >= 1
            for k, corners in enumerate(got):
                want = footprint_corners(fp, float(h0) + float(turn) * k / n)
                np.testing.assert_array_equal(corners, want)
