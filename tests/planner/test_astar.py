"""The A* search of the goal-directed lattice search: the cheapest cost, the same result
from the C and the Python steps, and its checks."""

import math

import numpy as np
import pytest
from scipy.sparse import csr_matrix
from scipy.sparse import random as sparse_random
from scipy.sparse.csgraph import dijkstra

from planner import astar as astar_module
from planner.astar import NO_PREDECESSOR, astar

needs_c = pytest.mark.skipif(astar_module._astar is None, reason="planner._astar is not built")


def test_the_c_search_is_built():
    assert astar_module._astar is not None, (
        "planner._astar is not built: reinstall with a C compiler (pip install -e .)")


def _graphs(count, seed=0):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        n = int(rng.integers(5, 300))
        g = sparse_random(n, n, density=min(1.0, 6 / n), random_state=int(rng.integers(1e9)),
                          format="csr")
        g.data = np.round(rng.uniform(0.1, 2.0, size=g.nnz), 1)  # many equal costs
        goal = np.zeros(n, dtype=bool)
        goal[rng.choice(n, size=3, replace=False)] = True
        exact = dijkstra(g, directed=True)
        h = exact[:, goal].min(axis=1) * rng.uniform(0.0, 1.0)  # never above the true cost
        yield g, goal, h, int(rng.integers(n)), exact


def _path_cost(g, pred, node, source):
    cost = 0.0
    while node != source:
        prev = int(pred[node])
        assert prev != NO_PREDECESSOR
        cost += g[prev, node]
        node = prev
    return cost


@pytest.mark.parametrize("compiled", [False, pytest.param(True, marks=needs_c)])
def test_astar_finds_the_cheapest_goal(compiled):
    for g, goal, h, source, exact in _graphs(25):
        dist, pred, reached = astar(g, h, source, goal, compiled=compiled)
        best = exact[source, goal].min()
        if math.isfinite(best):
            assert goal[reached] and dist[reached] == pytest.approx(best, abs=1e-9)
            assert _path_cost(g, pred, reached, source) == pytest.approx(best, abs=1e-9)
        else:
            assert reached == -1 and np.isinf(dist[goal]).all()


@needs_c
def test_the_c_and_python_steps_agree_bit_for_bit():
    for g, goal, h, source, _ in _graphs(40, seed=1):
        for limit in (math.inf, 2.0):
            a = astar(g, h, source, goal, limit, compiled=True)
            b = astar(g, h, source, goal, limit, compiled=False)
            assert a[2] == b[2]
            np.testing.assert_array_equal(a[0], b[0])
            np.testing.assert_array_equal(a[1], b[1])


def test_a_guided_search_opens_fewer_nodes_than_dijkstra():
    # a 60 x 60 grid, start and goal at either end of its middle row; the bound is the
    # grid metres
    side = 60
    idx = np.arange(side * side).reshape(side, side)
    src = np.concatenate([idx[:, :-1].ravel(), idx[:-1, :].ravel()])
    dst = np.concatenate([idx[:, 1:].ravel(), idx[1:, :].ravel()])
    g = csr_matrix((np.ones(2 * len(src)), (np.concatenate([src, dst]),
                                            np.concatenate([dst, src]))),
                   shape=(side * side, side * side))
    goal = np.zeros(side * side, dtype=bool)
    mid = side // 2
    goal[idx[mid, side - 1]] = True
    jj, ii = np.divmod(np.arange(side * side), side)
    h = np.abs(jj - mid) + (side - 1 - ii)  # exact here
    blind = astar(g, np.zeros(side * side), int(idx[mid, 0]), goal)
    guided = astar(g, h.astype(float), int(idx[mid, 0]), goal)
    assert guided[0][guided[2]] == blind[0][blind[2]] == side - 1
    assert np.isfinite(guided[0]).sum() < 0.2 * np.isfinite(blind[0]).sum()


def test_the_limit_keeps_nodes_beyond_it_closed():
    g = csr_matrix(([1.0, 1.0, 1.0], ([0, 1, 2], [1, 2, 3])), shape=(4, 4))
    goal = np.array([False, False, False, True])
    dist, pred, reached = astar(g, np.zeros(4), 0, goal, limit=2.0)
    assert reached == -1 and dist.tolist() == [0.0, 1.0, 2.0, math.inf]
    assert pred.tolist() == [NO_PREDECESSOR, 0, 1, NO_PREDECESSOR]


def test_bad_inputs_are_refused_in_one_line():
    g = csr_matrix(np.ones((3, 3)))
    with pytest.raises(ValueError, match="one value per node"):
        astar(g, np.zeros(2), 0, np.zeros(3, dtype=bool))
    with pytest.raises(ValueError, match="source 5"):
        astar(g, np.zeros(3), 5, np.zeros(3, dtype=bool))
