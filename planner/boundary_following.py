"""Boundary Following (paper III.C): deadlock detection, the tracking distance, the choice.

Decisions made here where the paper is open (see planner/README.md):
- a *reversal* is a heading change |delta alpha_i| >= phi between successive moves; a
  deadlock is ``deadlock_reversals`` reversals within the last ``deadlock_window`` moves
  (default: one reversal, the paper's literal test);
- the followed side is chosen at the deadlock ("auto": the robot goes round on the side of the
  admissible direction closest to the goal bearing, keeping the obstacle on the other side) and
  kept: candidates whose nearest obstacle point lies on the wrong side are dropped unless no
  other candidate is left.
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np

from planner.footprint import Footprint
from planner.geometry import local_distance, wrap_angle
from planner.params import PlannerParams


class DeadlockDetector:
    """Counts reversals |delta alpha_i| >= phi over a sliding window of moves."""

    def __init__(self, params: PlannerParams) -> None:
        self.phi = params.deadlock_angle_rad
        self.needed = int(params.deadlock_reversals)
        self.window: deque[bool] = deque(maxlen=int(params.deadlock_window))

    def clear(self) -> None:
        """Forget the history (after a deadlock has been handled)."""
        self.window.clear()

    def would_deadlock(self, heading_change_rad: float) -> bool:
        """Whether adding this move's heading change would declare a deadlock (no update)."""
        reversal = abs(heading_change_rad) >= self.phi - 1e-12
        return reversal and sum(self.window) + 1 >= self.needed

    def push(self, heading_change_rad: float) -> bool:
        """Record one move's heading change delta alpha_i (rad); True on a deadlock."""
        dead = self.would_deadlock(heading_change_rad)
        self.window.append(abs(heading_change_rad) >= self.phi - 1e-12)
        return dead


def tracking_distance(previous_m: float, params: PlannerParams) -> float:
    """d_fo: keep d_ro(i-1) when it lies in [D_fo - xi, D_fo + xi], else D_fo (III.C), m."""
    lo = params.tracking_distance_m - params.tracking_tolerance_m
    hi = params.tracking_distance_m + params.tracking_tolerance_m
    if math.isfinite(previous_m) and lo <= previous_m <= hi:
        return float(previous_m)
    return float(params.tracking_distance_m)


def choose_side(turns_to_goal: np.ndarray, admissible: np.ndarray) -> str:
    """The "auto" side rule: find the admissible candidate heading closest to the goal bearing
    (``turns_to_goal`` = candidate heading minus goal bearing, rad); if it lies to the left
    the robot goes round leftwards with the boundary on its right ("right"), else "left"."""
    if not admissible.any():
        return "right"
    idx = np.flatnonzero(admissible)
    best = idx[np.argmin(np.abs(turns_to_goal[idx]))]
    return "right" if turns_to_goal[best] >= 0 else "left"


def nearest_point_side(points: np.ndarray, positions: np.ndarray, headings: np.ndarray,
                       footprint: Footprint) -> np.ndarray:
    """Lateral coordinate (local y, m) of the point nearest to each placed rectangle, (K,)."""
    if len(points) == 0:
        return np.zeros(len(positions))
    table, yl = local_distance(points, positions, headings, footprint)
    nearest = table.argmin(axis=1)
    return yl[np.arange(len(positions)), nearest] - footprint.offset_m[1]


def select_following(d_ro: np.ndarray, turns: np.ndarray, admissible: np.ndarray,
                     d_fo: float, phi_rad: float, tie_m: float,
                     side_ok: np.ndarray | None = None) -> int | None:
    """The boundary-following choice (III.C).

    Among admissible candidates with |delta alpha| <= phi (and on the followed side when
    ``side_ok`` is given and leaves any), minimise |d_ro(i)(k) - d_fo|; candidates within
    ``tie_m`` of the best are ties and the smallest |delta alpha| wins.

    Args:
        d_ro: clearance of each candidate, (K,) m. turns: delta alpha per candidate, (K,) rad.
        admissible: (K,) bool. d_fo: tracking distance, m. phi_rad: limit, rad.

    Returns:
        index of the chosen candidate, or None.
    """
    ok = admissible & (np.abs(turns) <= phi_rad + 1e-12)
    if side_ok is not None and (ok & side_ok).any():
        ok = ok & side_ok
    if not ok.any():
        return None
    idx = np.flatnonzero(ok)
    err = np.abs(np.where(np.isfinite(d_ro[idx]), d_ro[idx], 1e9) - d_fo)
    ties = idx[err <= err.min() + tie_m]
    return int(ties[np.argmin(np.abs(turns[ties]))])


def side_filter(side: str, lateral_m: np.ndarray, footprint: Footprint) -> np.ndarray:
    """Candidates keeping the boundary on ``side``: the nearest point is not beyond the
    rectangle's half width on the other side. (K,) bool."""
    hy = footprint.half_extent_m[1]
    if side == "right":
        return lateral_m <= hy
    return lateral_m >= -hy


def heading_change(new_heading: float, old_heading: float) -> float:
    """delta alpha_i, the signed change between successive motion headings, rad."""
    return float(wrap_angle(new_heading - old_heading))


def connected_boundary(points: np.ndarray, seeds: np.ndarray, link_m: float,
                       max_hops: int = 64) -> np.ndarray:
    """The points connected to the ``seeds`` (bool (N,)) through chains of points closer
    than ``link_m`` to each other (a gap narrower than ``link_m``, which the robot cannot
    pass, does not separate two boundaries). Returns (N,) bool."""
    reached = np.asarray(seeds, dtype=bool).copy()
    if len(points) == 0 or not reached.any():
        return reached
    frontier = reached.copy()
    l2 = link_m * link_m
    for _ in range(max_hops):
        src = points[frontier]
        rest = np.flatnonzero(~reached)
        if len(rest) == 0 or len(src) == 0:
            break
        d2 = np.square(points[rest, None, 0] - src[None, :, 0]) + \
            np.square(points[rest, None, 1] - src[None, :, 1])
        new = rest[(d2 <= l2).any(axis=1)]
        if len(new) == 0:
            break
        frontier = np.zeros_like(reached)
        frontier[new] = True
        reached[new] = True
    return reached


def tracked_boundary(points: np.ndarray, previous: np.ndarray | None, position: np.ndarray,
                     link_m: float, match_m: float, radius_m: float) -> np.ndarray:
    """The scan points of the boundary being followed, (M, 2) m.

    Only points within ``radius_m`` of the robot are considered. The boundary is seeded by
    the points within ``match_m`` of the ``previous`` tracked points (at the deadlock: the
    point nearest the robot) and grown by :func:`connected_boundary`; when none matches,
    it restarts from the nearest point."""
    if len(points) == 0:
        return points
    d2 = np.square(points[:, 0] - position[0]) + np.square(points[:, 1] - position[1])
    local = points[d2 <= radius_m * radius_m]
    if len(local) == 0:
        return local
    seeds = np.zeros(len(local), dtype=bool)
    if previous is not None and len(previous):
        near = np.square(local[:, None, 0] - previous[None, :, 0]) + \
            np.square(local[:, None, 1] - previous[None, :, 1])
        seeds = near.min(axis=1) <= match_m * match_m
    if not seeds.any():
        seeds[int(np.argmin(np.square(local[:, 0] - position[0])
                            + np.square(local[:, 1] - position[1])))] = True
    return local[connected_boundary(local, seeds, link_m)]


def followed_side_points(points: np.ndarray, position: np.ndarray, motion_rad: float,
                         side: str, half_width_m: float, radius_m: float) -> np.ndarray:
    """The local contour of the followed boundary, (M, 2) m: the scan points within
    ``radius_m`` of the robot that lie on the followed ``side`` of its motion line (or in
    the band of the body's ``half_width_m`` straight ahead and behind, where a wall the
    robot runs into is).

    The boundary is tracked where it is, beside the robot, instead of as a cluster of every
    point linked to it: in a room the cluster became the whole room, and the robot kept
    D_fo from whatever was nearest instead of from the wall it followed."""
    if len(points) == 0:
        return points
    rel = points - np.asarray(position, dtype=float)[None, :]
    d2 = np.square(rel[:, 0]) + np.square(rel[:, 1])
    lateral = -math.sin(motion_rad) * rel[:, 0] + math.cos(motion_rad) * rel[:, 1]
    on_side = lateral <= half_width_m if side == "right" else lateral >= -half_width_m
    return points[on_side & (d2 <= radius_m * radius_m)]


def select_contour(d_ro: np.ndarray, turns: np.ndarray, motion_change: np.ndarray,
                   admissible: np.ndarray, d_fo: float, params: PlannerParams, side: str,
                   limit_rad: float | None = None) -> int | None:
    """The boundary-following choice against the followed side's contour (III.C).

    The paper's rule first: among admissible candidates whose change of motion direction
    delta alpha is within ``limit_rad`` (default phi), minimise |d_ro(i)(k) - d_fo|, ties
    (within ``tracking_tie_m``) to the smallest |delta alpha|, then the smallest body turn.
    When no candidate keeps d_ro within D_fo +- xi because all are farther (the wall was
    lost round its end), the candidate whose motion turns most towards the followed side
    wins: that is how a wall follower goes round a wall end. (When all are closer, as in a
    doorway, the paper's rule keeps the one farthest from the followed side, the middle of
    the opening.)

    ``motion_change``: delta alpha, the candidate's motion direction minus the last one, rad
    (a robot that reverses along its axis turns its path by pi without turning its body, so
    the limit is on the path). ``turns``: the in-place turn of the body per candidate, rad.
    Returns the index, or None when no admissible candidate is within the limit."""
    limit = params.deadlock_angle_rad if limit_rad is None else limit_rad
    ok = admissible & (np.abs(motion_change) <= limit + 1e-12)
    if not ok.any():
        return None
    idx = np.flatnonzero(ok)
    err = np.abs(np.where(np.isfinite(d_ro[idx]), d_ro[idx], 1e9) - d_fo)
    best = idx[np.argmin(err)]
    if err.min() <= params.tracking_tolerance_m or d_ro[best] < d_fo:
        ties = idx[err <= err.min() + params.tracking_tie_m]
        order = np.lexsort((np.abs(turns[ties]), np.abs(motion_change[ties])))
        return int(ties[order[0]])
    toward = -motion_change[idx] if side == "right" else motion_change[idx]
    return int(idx[np.argmax(toward)])


def wall_end_side(points: np.ndarray, position: np.ndarray, goal: np.ndarray,
                  link_m: float, max_sweep_rad: float = math.pi) -> str | None:
    """The side to follow from the wall ends the scan shows (TangentBug's choice).

    From the scan point nearest the goal bearing, walk along the blocking contour in both
    angular directions, point to angularly adjacent point, while they are closer than
    ``link_m`` (a gap the robot cannot pass does not end the wall). Where a walk stops is a
    wall end E (an occluding edge or a passable gap); the robot heads for the end with the
    smaller |q - E| + |E - G|: towards the counter-clockwise end it keeps the boundary on its
    right ("right"), else "left". None when neither walk finds an end within
    ``max_sweep_rad`` (the contour surrounds the robot as far as the scan shows)."""
    if len(points) < 3:
        return None
    q = np.asarray(position, dtype=float)
    rel = points - q[None, :]
    bearing = np.arctan2(rel[:, 1], rel[:, 0])
    order = np.argsort(bearing)
    pts, bearing = points[order], bearing[order]
    to_goal = math.atan2(goal[1] - q[1], goal[0] - q[0])
    start = int(np.argmin(np.abs(wrap_angle(bearing - to_goal))))
    n = len(pts)
    costs = {}
    for name, step in (("right", 1), ("left", -1)):  # ccw walk -> boundary on the right
        i, swept, end = start, 0.0, None
        for _ in range(n - 1):
            j = (i + step) % n
            swept += abs(float(wrap_angle(bearing[j] - bearing[i])))
            if swept > max_sweep_rad:
                break
            if math.dist(pts[i], pts[j]) > link_m:
                end = pts[i]
                break
            i = j
        if end is not None:
            costs[name] = math.dist(q, end) + math.dist(end, goal)
    if not costs:
        return None
    return min(costs, key=costs.get)
