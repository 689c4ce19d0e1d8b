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
    diff = bearings[1:] - bearings[:-1]
    diff = diff[diff > 1e-9]
    if len(diff) == 0:
        return math.radians(1.0)
    k = len(diff) // 10
    return float(max(np.partition(diff, k)[k], 1e-4))


def _next(a: np.ndarray) -> np.ndarray:
    """a[i + 1], cyclic."""
    return np.concatenate((a[1:], a[:1]))


def _divided(z: np.ndarray, by: np.ndarray) -> np.ndarray:
    """Complex z / real ``by``, per axis (as two real divisions)."""
    return (np.ascontiguousarray(z).view(float).reshape(-1, 2) / by[:, None]).view(
        np.complex128)[:, 0]


def _fill(starts: np.ndarray, ends: np.ndarray, spacing: float) -> np.ndarray:
    """Points strictly inside each segment starts[i] -> ends[i] (complex x + iy), every <=
    ``spacing``, (M,) complex."""
    if len(starts) == 0:
        return np.zeros(0, dtype=complex)
    span = ends - starts
    n = np.ceil(np.hypot(span.real, span.imag) / spacing).astype(int)  # pieces per segment
    keep = n > 1
    if not keep.all():
        starts, span, n = starts[keep], span[keep], n[keep]
    inner = n - 1
    seg = np.repeat(np.arange(len(n)), inner)
    # k = 1..n-1 within each segment
    first = np.cumsum(inner) - inner
    k = np.arange(1, len(seg) + 1) - first[seg]
    return starts[seg] + (k / n[seg]) * span[seg]


def complete_scan(points: np.ndarray, origin, link_m: float = 0.3,
                  densify_m: float = 0.04, spacing_rad: float | None = None) -> np.ndarray:
    """The points plus the ones filling same-surface segments and occluding-edge extensions
    (see the module docstring). ``origin`` is the scanner position (x, y); ``spacing_rad``
    the beam spacing (default: estimated). Returns (N + M, 2) m, the original points first.

    Points are handled as complex numbers x + iy (sums, differences and real multiples are
    then exactly the per-axis ones)."""
    pts = np.ascontiguousarray(points, dtype=float)
    if len(pts) < 2 or link_m <= 0 or densify_m <= 0:
        return pts
    with np.errstate(divide="ignore", invalid="ignore"):
        extra = _completion(pts.view(np.complex128)[:, 0], complex(origin[0], origin[1]),
                            link_m, densify_m, spacing_rad)
    return np.concatenate([pts.view(np.complex128)[:, 0], extra]).view(float).reshape(-1, 2)


def _completion(z: np.ndarray, origin: complex, link_m: float, densify_m: float,
                spacing_rad: float | None) -> np.ndarray:
    """The points :func:`complete_scan` adds, (M,) complex."""
    rel_all = z - origin
    bearing = np.arctan2(rel_all.imag, rel_all.real)
    order = np.argsort(bearing, kind="stable")
    p = z[order]
    b = bearing[order]
    rel = rel_all[order]
    r = np.sqrt(np.square(rel.real) + np.square(rel.imag))
    dth = beam_spacing(b) if spacing_rad is None else float(spacing_rad)
    n = len(p)
    p_next = _next(p)  # beam i + 1 (cyclic)
    gap = np.mod(_next(b) - b, 2 * math.pi)
    step = p_next - p
    chord = np.sqrt(np.square(step.real) + np.square(step.imag))
    linked = (gap <= 1.5 * dth) & (chord <= link_m) & (gap > 0)  # i -- i+1 same surface
    prev_linked = np.concatenate((linked[-1:], linked[:-1]))  # i-1 -- i
    # ends of runs, both ways at once: no link towards the next beam (sign +1) or the
    # previous one (sign -1); "back" is the run's neighbour on the other side
    f_idx = np.flatnonzero(~linked)
    b_idx = np.flatnonzero(~prev_linked)
    idx = np.concatenate([f_idx, b_idx])
    sign = np.ones(len(idx))
    sign[len(f_idx):] = -1.0
    back = np.concatenate([f_idx - 1, b_idx + 1]) % n
    back_ok = np.concatenate([prev_linked[f_idx], linked[b_idx]])
    w = rel[idx]
    r_idx = r[idx]
    rr = np.maximum(r_idx, 1e-9)
    tang = _divided(w, rr) * (1j * sign)  # perpendicular to the beam, towards the next one
    along = p[idx] - p[back]
    norm = np.maximum(np.hypot(along.real, along.imag), 1e-9)
    direction = np.where(back_ok & (norm > 1e-9), _divided(along, norm), tang)
    # it must advance in bearing; otherwise take the tangent
    adv = direction.real * tang.real + direction.imag * tang.imag
    direction = np.where(adv > 0.05, direction, tang)
    # distance along ``direction`` to the next beam's ray (bearing b +- dtheta), at most
    # 3 r dtheta and link_m (a surface near grazing incidence)
    nb = b[idx] + sign * dth
    vx, vy = np.cos(nb), np.sin(nb)
    t_hit = -(w.real * vy - w.imag * vx) / (direction.real * vy - direction.imag * vx)
    cap = np.minimum(3.0 * r_idx * dth, link_m)
    length = np.where(np.isfinite(t_hit) & (t_hit > 0), np.minimum(t_hit, cap), cap)
    ends = p[idx] + length * direction
    starts = [p[linked], p[idx]]
    stops = [p_next[linked], ends]
    # convex corners between two beams: where a linked pair i -- i+1 sits between two
    # linked neighbours whose directions differ, the surfaces' lines through (i-1, i) and
    # (i+1, i+2) meet at the corner; it is kept when it lies between the two beams and
    # at most 0.55 chord from the chord (a right-angled corner is at most half the chord
    # out, an obtuse one less; range noise cannot put a phantom corner farther out)
    mid = np.flatnonzero(linked & prev_linked & _next(linked))
    if len(mid):
        p_mid, p_nxt = p[mid], p_next[mid]
        d1 = p_mid - p[mid - 1]
        d2 = p[(mid + 2) % n] - p_nxt
        delta = step[mid]
        cross = d1.real * d2.imag - d1.imag * d2.real
        n1 = np.sqrt(np.square(d1.real) + np.square(d1.imag))
        n2 = np.sqrt(np.square(d2.real) + np.square(d2.imag))
        bent = np.abs(cross) > math.sin(math.radians(10.0)) * n1 * n2
        t = (delta.real * d2.imag - delta.imag * d2.real) / cross
        u = (d1.real * delta.imag - d1.imag * delta.real) / cross
        t = np.where(bent, t, 0.0)
        corner = p_mid + t * d1
        ch = chord[mid]
        # distance of the corner from the chord, and its bearing between the two beams
        off_c = corner - p_mid
        off = np.abs(off_c.real * delta.imag - off_c.imag * delta.real) / np.maximum(ch, 1e-12)
        c_rel = corner - origin
        cb = np.mod(np.arctan2(c_rel.imag, c_rel.real) - b[mid], 2 * math.pi)
        good = bent & (t > 0) & (u > 0) & (off <= 0.55 * ch) & (cb <= gap[mid])
        if good.any():
            c = corner[good]
            starts += [p_mid[good], c]
            stops += [c, p_nxt[good]]
            ends = np.concatenate([ends, c])
    return np.concatenate([_fill(np.concatenate(starts), np.concatenate(stops), densify_m),
                           ends])
