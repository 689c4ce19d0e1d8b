"""Vectorised planar geometry of the footprint rectangles and obstacle points.

Conventions: poses are (x m, y m, heading rad); a footprint placed at a pose has its centre at
``(x, y) + Rot(heading) @ offset`` and its length along the heading. Arrays of K poses and N
points give (K, N) distance tables.
"""

from __future__ import annotations

import math

import numpy as np

from planner.footprint import Footprint


def wrap_angle(angle):
    """Wrap an angle (rad, scalar or array) to (-pi, pi]."""
    if isinstance(angle, float | int):
        wrapped = math.fmod(angle + math.pi, 2.0 * math.pi)
        if wrapped < 0:
            wrapped += 2.0 * math.pi
        wrapped -= math.pi
        return math.pi if wrapped == -math.pi else float(wrapped)
    wrapped = np.mod(np.asarray(angle, dtype=float) + np.pi, 2.0 * np.pi) - np.pi
    wrapped = np.where(wrapped == -np.pi, np.pi, wrapped)
    return float(wrapped) if np.ndim(wrapped) == 0 else wrapped


def body_heading(motion_heading, current_heading):
    """The robot drives forwards or backwards along its axis, whichever needs the smaller turn:
    returns (body heading rad, signed turn rad, +1 forwards / -1 backwards), scalars or arrays.
    """
    motion = np.asarray(motion_heading, dtype=float)
    fwd = wrap_angle(motion - current_heading)
    rev = wrap_angle(motion + np.pi - current_heading)
    forwards = np.abs(fwd) <= np.abs(rev)
    turn = np.where(forwards, fwd, rev)
    body = wrap_angle(current_heading + turn)
    direction = np.where(forwards, 1.0, -1.0)
    if np.ndim(motion) == 0:
        return float(body), float(turn), float(direction)
    return body, turn, direction


def to_local(points: np.ndarray, positions: np.ndarray, headings: np.ndarray) -> tuple:
    """Points (N, 2) in the frames of K poses: returns (x_local, y_local), each (K, N), m."""
    positions = np.atleast_2d(positions)
    headings = np.atleast_1d(headings)
    dx = points[None, :, 0] - positions[:, 0:1]
    dy = points[None, :, 1] - positions[:, 1:2]
    c = np.cos(headings)[:, None]
    s = np.sin(headings)[:, None]
    return c * dx + s * dy, -s * dx + c * dy


def _signed_box_distance(qx: np.ndarray, qy: np.ndarray) -> np.ndarray:
    """Signed distance to a box from the per-axis excesses ``qx = |x| - hx``,
    ``qy = |y| - hy`` (any equal shapes; both are overwritten): Euclidean outside, the
    largest (negative) excess inside."""
    inside = np.minimum(np.maximum(qx, qy), 0.0)
    np.maximum(qx, 0.0, out=qx)
    np.maximum(qy, 0.0, out=qy)
    np.multiply(qx, qx, out=qx)
    np.multiply(qy, qy, out=qy)
    qx += qy
    out = np.sqrt(qx, out=qx)  # (sqrt of squares: several times faster than hypot)
    out += inside
    return out


def _local_distance(points, positions, headings, footprint, extend_back_m=0.0):
    """(signed distance table (K, N), local y table (K, N)) of
    :func:`rectangle_signed_distance`, sharing one frame change (one matrix product)."""
    positions = np.asarray(positions, dtype=float)
    if positions.ndim == 1:
        positions = positions[None, :]
    headings = np.asarray(headings, dtype=float).reshape(-1)
    k = max(len(headings), len(positions))
    c = np.cos(headings)
    s = np.sin(headings)
    if len(c) != k:
        c, s = np.full(k, c[0]), np.full(k, s[0])
    px, py = positions[:, 0], positions[:, 1]
    rot = np.empty((2 * k, 2))
    rot[:k, 0], rot[:k, 1] = c, s  # x_local = c dx + s dy
    rot[k:, 0], rot[k:, 1] = -s, c  # y_local = -s dx + c dy
    local = rot @ points.T  # (2K, N), before removing the positions
    hx, hy = footprint.half_extent_m
    ox, oy = footprint.offset_m
    cx = c * px + s * py + ox
    if np.ndim(extend_back_m) == 0 and float(extend_back_m) == 0.0:
        ex = hx
    else:
        back = np.asarray(extend_back_m, dtype=float)
        cx = cx - 0.5 * back
        ex = (hx + 0.5 * np.abs(back)) * np.ones(k)
        ex = ex[:, None]
    qx = np.abs(local[:k] - cx[:, None])
    qx -= ex
    yl = local[k:]
    yl -= (c * py - s * px)[:, None]
    qy = np.abs(yl - oy)
    qy -= hy
    return _signed_box_distance(qx, qy), yl


def local_frames(points: np.ndarray, positions: np.ndarray, headings: np.ndarray) -> tuple:
    """(x_local, y_local), each (K, N): the points in the frames of K poses (one product)."""
    positions = np.atleast_2d(positions)
    headings = np.atleast_1d(headings)
    k = max(len(headings), len(positions))
    positions = np.broadcast_to(positions, (k, 2))
    c = np.cos(np.broadcast_to(headings, (k,)))
    s = np.sin(np.broadcast_to(headings, (k,)))
    xl = np.outer(c, points[:, 0])
    xl += np.outer(s, points[:, 1])
    xl -= (c * positions[:, 0] + s * positions[:, 1])[:, None]
    yl = np.outer(c, points[:, 1])
    yl -= np.outer(s, points[:, 0])
    yl -= (c * positions[:, 1] - s * positions[:, 0])[:, None]
    return xl, yl


def distance_from_local(xl: np.ndarray, yl: np.ndarray, footprint: Footprint) -> np.ndarray:
    """The signed distance table of :func:`rectangle_signed_distance` from local frames."""
    hx, hy = footprint.half_extent_m
    ox, oy = footprint.offset_m
    qx = np.abs(xl - ox)
    qx -= hx
    qy = np.abs(yl - oy)
    qy -= hy
    return _signed_box_distance(qx, qy)


def rectangle_signed_distance(
    points: np.ndarray,
    positions: np.ndarray,
    headings: np.ndarray,
    footprint: Footprint,
    extend_back_m: np.ndarray | float = 0.0,
) -> np.ndarray:
    """Signed Euclidean distance from each point to each placed rectangle.

    Args:
        points: obstacle points, (N, 2), m.
        positions: reference points of K poses, (K, 2), m.
        headings: headings of the K poses, (K,), rad.
        footprint: the rectangle.
        extend_back_m: lengthen each rectangle backwards by this, (K,) or scalar, m (the area
            swept when the robot drives straight to the pose from that far behind); a negative
            value lengthens it forwards (the robot reversed into the pose).

    Returns:
        (K, N) distances, m: positive outside the rectangle, negative inside.
    """
    return _local_distance(points, positions, headings, footprint, extend_back_m)[0]


def rectangle_ray_distance(
    points: np.ndarray, positions: np.ndarray, headings: np.ndarray, footprint: Footprint
) -> np.ndarray:
    """The paper's d_Xk(j) = |r_j - p_j| (eq. 4), r_j where segment x_i(k) p_j leaves R_X.

    Same arguments as :func:`rectangle_signed_distance`; returns (K, N), m, negative for a
    point inside the rectangle. Never smaller than the Euclidean distance.
    """
    xl, yl = to_local(points, positions, headings)
    hx, hy = footprint.half_extent_m
    ox, oy = footprint.offset_m
    # ray from the reference point (local origin) towards each point
    norm = np.hypot(xl, yl)
    with np.errstate(divide="ignore", invalid="ignore"):
        tx = np.where(xl > 0, (ox + hx) / xl, np.where(xl < 0, (ox - hx) / xl, np.inf))
        ty = np.where(yl > 0, (oy + hy) / yl, np.where(yl < 0, (oy - hy) / yl, np.inf))
    t_exit = np.minimum(tx, ty)
    return (1.0 - t_exit) * norm  # eq. (4)


def footprint_clearance(
    points: np.ndarray,
    positions: np.ndarray,
    headings: np.ndarray,
    footprint: Footprint,
    metric: str = "euclidean",
) -> np.ndarray:
    """D_k = d_Xk(1) (eq. 4): the smallest distance of any point to each placed rectangle.

    Returns (K,), m; ``inf`` when there are no points.
    """
    positions = np.atleast_2d(np.asarray(positions, dtype=float))
    headings = np.atleast_1d(np.asarray(headings, dtype=float))
    if len(points) == 0:
        return np.full(len(positions), np.inf)
    if metric == "ray":
        table = rectangle_ray_distance(points, positions, headings, footprint)
    else:
        table = rectangle_signed_distance(points, positions, headings, footprint)
    return table.min(axis=1)


def side_clearances(
    points: np.ndarray,
    positions: np.ndarray,
    headings: np.ndarray,
    footprint: Footprint,
    metric: str = "euclidean",
) -> tuple[np.ndarray, np.ndarray]:
    """(d_XLk(1), d_XRk(1)): clearance to the points left (y > 0) and right of each pose.

    Returns two (K,) arrays, m (``inf`` for a side without points).
    """
    positions = np.atleast_2d(np.asarray(positions, dtype=float))
    headings = np.atleast_1d(np.asarray(headings, dtype=float))
    k = len(positions)
    if len(points) == 0:
        return np.full(k, np.inf), np.full(k, np.inf)
    if metric == "ray":
        table = rectangle_ray_distance(points, positions, headings, footprint)
        _, yl = to_local(points, positions, headings)
    else:
        table, yl = _local_distance(points, positions, headings, footprint)
    left = np.where(yl > footprint.offset_m[1], table, np.inf).min(axis=1)
    right = np.where(yl <= footprint.offset_m[1], table, np.inf).min(axis=1)
    return left, right


def points_in_region(
    points: np.ndarray,
    positions: np.ndarray,
    headings: np.ndarray,
    length_m: float,
    width_m: float,
) -> np.ndarray:
    """Whether any point lies in the region A_d ahead of each pose (eq. 8).

    The region starts at the reference point and reaches ``length_m`` forward, ``width_m``
    wide, centred on the heading. Returns (K,) bool.
    """
    positions = np.atleast_2d(np.asarray(positions, dtype=float))
    headings = np.atleast_1d(np.asarray(headings, dtype=float))
    if len(points) == 0:
        return np.zeros(len(positions), dtype=bool)
    xl, yl = to_local(points, positions, headings)
    inside = (xl >= 0.0) & (xl <= length_m) & (np.abs(yl) <= 0.5 * width_m)
    return inside.any(axis=1)


SMALL_TURN_RAD = math.radians(5.0)
"""Turns up to this are steering corrections: they keep only the sampling tolerance, not the
turn clearance (the drift of a turn in place grows with the turn)."""


def turn_is_clear(
    points: np.ndarray,
    position: np.ndarray,
    heading: float,
    turns: np.ndarray,
    footprint: Footprint,
    tolerance_m: float,
    clearance_m: float = 0.0,
) -> np.ndarray:
    """Whether turning in place from ``heading`` by each of ``turns`` keeps off every point
    by more than ``clearance_m``.

    The turn is sampled so that no part of the rectangle moves more than ``2 * tolerance_m``
    between samples, and each sample needs a clearance > ``clearance_m + tolerance_m``: then
    the clearance stays above ``clearance_m`` between samples too; turns up to
    ``SMALL_TURN_RAD`` need only > ``tolerance_m``. Only the headings up to
    the largest requested turn on each side are evaluated.

    Args:
        points: (N, 2) m. position: (2,) m. heading: rad.
        turns: signed turns (short way), (K,), rad.
        footprint: the rectangle turning. tolerance_m: m.

    Returns:
        (K,) bool.
    """
    turns = np.atleast_1d(np.asarray(turns, dtype=float))
    if len(points) == 0:
        return np.ones(len(turns), dtype=bool)
    radius = footprint.bounding_radius_m
    need = clearance_m + tolerance_m
    dx = points[:, 0] - position[0]
    dy = points[:, 1] - position[1]
    near = points[dx * dx + dy * dy <= (radius + need + 1e-9) ** 2]
    if len(near) == 0:
        return np.ones(len(turns), dtype=bool)
    step = max(2.0 * tolerance_m / radius, 1e-3)
    n_side = int(math.ceil(math.pi / step))
    idx = np.minimum(np.ceil(np.abs(turns) / step).astype(int), n_side)
    n_pos = int(idx[turns >= 0].max(initial=0))
    n_neg = int(idx[turns < 0].max(initial=0))
    offsets = np.arange(-n_neg, n_pos + 1) * step
    clearance = footprint_clearance(
        near, np.repeat(np.asarray(position, dtype=float)[None, :], len(offsets), axis=0),
        heading + offsets, footprint,
    )
    out = np.empty(len(turns), dtype=bool)
    small = np.abs(turns) <= SMALL_TURN_RAD
    for mask, limit in ((small, tolerance_m), (~small, need)):
        if not mask.any():
            continue
        clear = clearance > limit
        pos_ok = np.cumprod(clear[n_neg:]).astype(bool)  # offsets 0, +step, ...
        neg_ok = np.cumprod(clear[n_neg::-1]).astype(bool)  # offsets 0, -step, ...
        t, i = turns[mask], idx[mask]
        out[mask] = np.where(t >= 0, pos_ok[np.minimum(i, n_pos)], neg_ok[np.minimum(i, n_neg)])
    return out


def rectangle_corners(position, heading: float, footprint: Footprint,
                      extend_back_m: float = 0.0) -> np.ndarray:
    """Corners of the placed rectangle, counter-clockwise, (4, 2), m."""
    hx, hy = footprint.half_extent_m
    ox, oy = footprint.offset_m
    hx = hx + 0.5 * abs(extend_back_m)
    ox = ox - 0.5 * extend_back_m
    local = np.array([[ox + hx, oy + hy], [ox - hx, oy + hy], [ox - hx, oy - hy],
                      [ox + hx, oy - hy]])
    c, s = math.cos(heading), math.sin(heading)
    rot = np.array([[c, -s], [s, c]])
    return local @ rot.T + np.asarray(position, dtype=float)[None, :2]
