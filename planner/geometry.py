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
    if isinstance(angle, (float, int)):
        wrapped = math.fmod(angle + math.pi, 2.0 * math.pi)
        if wrapped < 0:
            wrapped += 2.0 * math.pi
        wrapped -= math.pi
        return math.pi if wrapped == -math.pi else float(wrapped)
    wrapped = np.asarray(angle, dtype=float) + np.pi  # a new array: changed in place below
    np.mod(wrapped, 2.0 * np.pi, out=wrapped)
    wrapped -= np.pi
    wrapped[wrapped == -np.pi] = np.pi
    return float(wrapped) if wrapped.ndim == 0 else wrapped


def _is_scalar(value) -> bool:
    """Whether ``value`` is one number (``np.ndim(value) == 0``, cheaper for the usual types)."""
    if isinstance(value, (float, int)):
        return True
    if isinstance(value, np.ndarray):
        return value.ndim == 0
    return np.ndim(value) == 0


def body_heading(motion_heading, current_heading):
    """The robot drives forwards or backwards along its axis, whichever needs the smaller turn:
    returns (body heading rad, signed turn rad, +1 forwards / -1 backwards), scalars or arrays.
    """
    if _is_scalar(motion_heading) and _is_scalar(current_heading):  # plain floats
        m, h = float(motion_heading), float(current_heading)
        fwd, rev = wrap_angle(m - h), wrap_angle(m + math.pi - h)
        forwards = abs(fwd) <= abs(rev)
        turn = fwd if forwards else rev
        return wrap_angle(h + turn), turn, 1.0 if forwards else -1.0
    motion = np.asarray(motion_heading, dtype=float)
    fwd = wrap_angle(motion - current_heading)
    rev = wrap_angle(motion + np.pi - current_heading)
    forwards = np.abs(fwd) <= np.abs(rev)
    turn = np.where(forwards, fwd, rev)
    body = wrap_angle(current_heading + turn)
    direction = np.where(forwards, 1.0, -1.0)
    if motion.ndim == 0:
        return float(body), float(turn), float(direction)
    return body, turn, direction


def as_complex(xy) -> np.ndarray:
    """Points (N, 2) m as complex numbers x + iy, (N,) (a view when the array is contiguous)."""
    xy = np.ascontiguousarray(xy, dtype=float).reshape(-1, 2)
    return xy.view(np.complex128)[:, 0]


def _z(points) -> np.ndarray:
    """The points given as an array or a :class:`PointView`, as x + iy, (N,)."""
    return points.z if isinstance(points, PointView) else as_complex(points)


def rotations(headings) -> np.ndarray:
    """e^{-i heading}, (K,): multiplying by it turns world directions into a pose's frame."""
    return np.exp(-1j * np.asarray(headings, dtype=float).reshape(-1))


def placed(z: np.ndarray, positions, headings) -> np.ndarray:
    """Points (complex, (N,)) in the frames of K poses: x_local + i y_local, (K, N) m.

    One multiplication per element, (p - x_k) e^{-i heading_k}, so a pose's row is the same
    whichever other poses or points are computed with it."""
    return (z[None, :] - as_complex(positions)[:, None]) * rotations(headings)[:, None]


def to_local(points: np.ndarray, positions: np.ndarray, headings: np.ndarray) -> tuple:
    """Points (N, 2) in the frames of K poses: returns (x_local, y_local), each (K, N), m."""
    local = placed(_z(points), positions, headings)
    return local.real, local.imag


def box_excess(local: np.ndarray, footprint: Footprint, extend_back_m=None) -> tuple:
    """Per-axis excesses (qx, qy) = (|x - cx| - hx, |y - cy| - hy) of local points over the
    footprint's rectangle (centre (cx, cy) = its offset), each shaped like ``local``.

    ``extend_back_m`` (scalar, or one value per pose: shaped like ``local`` without its last
    axis, or with more leading axes for several at once, m) lengthens the rectangle
    backwards by that much (forwards when negative): the area swept driving straight to the
    pose from that far behind."""
    hx, hy = footprint.half_extent_m
    ox, oy = footprint.offset_m
    if extend_back_m is not None and (not _is_scalar(extend_back_m) or extend_back_m != 0.0):
        back = np.asarray(extend_back_m, dtype=float)
        if back.ndim:
            back = back[..., None]  # one value per pose (row), over the points
        ox, hx = ox - 0.5 * back, hx + 0.5 * np.abs(back)
    return excess(local, ox, oy, hx, hy)


def excess(local: np.ndarray, cx, cy, hx, hy) -> tuple:
    """(|x - cx| - hx, |y - cy| - hy) for local points x + iy and rectangles of centre
    (cx, cy) and half extents (hx, hy) (scalars, or arrays broadcasting against ``local``:
    several rectangles at once)."""
    xl, yl = local.real, local.imag
    qx = np.abs(xl - cx) if not _is_scalar(cx) or cx else np.abs(xl)
    qx -= hx
    qy = np.abs(yl - cy) if not _is_scalar(cy) or cy else np.abs(yl)
    qy -= hy
    return qx, qy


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


def min_box_distance(qx: np.ndarray, qy: np.ndarray, where: np.ndarray | None = None
                     ) -> np.ndarray:
    """The smallest signed distance along the last axis, from the excesses of
    :func:`box_excess` (not overwritten); ``where`` (bool, same shape) keeps only some
    points (inf when a row keeps none).

    Exactly the minimum of :func:`_signed_box_distance`'s table, computed without it: outside
    a box the distance is the square root of the squared excesses, and the square root is
    monotonic, so only the smallest sum per row is rooted; a row whose smallest sum is 0 has
    a point inside (or on) the box and takes the largest-excess rule there."""
    d2 = np.maximum(qx, 0.0)
    d2 *= d2
    e2 = np.maximum(qy, 0.0)
    e2 *= e2
    d2 += e2
    if where is not None:
        d2[~where] = np.inf
    d2 = np.minimum.reduce(d2, axis=-1, initial=np.inf)
    out = np.sqrt(d2)
    touching = d2 == 0.0
    if np.count_nonzero(touching):
        inside = np.maximum(qx, qy)
        if where is not None:
            inside[~where] = np.inf
        out[touching] = np.minimum(np.minimum.reduce(inside, axis=-1)[touching], 0.0)
    return out


def local_distance(points, positions, headings, footprint, extend_back_m=0.0):
    """(signed distance table (K, N), local y table (K, N)) of
    :func:`rectangle_signed_distance`, sharing one frame change."""
    local = placed(_z(points), positions, headings)
    qx, qy = box_excess(local, footprint, extend_back_m)
    return _signed_box_distance(qx, qy), local.imag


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
    return local_distance(points, positions, headings, footprint, extend_back_m)[0]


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
    if len(points) == 0:
        return np.full(len(positions), np.inf)
    if metric == "ray":
        return rectangle_ray_distance(points, positions, headings, footprint).min(axis=1)
    local = placed(_z(points), positions, headings)
    return min_box_distance(*box_excess(local, footprint))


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
        left = np.where(yl > footprint.offset_m[1], table, np.inf).min(axis=1)
        right = np.where(yl <= footprint.offset_m[1], table, np.inf).min(axis=1)
        return left, right
    local = placed(_z(points), positions, headings)
    return sides_from_local(local, footprint)


def sides_from_local(local: np.ndarray, footprint: Footprint) -> tuple[np.ndarray, np.ndarray]:
    """(d_XL(1), d_XR(1)) of :func:`side_clearances` from the points' local frames."""
    qx, qy = box_excess(local, footprint)
    left_side = local.imag > footprint.offset_m[1]
    return (min_box_distance(qx, qy, left_side), min_box_distance(qx, qy, ~left_side))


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


class PointView:
    """The obstacle points p_j of one decision, seen from q_{i-1} (``origin``).

    Sorted by distance to q_{i-1}, so that "the points within r of q_{i-1}" -- every exact
    pruning of the checks -- is a prefix of the arrays, and also held as complex numbers
    x + iy (a change of frame is one multiplication, :func:`placed`). The checks of one
    decision share it, and with it what they compute at q_{i-1} (the in-place turn's
    clearances, :meth:`turn_clearances`).

    Attributes:
        points: (N, 2) m, nearest first. dist: |p_j - q_{i-1}|, (N,) m, ascending.
        z: the points as x + iy, (N,). origin: q_{i-1}, (2,) m.
    """

    def __init__(self, points, origin) -> None:
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        ox, oy = float(origin[0]), float(origin[1])
        dx = pts[:, 0] - ox
        dy = pts[:, 1] - oy
        dist = np.sqrt(dx * dx + dy * dy)
        order = np.argsort(dist, kind="stable")
        self.points = pts[order]
        self.dist = dist[order]
        self.z = self.points.view(np.complex128)[:, 0]
        self.origin = np.array([ox, oy])
        self._turns: dict = {}

    @classmethod
    def of(cls, points, origin) -> PointView:
        """``points`` as a view from ``origin`` (itself when it is one from there)."""
        if isinstance(points, PointView) and points.origin[0] == origin[0] and \
                points.origin[1] == origin[1]:
            return points
        if isinstance(points, PointView):
            points = points.points
        return cls(points, origin)

    def __len__(self) -> int:
        return len(self.dist)

    def within(self, radius: float) -> int:
        """How many points lie within ``radius`` of q_{i-1} (they are the first ones)."""
        return int(self.dist.searchsorted(radius, side="right"))

    def turn_reach(self, footprint: Footprint, heading: float, step: float, n_neg: int,
                   n_pos: int, n_points: int, limit: float) -> tuple[np.ndarray, np.ndarray]:
        """For ``footprint`` at q_{i-1} turned to heading + k step: whether every sample from
        k = 0 to k = j keeps a clearance > ``limit`` to the first ``n_points`` points, for
        j = 0, 1, .. (turning left, at least n_pos entries) and j = 0, -1, .. (right, at least
        n_neg entries), bool arrays.

        The clearances are kept for the decision: the candidates' turns, the eq. (7) tries
        and the narrow shapes' turns sample the same headings."""
        key = (footprint, heading, step)
        hit = self._turns.get(key)
        if hit is None or hit[0] < n_points or hit[1] < n_neg or hit[2] < n_pos:
            if hit is not None:  # compute the union of both ranges
                n_points, n_neg, n_pos = (max(n_points, hit[0]), max(n_neg, hit[1]),
                                          max(n_pos, hit[2]))
            offsets = np.arange(-n_neg, n_pos + 1) * step
            local = placed(self.z[:n_points], self.origin, heading + offsets)
            hit = (n_points, n_neg, n_pos, min_box_distance(*box_excess(local, footprint)), {})
            self._turns[key] = hit
        reach = hit[4].get(limit)
        if reach is None:
            clear = hit[3] > limit
            reach = (np.logical_and.accumulate(clear[hit[1]:]),  # offsets 0, +step, ...
                     np.logical_and.accumulate(clear[hit[1]::-1]))  # offsets 0, -step, ...
            hit[4][limit] = reach
        return reach


class Placement:
    """K poses and the points of a :class:`PointView` in their frames, computed once.

    :meth:`local` gives the first n points' local coordinates (x + iy, (K, n)); asking for
    more points than before computes the table again for them (the values of the earlier
    ones do not change: each element is one subtraction and one multiplication)."""

    def __init__(self, view: PointView, positions, headings) -> None:
        self.view = view
        self.positions = np.atleast_2d(np.asarray(positions, dtype=float))
        self.headings = np.atleast_1d(np.asarray(headings, dtype=float))
        self._local = None
        self._parent: tuple[Placement, np.ndarray] | None = None

    def __len__(self) -> int:
        return len(self.positions)

    def local(self, n_points: int) -> np.ndarray:
        """(K, n_points) complex: the first ``n_points`` view points in the poses' frames."""
        if self._local is None or self._local.shape[1] < n_points:
            if self._parent is not None:
                parent, rows = self._parent
                self._local = parent.local(n_points)[rows]
            else:
                self._local = placed(self.view.z[:n_points], self.positions, self.headings)
        return self._local[:, :n_points]

    def subset(self, rows: np.ndarray) -> Placement:
        """The placement of some of the poses, sharing this one's tables."""
        sub = Placement(self.view, self.positions[rows], self.headings[rows])
        sub._parent = (self, rows)
        return sub


SMALL_TURN_RAD = math.radians(5.0)
"""Turns up to this are steering corrections: they keep only the sampling tolerance, not the
turn clearance (the drift of a turn in place grows with the turn)."""


def turn_is_clear(
    points: np.ndarray | PointView,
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
        points: (N, 2) m or a :class:`PointView`. position: (2,) m. heading: rad.
        turns: signed turns (short way), (K,), rad.
        footprint: the rectangle turning. tolerance_m: m.

    Returns:
        (K,) bool.
    """
    turns = np.atleast_1d(np.asarray(turns, dtype=float))
    view = PointView.of(points, position)
    radius = footprint.bounding_radius_m
    need = clearance_m + tolerance_m
    n_near = view.within(radius + need + 1e-9)  # farther points keep more than ``need``
    if n_near == 0:
        return np.ones(len(turns), dtype=bool)
    step = max(2.0 * tolerance_m / radius, 1e-3)
    n_side = int(math.ceil(math.pi / step))
    heading = float(heading)
    if len(turns) == 1:  # one turn (the eq. (7) try): in plain floats
        t = float(turns[0])
        i = min(math.ceil(abs(t) / step), n_side)
        limit = tolerance_m if abs(t) <= SMALL_TURN_RAD else need
        left, right = view.turn_reach(footprint, heading, step, 0 if t >= 0 else i,
                                      i if t >= 0 else 0, n_near, limit)
        return np.array([left[i] if t >= 0 else right[i]])
    size = np.abs(turns)
    idx = np.minimum(np.ceil(size / step).astype(int), n_side)
    leftwards = turns >= 0
    n_pos = int(idx[leftwards].max(initial=0))
    n_neg = int(idx[~leftwards].max(initial=0))
    out = np.empty(len(turns), dtype=bool)
    small = size <= SMALL_TURN_RAD
    for mask, limit in ((small, tolerance_m), (~small, need)):
        if not mask.any():
            continue
        left, right = view.turn_reach(footprint, heading, step, n_neg, n_pos, n_near, limit)
        i = idx[mask]
        out[mask] = np.where(leftwards[mask], left[np.minimum(i, len(left) - 1)],
                             right[np.minimum(i, len(right) - 1)])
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
