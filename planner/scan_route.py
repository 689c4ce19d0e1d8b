"""A route through what the current scan shows: the oracle's lattice planner run on a grid
made of one scan, the way TangentBug (Kamon, Rivlin & Rimon 1998) plans its motion in the
visible region ("local tangent graph") instead of over a map.

The paper's method uses it where a followed boundary closes on itself
(:mod:`planner.state_scan_route`). Each scan point
(and the surfaces the scan completion joins between beams) marks its cell occupied; every
other cell, seen free or never seen, is free, so the route is optimistic where the scan is
blind, as a bug algorithm's straight line to the goal is. The route keeps the robot's motion
model (turns in place, reconfigurations in place where the sweep has room, straight drives)
and d_s to the points; each of its moves is checked again against the scan of the decision
that executes it, so a route through space the scan did not see is given up (and planned
again from the new scan) before it breaks d_s.

No route in the scan is the strongest "no way on" the reactive method can state: from here,
with what it sees, no motion of the robot reaches the goal.
"""

from __future__ import annotations

import math

import numpy as np

from planner.oracle import Oracle, OraclePath

ROUTE_RESOLUTION_M = 0.05
"""Cell size of the scan grid, m: a T of 1.08 m in a 1.46 m doorway keeps 0.09 m each side
after d_s, so cells must be well under that."""

ROUTE_LATTICE_M = 0.1
"""Spacing of the route's lattice points, m (two cells)."""

ROUTE_HEADINGS = 32
"""Heading bins of the route's lattice (11.25 deg): lining a body up with a doorway needs
them."""

SWEEP_SLACK_FRACTION = 0.5
"""A route's change of shape keeps d_s plus this many cells to the occupied cells' squares,
so d_s plus that to every point in them: the executor makes the change where the robot
stands, up to half a cell off the lattice point after the last drive's end adjustment, and
checks there that the envelope keeps d_s to the points. With the drives' margin (d_s less
half a cell) the lattice planned changes the check refused, at the same point route after
route (generated buildings 3007 and 3018, 20-30 routes each)."""

RELAXED_CELLS = math.sqrt(2.0)
"""A relaxed route keeps d_s less this many cells (a cell's diagonal, the farthest a point
can lie from the corner of its cell's square nearest the robot) to the squares: a scan
point anywhere in its cell then cannot hide a pose that keeps d_s to the points. The
strict route's margin (d_s less half a cell) missed doorways the robot passes with d_s to
spare, and "the scan holds no route" then ended runs whose goal the oracle reaches."""

ROUTE_PAD_M = 1.5
"""The grid reaches at least this far beyond the scan points, the robot and the goal, m
(and as far as :func:`route_pad_m` asks for the route's shapes)."""


def route_pad_m(catalogue, shapes, safe_distance_m: float) -> float:
    """How far the scan grid reaches beyond what it holds, m: at least ``ROUTE_PAD_M``, and
    room for the largest of ``shapes`` to turn a full circle keeping ``safe_distance_m``
    just beyond the last point it saw, 2 (bounding radius + d_s), rounded up to whole
    lattice spacings beyond ``ROUTE_PAD_M``. Cells beyond the grid
    count as occupied, so a smaller pad closes the unseen space the route is meant to
    take as free: from inside a pocket the 2.56 m narrow shape could leave through the
    gap but not turn beyond it, and "the scan holds no route" ended runs as
    `unreachable` whose goal lay round the pocket."""
    reach = max(catalogue[n].bounding_radius_m for n in shapes)
    more = 2.0 * (reach + safe_distance_m) - ROUTE_PAD_M
    if more <= 0:
        return ROUTE_PAD_M
    # whole lattice spacings more: the grid's cells and lattice points stay where they were
    # relative to the points (a tight start manoeuvre found at one alignment may not be at
    # another)
    return ROUTE_PAD_M + ROUTE_LATTICE_M * math.ceil(more / ROUTE_LATTICE_M - 1e-9)


def scan_grid(points: np.ndarray, q, goal, resolution_m: float = ROUTE_RESOLUTION_M,
              pad_m: float = ROUTE_PAD_M) -> tuple[np.ndarray, tuple[float, float]]:
    """Occupancy grid (True = a scan point in the cell) covering the points, q and the goal
    with ``pad_m`` around them; returns (grid[ny, nx], origin_xy)."""
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    every = np.vstack([pts, np.asarray(q, dtype=float)[None, :2],
                       np.asarray(goal, dtype=float)[None, :2]])
    lo = every.min(axis=0) - pad_m
    hi = every.max(axis=0) + pad_m
    shape = np.ceil((hi - lo) / resolution_m).astype(int) + 1
    grid = np.zeros((int(shape[1]), int(shape[0])), dtype=bool)
    if len(pts):
        ij = np.floor((pts - lo) / resolution_m).astype(int)
        grid[ij[:, 1], ij[:, 0]] = True
    return grid, (float(lo[0]), float(lo[1]))


def plan_scan_route(points: np.ndarray, pose, configuration: str, goal, catalogue,
                    shapes, safe_distance_m: float, goal_tolerance_m: float,
                    resolution_m: float = ROUTE_RESOLUTION_M,
                    relaxed: bool = False) -> OraclePath | None:
    """The cheapest route of the robot from ``pose`` (x, y, heading) in ``configuration`` to
    ``goal`` through the free cells of the scan grid, using the shapes ``shapes`` (which
    must include ``configuration``); None when there is none.

    The lattice keeps ``safe_distance_m`` less half a cell to the occupied cells' squares,
    as the oracle does: at least that, and ``safe_distance_m`` on average, to the points in
    them (the executor adjusts each move's end by up to a cell to keep d_s itself). A change
    of shape, which the executor cannot move, keeps d_s plus half a cell to the squares
    (:data:`SWEEP_SLACK_FRACTION`).

    ``relaxed``: the drives and turns keep d_s less a cell's diagonal to the squares instead
    (:data:`RELAXED_CELLS`), so no pose that keeps d_s to the points themselves is lost to
    the squares; the executor's own check still keeps d_s."""
    grid, origin = scan_grid(points, pose[:2], goal, resolution_m,
                             route_pad_m(catalogue, [configuration, *shapes], safe_distance_m))
    names = list(dict.fromkeys([configuration, *shapes]))
    # the oracle keeps its safe distance less half a cell to the squares
    keep = safe_distance_m - (RELAXED_CELLS - 0.5) * resolution_m if relaxed else \
        safe_distance_m
    oracle = Oracle(grid, origin, resolution_m, catalogue,
                    safe_distance_m=keep,
                    sweep_margin_m=safe_distance_m + SWEEP_SLACK_FRACTION * resolution_m,
                    configurations=names, headings=ROUTE_HEADINGS,
                    goal_tolerance_m=goal_tolerance_m, lattice_m=ROUTE_LATTICE_M,
                    goal_directed=True, tight_start=True)
    return oracle.plan(tuple(float(v) for v in pose[:3]), tuple(float(v) for v in goal[:2]),
                       configuration, names)

