"""Scan completion: the obstacle points p_j made honest about the scan's angular sampling.

A scanner with beam spacing dtheta sees a surface only where its beams hit. Between two
beams an obstacle can sit closer than both hits: along a wall the rectangle's corner may
pass between two hit points, and at an occluding edge (a wall end, a gap's edge) the edge
itself lies somewhere between the last beam that hits the near surface and the next one.
``complete_scan`` adds points for both, so distances measured against its output are, up to
``densify_m**2 / (8 d)`` (about 2 mm at d = d_s with the defaults), distances to the surfaces:

- *same surface*: angularly adjacent hits (bearing difference <= 1.5 dtheta around the
  scanner) closer than ``link_m`` are joined by a straight segment, filled with points every
  ``densify_m``;
- *occluding edge*: a hit whose neighbour on one side is not on its surface is extended
  along its surface (the direction from its linked neighbour; perpendicular to its beam when
  it has none) until the next beam's ray, at most ``3 r dtheta`` and ``link_m``, and the
  extension is filled the same way.

``link_m`` must stay below the narrowest passage the robot can use (narrowest shape width +
2 d_s) so that no real gap is closed; 0.3 m against 0.52 m with the example catalogue.
"""

from __future__ import annotations

import math

import numpy as np


def beam_spacing(bearings: np.ndarray) -> float:
    """The scan's angular spacing estimated from sorted bearings (rad): the 10th percentile
    of the positive differences between neighbours (missed beams only make gaps larger)."""
    if len(bearings) < 3:
        return math.radians(1.0)
    diff = np.diff(bearings)
    diff = diff[diff > 1e-9]
    if len(diff) == 0:
        return math.radians(1.0)
    k = len(diff) // 10
    return float(max(np.partition(diff, k)[k], 1e-4))


def _fill(starts: np.ndarray, ends: np.ndarray, spacing: float) -> np.ndarray:
    """Points strictly inside each segment starts[i] -> ends[i], every <= ``spacing``."""
    if len(starts) == 0:
        return np.zeros((0, 2))
    length = np.hypot(*(ends - starts).T)
    n = np.ceil(length / spacing).astype(int)  # pieces per segment
    keep = n > 1
    if not keep.any():
        return np.zeros((0, 2))
    starts, ends, n = starts[keep], ends[keep], n[keep]
    seg = np.repeat(np.arange(len(n)), n - 1)
    first = np.cumsum(n - 1) - (n - 1)
    k = np.arange(len(seg)) - np.repeat(first, n - 1) + 1
    t = (k / n[seg])[:, None]
    return starts[seg] + t * (ends[seg] - starts[seg])


def complete_scan(points: np.ndarray, origin, link_m: float = 0.3,
                  densify_m: float = 0.04, spacing_rad: float | None = None) -> np.ndarray:
    """The points plus the ones filling same-surface segments and occluding-edge extensions
    (see the module docstring). ``origin`` is the scanner position (x, y); ``spacing_rad``
    the beam spacing (default: estimated). Returns (N + M, 2) m, the original points first.
    """
    pts = np.asarray(points, dtype=float)
    if len(pts) < 2 or link_m <= 0 or densify_m <= 0:
        return pts
    ox, oy = float(origin[0]), float(origin[1])
    rel = pts - np.array([ox, oy])
    bearing = np.arctan2(rel[:, 1], rel[:, 0])
    order = np.argsort(bearing, kind="stable")
    p = pts[order]
    b = bearing[order]
    r = np.sqrt(np.square(rel[order]).sum(axis=1))
    dth = beam_spacing(b) if spacing_rad is None else float(spacing_rad)
    n = len(p)
    nxt = np.arange(1, n + 1) % n
    gap = np.mod(b[nxt] - b, 2 * math.pi)
    chord = np.sqrt(np.square(p[nxt] - p).sum(axis=1))
    linked = (gap <= 1.5 * dth) & (chord <= link_m) & (gap > 0)  # i -- i+1 same surface
    prv = np.arange(-1, n - 1) % n
    prev_linked = linked[prv]  # i-1 -- i
    # ends of runs, both ways at once: no link towards the next beam (sign +1) or the
    # previous one (sign -1); "back" is the run's neighbour on the other side
    f_idx = np.flatnonzero(~linked)
    b_idx = np.flatnonzero(~prev_linked)
    idx = np.concatenate([f_idx, b_idx])
    sign = np.concatenate([np.ones(len(f_idx)), -np.ones(len(b_idx))])
    back = np.concatenate([prv[f_idx], nxt[b_idx]])
    back_ok = np.concatenate([prev_linked[f_idx], linked[b_idx]])
    w = rel[order][idx]
    u_ray = w / np.maximum(r[idx], 1e-9)[:, None]
    tang = np.stack([-u_ray[:, 1], u_ray[:, 0]], axis=1) * sign[:, None]
    along = p[idx] - p[back]
    norm = np.maximum(np.hypot(along[:, 0], along[:, 1]), 1e-9)
    direction = np.where((back_ok & (norm > 1e-9))[:, None], along / norm[:, None], tang)
    # it must advance in bearing; otherwise take the tangent
    adv = direction[:, 0] * tang[:, 0] + direction[:, 1] * tang[:, 1]
    direction = np.where((adv > 0.05)[:, None], direction, tang)
    # distance along ``direction`` to the next beam's ray (bearing b +- dtheta), at most
    # 3 r dtheta and link_m (a surface near grazing incidence)
    nb = b[idx] + sign * dth
    vx, vy = np.cos(nb), np.sin(nb)
    denom = direction[:, 0] * vy - direction[:, 1] * vx
    with np.errstate(divide="ignore", invalid="ignore"):
        t_hit = -(w[:, 0] * vy - w[:, 1] * vx) / denom
    cap = np.minimum(3.0 * r[idx] * dth, link_m)
    length = np.where(np.isfinite(t_hit) & (t_hit > 0), np.minimum(t_hit, cap), cap)
    ends = p[idx] + length[:, None] * direction
    starts = [p[linked], p[idx]]
    stops = [p[nxt][linked], ends]
    # convex corners between two beams: where a linked pair i -- i+1 sits between two
    # linked neighbours whose directions differ, the surfaces' lines through (i-1, i) and
    # (i+1, i+2) meet at the corner; it is kept when it lies between the two beams and
    # at most 0.55 chord from the chord (a right-angled corner is at most half the chord
    # out, an obtuse one less; range noise cannot put a phantom corner farther out)
    nxt2 = nxt[nxt]
    mid = np.flatnonzero(linked & prev_linked & linked[nxt])
    if len(mid):
        d1 = p[mid] - p[prv[mid]]
        d2 = p[nxt2[mid]] - p[nxt[mid]]
        delta = p[nxt[mid]] - p[mid]
        cross = d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]
        n1 = np.sqrt(np.square(d1).sum(axis=1))
        n2 = np.sqrt(np.square(d2).sum(axis=1))
        bent = np.abs(cross) > math.sin(math.radians(10.0)) * n1 * n2
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (delta[:, 0] * d2[:, 1] - delta[:, 1] * d2[:, 0]) / cross
            u = (d1[:, 0] * delta[:, 1] - d1[:, 1] * delta[:, 0]) / cross
        t = np.where(bent, t, 0.0)
        corner = p[mid] + t[:, None] * d1
        ch = chord[mid]
        # distance of the corner from the chord, and its bearing between the two beams
        off = np.abs((corner[:, 0] - p[mid][:, 0]) * delta[:, 1]
                     - (corner[:, 1] - p[mid][:, 1]) * delta[:, 0]) / np.maximum(ch, 1e-12)
        c_rel = corner - np.array([ox, oy])
        cb = np.mod(np.arctan2(c_rel[:, 1], c_rel[:, 0]) - b[mid], 2 * math.pi)
        good = bent & (t > 0) & (u > 0) & (off <= 0.55 * ch) & (cb <= gap[mid])
        if good.any():
            c = corner[good]
            starts += [p[mid][good], c]
            stops += [c, p[nxt[mid]][good]]
            ends = np.vstack([ends, c])
    extra = [_fill(np.vstack(starts), np.vstack(stops), densify_m), ends]
    return np.vstack([pts] + extra)
