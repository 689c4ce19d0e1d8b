"""A* over a sparse graph (Hart, Nilsson & Raphael 1968), for the goal-directed search of
:meth:`planner.lattice.Lattice.shortest_towards`.

Dijkstra's search from the start settles every state cheaper than the goal; A* settles only
those whose cost plus a lower bound of the way on to the goal (``h``) is below the goal's
cost: on the lattice of a route through a scan about 11,000 states of 320,000. With a bound
that never overestimates the cost it finds is the cheapest.

The search is :mod:`planner._astar` (C) where it is built, else the same steps in Python
here. Both take the open states in the order of the unique key (f, push number), so they
expand the same states and give the same distances and predecessors bit for bit.
"""

from __future__ import annotations

import heapq
import math

import numpy as np

try:  # the C search, built with the package when a compiler is there
    from planner import _astar
except ImportError:  # pragma: no cover - exercised where no compiler is installed
    _astar = None

NO_PREDECESSOR = -9999
"""The predecessor of a node no path reached (scipy's convention)."""


def astar(graph, h: np.ndarray, source: int, goal: np.ndarray, limit: float = math.inf,
          compiled: bool | None = None):
    """The cheapest path costs from ``source`` over ``graph`` (a scipy CSR matrix, n x n,
    weights > 0) towards the nodes where ``goal`` (n,) is True, guided by ``h`` (n,), a
    lower bound of each node's cost to a goal (inf where it reaches none).

    A node is opened only when its cost plus ``h`` is at most ``limit``; the search stops
    at the first goal it takes from the open set. Returns (dist (n,) float64, the costs
    found, inf where none; pred (n,) int32, each node's predecessor, -9999 for none; the
    goal reached or -1). ``compiled`` None uses the C search when it is built."""
    n = graph.shape[0]
    if n >= np.iinfo(np.int32).max or graph.nnz >= np.iinfo(np.int32).max:
        raise ValueError(f"graph of {n} nodes and {graph.nnz} edges: the search takes at "
                         f"most {np.iinfo(np.int32).max - 1} of each")
    indptr = np.ascontiguousarray(graph.indptr, dtype=np.int32)
    indices = np.ascontiguousarray(graph.indices, dtype=np.int32)
    weights = np.ascontiguousarray(graph.data, dtype=np.float64)
    h = np.ascontiguousarray(h, dtype=np.float64)
    goal = np.ascontiguousarray(goal, dtype=bool)
    if h.shape != (n,) or goal.shape != (n,):
        raise ValueError(f"h and goal must hold one value per node ({n}), got {h.shape} and "
                         f"{goal.shape}")
    if not 0 <= source < n:
        raise ValueError(f"source {source!r}: expected a node of 0..{n - 1}")
    dist = np.empty(n)
    pred = np.empty(n, dtype=np.int32)
    use_c = _astar is not None if compiled is None else compiled
    if use_c:
        if _astar is None:
            raise RuntimeError("planner._astar is not built: reinstall with a C compiler "
                               "(pip install -e .)")
        reached = _astar.search(indptr, indices, weights, h, int(source), goal, float(limit),
                                dist, pred)
        return dist, pred, reached
    return _search_python(indptr, indices, weights, h, int(source), goal, float(limit),
                          dist, pred)


def _search_python(indptr, indices, weights, h, source, goal, limit, dist, pred):
    """:func:`astar`'s search in Python, the C code's steps one for one."""
    dist.fill(math.inf)
    pred.fill(NO_PREDECESSOR)
    ptr, nbr, wt, hh, gl = (indptr.tolist(), indices.tolist(), weights.tolist(), h.tolist(),
                            goal.tolist())
    best = [math.inf] * len(hh)
    came = [NO_PREDECESSOR] * len(hh)
    best[source] = 0.0
    heap: list[tuple[float, int, int, float]] = []
    seq = 0
    if hh[source] <= limit:
        heap.append((hh[source], seq, source, 0.0))
    seq += 1
    reached = -1
    while heap:
        _, _, u, g_u = heapq.heappop(heap)
        if g_u > best[u]:
            continue  # opened again at a lower cost since
        if gl[u]:
            reached = u
            break
        for k in range(ptr[u], ptr[u + 1]):
            v = nbr[k]
            g = g_u + wt[k]
            if not g < best[v]:
                continue
            f = g + hh[v]
            if not f <= limit:
                continue
            best[v] = g
            came[v] = u
            heapq.heappush(heap, (f, seq, v, g))
            seq += 1
    dist[:] = best
    pred[:] = came
    return dist, pred, reached
