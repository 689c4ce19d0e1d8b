"""Accessibility to Narrow Space (paper III.B, eq. (8) and the reconfiguration constraint).

Generalised from T -> d to any catalogue: for a candidate the current shape X cannot take
because obstacles are closer than d_s on *both* sides (the environmental variation, EV), the
other shapes Y are tried in preference order (travelling first, then widest first); the first Y
that satisfies the constraint keeps the candidate with D_k = (d_YLk(1) + d_YRk(1)) / 2.
"""

from __future__ import annotations

import math

import numpy as np

from planner.footprint import Footprint, FootprintCatalogue
from planner.geometry import (
    Placement,
    PointView,
    excess,
    footprint_clearance,
    min_box_distance,
    placed,
    points_in_region,
    side_clearances,
    sides_from_local,
)
from planner.params import PlannerParams
from planner.reaching_goal import Candidates, motion_admissible

PRUNE_SLACK_M2 = 1e-9
"""Added to a squared distance bound before points beyond it are dropped as unable to
matter, m^2: far more than the rounding of the distances compared against it."""


def region_size(footprint: Footprint, params: PlannerParams) -> tuple[float, float]:
    """(l_A, b_A) of the region A_d ahead of the candidate (eq. 8), at the lower bounds:
    l_A = l_Y + d_s and b_A = b_Y, m."""
    return footprint.length_m + params.safe_distance_m, footprint.width_m  # eq. (8)


def both_sides_blocked(left_m: np.ndarray, right_m: np.ndarray,
                       params: PlannerParams) -> np.ndarray:
    """Line 1 of the constraint: d_XLk(1) < d_s and d_XRk(1) < d_s, (K,) bool (with the
    ``narrow_side_margin_m`` added to d_s on both sides)."""
    limit = params.safe_distance_m + params.narrow_side_margin_m
    return (left_m < limit) & (right_m < limit)


def shape_fits(points: np.ndarray, position: np.ndarray, heading: float,
               cand_positions: np.ndarray, cand_headings: np.ndarray, turns: np.ndarray,
               footprint: Footprint, params: PlannerParams,
               motion_headings: np.ndarray | None = None,
               reconfigure_from: Footprint | None = None,
               sweep: Footprint | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Line 2 of the constraint for a desired shape Y at each candidate.

    Y passes when d_YLk(1) + d_YRk(1) >= d_s and no point is in A_d (the paper), and -- so
    that the safety invariant holds -- each side keeps more than d_s and the whole motion
    (reconfigure at q_{i-1} from ``reconfigure_from``, turn, drive) is admissible.

    ``cand_headings`` are the body headings at the candidates; ``motion_headings`` (default
    the same) orient the region A_d ahead of them.

    Returns:
        (ok (K,) bool, D_k = (d_YLk(1) + d_YRk(1)) / 2 (K,) m).
    """
    ok, d_k, _ = _shape_fits(points, position, heading, cand_positions, cand_headings,
                             turns, footprint, params, motion_headings, reconfigure_from,
                             sweep)
    return ok, d_k


def _shape_fits(points, position, heading, cand_positions, cand_headings, turns, footprint,
                params, motion_headings=None, reconfigure_from=None, sweep=None,
                also_without_sweep=False):
    """:func:`shape_fits`, plus (with ``also_without_sweep``) the candidates that pass
    everything except the sweep envelope at q_{i-1} (else None). The motion check, the
    dearest part, is made only for candidates passing the cheap tests (both sides > d_s, the
    paper's sum, A_d free), which every admissible motion must pass anyway."""
    if motion_headings is None:
        motion_headings = cand_headings
    left, right = side_clearances(points, cand_positions, cand_headings, footprint,
                                  params.clearance_metric)
    paper_ok = left + right >= params.safe_distance_m
    pre = paper_ok & (np.minimum(left, right) > params.safe_distance_m)
    if pre.any():
        l_a, b_a = region_size(footprint, params)
        idx = np.flatnonzero(pre)
        pre[idx] = ~points_in_region(points, cand_positions[idx], motion_headings[idx],
                                     l_a, b_a)
    ok = np.zeros(len(pre), dtype=bool)
    idx = np.flatnonzero(pre)
    if len(idx):
        _, ok[idx] = motion_admissible(points, position, heading, cand_positions[idx],
                                       cand_headings[idx], turns[idx], footprint, params,
                                       reconfigure_from, sweep,
                                       clearance=np.minimum(left, right)[idx])
    no_sweep = None
    if also_without_sweep:
        no_sweep = ok.copy()
        rest = idx[~ok[idx]]
        if len(rest) and sweep is not None:
            _, no_sweep[rest] = motion_admissible(points, position, heading,
                                                  cand_positions[rest], cand_headings[rest],
                                                  turns[rest], footprint, params,
                                                  reconfigure_from, None,
                                                  clearance=np.minimum(left, right)[rest])
    with np.errstate(invalid="ignore"):
        d_k = 0.5 * (left + right)
    return ok, d_k, no_sweep


# narrow_space_options is longer than 80 lines on purpose: eq. (8) for every candidate and
# shape in one vectorised pass (sides, A_d, the change back), the decision's hot path.
def narrow_space_options(points: np.ndarray | PointView, position: np.ndarray, heading: float,
                         cand: Candidates, current: Footprint, admissible: np.ndarray,
                         catalogue: FootprintCatalogue, allowed: list[str],
                         params: PlannerParams, actual: str | None = None,
                         report_blocked: bool = False, sides=None,
                         frames: Placement | None = None):
    """For each candidate abolished for the current shape X with both sides blocked, the first
    shape Y (in ``allowed`` order) that passes the constraint. ``actual`` is the shape the
    robot is in (default ``current``); a Y different from it is a reconfiguration, and its
    sweep envelope (``catalogue.sweep(actual, Y)``) must keep >= d_s where it is made.

    Returns:
        (configuration name per candidate or "" (K,) object array, D_k (K,) m, nan if none);
        with ``report_blocked`` also a third (K,) object array: for candidates left without a
        shape, the first Y that passes everything except the sweep envelope at q_{i-1} (the
        gap fits but there is no room to reconfigure here), else "". ``sides``: the current
        shape's (d_XL, d_XR) at the candidates when the caller has them. ``frames``: the
        view's points in the candidates' frames (body headings), when the caller shares them.
    """
    k = len(cand.positions)
    names = np.full(k, "", dtype=object)
    blocked = np.full(k, "", dtype=object)
    d_k = np.full(k, np.nan)
    if not allowed:
        return (names, d_k, blocked) if report_blocked else (names, d_k)
    view = PointView.of(points, position)
    euclidean = params.clearance_metric == "euclidean" and len(view) > 0
    if euclidean and frames is None:
        frames = Placement(view, cand.positions, cand.body_headings)
    limit = params.safe_distance_m + params.narrow_side_margin_m
    reach = np.sqrt(np.square(cand.positions[:, 0] - position[0])
                    + np.square(cand.positions[:, 1] - position[1]))
    if sides is not None:  # (d_XL, d_XR) of ``current`` at the candidates, from the caller
        left, right = sides
    elif euclidean:
        # only the blocked-both-sides test needs them: points farther than R_X + the limit
        # from every candidate cannot make a side blocked
        n_side = view.within(float(reach.max()) + current.bounding_radius_m + limit + 1e-6)
        left, right = sides_from_local(frames.local(n_side), current)
    else:
        left, right = side_clearances(view, cand.positions, cand.body_headings, current,
                                      params.clearance_metric)
    todo = np.flatnonzero(~admissible & both_sides_blocked(left, right, params))  # line 1
    if len(todo) == 0:
        return (names, d_k, blocked) if report_blocked else (names, d_k)
    source = catalogue[actual] if actual is not None else current
    fps = [catalogue[name] for name in allowed]
    if euclidean:
        # the cheap tests for every shape at once; the motion check, the dearest part, only
        # where they pass (every admissible motion passes them anyway), shape by shape in
        # preference order for the candidates still without one
        fits, left_y, right_y = _line2_all_shapes(view, frames, cand, todo, fps, params,
                                                  float(reach[todo].max()))
        open_ = np.ones(len(todo), dtype=bool)
        for s in np.flatnonzero(fits.any(axis=1)):
            cols = np.flatnonzero(open_ & fits[s])
            if len(cols) == 0:
                continue
            name, fp = allowed[s], fps[s]
            change = source.name != name
            sweep = catalogue.sweep(source.name, name) \
                if change and hasattr(catalogue, "sweep") else None
            rows = todo[cols]
            d_min = np.minimum(left_y[s, cols], right_y[s, cols])
            _, ok = motion_admissible(view, position, heading, cand.positions[rows],
                                      cand.body_headings[rows], cand.turns[rows], fp, params,
                                      source if change else None, sweep, clearance=d_min,
                                      frames=frames.subset(rows))
            if report_blocked and change and sweep is not None and not ok.all():
                # fits the gap, but the envelope has no room at q_{i-1}
                rest = np.flatnonzero(~ok)
                _, ok2 = motion_admissible(view, position, heading, cand.positions[rows[rest]],
                                           cand.body_headings[rows[rest]],
                                           cand.turns[rows[rest]], fp, params, source, None,
                                           clearance=d_min[rest],
                                           frames=frames.subset(rows[rest]))
                fresh = rows[rest[ok2]]
                blocked[fresh[blocked[fresh] == ""]] = name
            good = cols[ok]
            names[todo[good]] = name
            d_k[todo[good]] = 0.5 * (left_y[s, good] + right_y[s, good])  # D_k of line 2
            open_[good] = False
            if not open_.any():
                break
    else:
        for name, fp in zip(allowed, fps, strict=True):
            if len(todo) == 0:
                break
            change = source.name != name
            sweep = catalogue.sweep(source.name, name) \
                if change and hasattr(catalogue, "sweep") else None
            want = report_blocked and change
            ok, dy, ok2 = _shape_fits(view, position, heading, cand.positions[todo],
                                      cand.body_headings[todo], cand.turns[todo], fp, params,
                                      cand.headings[todo], source if change else None, sweep,
                                      also_without_sweep=want)
            if want and (~ok).any():
                sel = ~ok & ok2
                fresh = todo[sel][blocked[todo[sel]] == ""]
                blocked[fresh] = name
            names[todo[ok]] = name
            d_k[todo[ok]] = dy[ok]
            todo = todo[~ok]
    blocked[names != ""] = ""
    return (names, d_k, blocked) if report_blocked else (names, d_k)


def _line2_all_shapes(view: PointView, frames: Placement, cand: Candidates, todo: np.ndarray,
                      fps: list[Footprint], params: PlannerParams, reach_m: float):
    """The cheap part of line 2 for every shape Y at once at the ``todo`` candidates (one
    table, shapes x candidates x points): both sides > d_s, the paper's d_YL + d_YR >= d_s and
    A_d free. Returns (passes (S, T) bool, d_YL (S, T) m, d_YR (S, T) m; exact where it
    passes)."""
    d_s = params.safe_distance_m
    hx = np.array([f.half_extent_m[0] for f in fps])[:, None, None]
    hy = np.array([f.half_extent_m[1] for f in fps])[:, None, None]
    ox = np.array([f.offset_m[0] for f in fps])[:, None, None]
    oy = np.array([f.offset_m[1] for f in fps])[:, None, None]
    # the thresholds need only the points within R_Y + d_s of a candidate
    n_near = view.within(reach_m + d_s + max(f.bounding_radius_m for f in fps) + 1e-6)
    local = frames.local(n_near)[todo][None]
    qx, qy = excess(local, ox, oy, hx, hy)
    left_side = local.imag > oy
    left = min_box_distance(qx, qy, left_side)  # d_YLk(1), (S, T)
    right = min_box_distance(qx, qy, ~left_side)  # d_YRk(1)
    paper_ok = left + right >= d_s
    fits = paper_ok & (np.minimum(left, right) > d_s)
    s_idx, t_idx = np.nonzero(fits)
    if len(s_idx):
        # no point in A_d (eq. 8), the region ahead in the motion direction
        size = np.array([region_size(f, params) for f in fps])
        far = float(np.sqrt(np.square(size[:, 0]) + np.square(0.5 * size[:, 1])).max())
        rows = todo[t_idx]
        ahead = placed(view.z[:view.within(reach_m + far + 1e-6)], cand.positions[rows],
                       cand.headings[rows])
        l_a, b_a = size[s_idx, 0][:, None], size[s_idx, 1][:, None]
        xl, yl = ahead.real, ahead.imag
        inside = (xl >= 0.0) & (xl <= l_a) & (np.abs(yl) <= 0.5 * b_a)
        fits[s_idx, t_idx] = ~inside.any(axis=1)
    s_idx, t_idx = np.nonzero(fits)
    if len(s_idx):  # the exact sides (D_k) where it passes, against every point
        local = frames.local(len(view))[todo[t_idx]]
        sub = (s_idx, t_idx)
        qx, qy = excess(local, ox[s_idx, 0], oy[s_idx, 0], hx[s_idx, 0], hy[s_idx, 0])
        left_side = local.imag > oy[s_idx, 0]
        left, right = left.copy(), right.copy()
        left[sub] = min_box_distance(qx, qy, left_side)
        right[sub] = min_box_distance(qx, qy, ~left_side)
    return fits, left, right


def can_change_back(points: np.ndarray, position: np.ndarray, heading: float,
                    travelling: Footprint, params: PlannerParams, margin_m: float,
                    sweep: Footprint | None = None) -> bool:
    """The change-back condition: the travelling shape placed at the current pose has a
    clearance >= d_s + ``margin_m`` (our reading of "d_YLk(1) >= d_s and d_YRk(1) >= b_d":
    there is room on both sides for the wider shape), and the change's envelope ``sweep``
    (when given) keeps >= d_s there."""
    d = footprint_clearance(points, position, np.array([heading]), travelling,
                            params.clearance_metric)[0]
    if d < params.safe_distance_m + margin_m:
        return False
    if sweep is not None:
        e = footprint_clearance(points, position, np.array([heading]), sweep)[0]
        return bool(e >= params.safe_distance_m)
    return True


def gap_probes(points: np.ndarray, position: np.ndarray, target: np.ndarray,
               wide: Footprint, narrow: Footprint, params: PlannerParams,
               fan_deg: float = 90.0, step_deg: float = 2.0, range_m: float = 4.0,
               max_gaps: int = 3) -> np.ndarray:
    """Positions just inside gaps ahead that ``narrow`` fits and ``wide`` does not.

    Directions on a fan around the target bearing; along each, the free length of the
    corridor the wide shape needs (width b + 2 d_s) and of the one the narrow shape needs.
    A direction is a gap direction when the wide corridor ends within ``range_m`` and the
    narrow one reaches on past it by at least l_Y + d_s (eq. 8's region A_d). The middle
    direction of each run of gap directions gives one probe just past the end of the wide
    corridor: there the wide shape is blocked on both sides and the narrow-space constraint
    decides as for any candidate. Returns (M, 2) m, nearest the target bearing first.
    """
    if len(points) == 0:
        return np.zeros((0, 2))
    bearing = math.atan2(target[1] - position[1], target[0] - position[0])
    n = int(round(fan_deg / step_deg))
    theta = bearing + np.radians(step_deg) * np.arange(-n, n + 1)
    dx = points[:, 0] - position[0]
    dy = points[:, 1] - position[1]
    w_wide = 0.5 * wide.width_m + abs(wide.offset_m[1]) + params.safe_distance_m
    need = narrow.length_m + params.safe_distance_m + 0.1
    if fan_deg <= 90.0:
        # exact pruning: a point counts only inside a corridor (lateral < w_wide) ahead; one
        # more than w_wide behind the fan's last directions (+-90 deg) is in none, and one
        # beyond range_m + need along every corridor cannot change the outcome
        ahead_any = dx * math.cos(bearing) + dy * math.sin(bearing) > -w_wide
        near = dx * dx + dy * dy <= (range_m + need) ** 2 + w_wide ** 2
        keep = ahead_any & near
        dx, dy = dx[keep], dy[keep]
        if len(dx) == 0:
            return np.zeros((0, 2))
    c, s = np.cos(theta), np.sin(theta)
    along = np.outer(c, dx)
    along += np.outer(s, dy)
    lat = np.outer(c, dy)
    lat -= np.outer(s, dx)
    np.abs(lat, out=lat)
    w_narrow = 0.5 * narrow.width_m + abs(narrow.offset_m[1]) + params.safe_distance_m
    along[along <= 0] = np.inf  # behind: in no corridor
    free_wide = np.where(lat < w_wide, along, np.inf).min(axis=1)
    free_narrow = np.where(lat < w_narrow, along, np.inf).min(axis=1)
    gap = (free_wide < range_m) & (free_narrow > free_wide + need)
    if not gap.any():
        return np.zeros((0, 2))
    # runs of gap directions, each represented by its middle direction
    idx = np.flatnonzero(gap)
    runs = np.split(idx, np.flatnonzero(np.diff(idx) > 1) + 1)
    mids = np.array([r[len(r) // 2] for r in runs])
    mids = mids[np.argsort(np.abs(mids - n))][:max_gaps]
    dist = free_wide[mids] + 0.1
    return position[None, :] + dist[:, None] * np.stack([np.cos(theta[mids]),
                                                         np.sin(theta[mids])], axis=1)


def passage_probes(points: np.ndarray, position: np.ndarray, footprint: Footprint,
                   params: PlannerParams, step_m: float, free_m: float,
                   step_deg: float = 2.0) -> np.ndarray:
    """Positions ``step_m`` along the middle direction of each run of directions (a full
    fan, every ``step_deg``) whose corridor for ``footprint`` (its width + 2 d_s) is free for
    at least ``free_m``: the openings round the robot that its shape fits, such as a doorway
    beside a followed wall. The c3 sampled headings are 22.5 deg apart, so a doorway only
    slightly wider than the robot is often between two of them. Returns (M, 2) m."""
    if len(points) == 0:
        return np.zeros((0, 2))
    n = int(round(360.0 / step_deg))
    theta = np.radians(step_deg) * np.arange(n)
    dx = points[:, 0] - position[0]
    dy = points[:, 1] - position[1]
    half = 0.5 * footprint.width_m + abs(footprint.offset_m[1]) + params.safe_distance_m
    r2 = dx * dx + dy * dy
    # a point blocks a corridor only at along < free_m and lateral < half, so within
    # sqrt(free_m^2 + half^2) (plus rounding): the farther ones cannot change the result
    keep = (r2 <= (free_m + footprint.bounding_radius_m) ** 2) & \
        (r2 <= free_m * free_m + half * half + PRUNE_SLACK_M2)
    dx, dy = dx[keep], dy[keep]
    if len(dx) == 0:
        return np.zeros((0, 2))
    c, s = np.cos(theta), np.sin(theta)
    along = np.outer(c, dx)
    along += np.outer(s, dy)
    lat = np.outer(c, dy)
    lat -= np.outer(s, dx)
    np.abs(lat, out=lat)
    along[along <= 0] = np.inf
    along[lat >= half] = np.inf  # outside the corridor
    free = along.min(axis=1) >= free_m
    if free.all() or not free.any():
        return np.zeros((0, 2))
    start = int(np.argmin(free))  # a blocked direction: runs do not wrap round it
    free = np.roll(free, -start)
    idx = np.flatnonzero(free)
    runs = np.split(idx, np.flatnonzero(np.diff(idx) > 1) + 1)
    mids = (np.array([r[len(r) // 2] for r in runs]) + start) % n
    return position[None, :] + step_m * np.stack([c[mids], s[mids]], axis=1)
