"""The planner's obstacle map of a triangle mesh: cross-sections of its surface in a band.

A building mesh (walls, rooms, slabs; concave, often not watertight) blocks the robot's body
band ``z0 <= z <= z1`` exactly where its surface or its material lies in that band. This
module cuts the surface with horizontal planes at several heights of the band and unites
the cuts in the floor plane:

* every section segment is an obstacle (a wall modelled as a single sheet stays a wall),
  thickened to :data:`MIN_WALL_THICKNESS_M` so it has an area;
* the closed regions the segments enclose are solid only when they lie inside the mesh's
  material: a vertical ray from the region's interior point up to the first surface above
  it meets that surface from behind (its normal points up, away from the ray's origin).
  A room under a ceiling, a courtyard under the sky, the gap under a slab are free; a
  pillar, a thick wall or a block are solid. This needs outward normals, not watertightness;
* triangles lying wholly inside the band with an area in plan (a low table top, a slab
  thinner than the spacing of the cuts) are obstacles too.

The result is a shapely geometry in metres (floor frame); :func:`convex_pieces` splits it
into the convex counter-clockwise polygons the rest of the scene code works with.
"""

from __future__ import annotations

import math

import numpy as np

#: Largest vertical distance between two cuts of the band, m. A thin horizontal slab inside
#: the band is caught by the in-band triangles whatever this spacing.
SLICE_SPACING_M = 0.05
#: Thickness given to a section segment (a wall that is one sheet of triangles), m.
MIN_WALL_THICKNESS_M = 0.01
#: Outlines are simplified to this tolerance (m) before they are split into convex pieces.
SIMPLIFY_TOLERANCE_M = 0.005
#: Section chains are straightened to this tolerance (m) before they are noded and thickened.
LINE_SIMPLIFY_M = 0.001
#: Triangles whose plan area is below this (m^2) are ignored as in-band flat pieces.
MIN_FLAT_AREA_M2 = 1e-6
#: Cuts are kept this far (m) inside the band, so a floor exactly at z0 is not cut.
BAND_INSET_M = 1e-4


def band_levels(z0: float, z1: float) -> np.ndarray:
    """The heights (m) at which the band ``[z0, z1]`` is cut: evenly spaced, ends included
    (moved :data:`BAND_INSET_M` inwards), at most :data:`SLICE_SPACING_M` apart."""
    lo, hi = z0 + BAND_INSET_M, z1 - BAND_INSET_M
    n = max(int(math.ceil((hi - lo) / SLICE_SPACING_M)), 1) + 1
    return np.linspace(lo, hi, n)


def section_segments(vertices: np.ndarray, faces: np.ndarray, z: float):
    """Segments (S, 2, 2) in the plane where the triangles cross height ``z`` (m), and the
    index (S,) of the face each comes from. Triangles only touching the plane are skipped."""
    tri = vertices[faces]  # (F, 3, 3)
    d = tri[:, :, 2] - z
    above = d > 0
    n_above = above.sum(axis=1)
    crossing = (n_above == 1) | (n_above == 2)
    idx = np.nonzero(crossing)[0]
    if len(idx) == 0:
        return np.zeros((0, 2, 2)), idx
    t, dd, ab = tri[idx], d[idx], above[idx]
    # the lone vertex (the one on its own side of the plane) and the two others
    lone_above = n_above[idx] == 1
    lone = np.where(lone_above, np.argmax(ab, axis=1), np.argmin(ab, axis=1))
    others = np.stack([(lone + 1) % 3, (lone + 2) % 3], axis=1)
    rows = np.arange(len(idx))
    p, dp = t[rows, lone], dd[rows, lone]
    ends = []
    for k in (0, 1):
        q, dq = t[rows, others[:, k]], dd[rows, others[:, k]]
        s = dp / (dp - dq)
        ends.append(p[:, :2] + s[:, None] * (q[:, :2] - p[:, :2]))
    return np.stack(ends, axis=1), idx


def face_normals(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Unnormalised normals (F, 3) of the triangles by their winding (right-hand rule)."""
    tri = vertices[faces]
    return np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])


def inside_material(points: np.ndarray, vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """For points (P, 3) m: True where the first surface straight above the point is met from
    behind (its normal points up), i.e. the point is inside the mesh's material. No surface
    above: False (open sky)."""
    return _inside(points, _ray_targets(vertices, faces))


def _ray_targets(vertices: np.ndarray, faces: np.ndarray) -> tuple:
    """The triangles a vertical ray can meet (not vertical ones), their normals and plan
    bounds, prepared once for many :func:`_inside` calls."""
    tri = vertices[faces]
    normals = face_normals(vertices, faces)
    upright = np.abs(normals[:, 2]) > 1e-12  # vertical triangles never cross a vertical ray
    tri, normals = tri[upright], normals[upright]
    bounds = (tri[:, :, 0].min(axis=1), tri[:, :, 0].max(axis=1),
              tri[:, :, 1].min(axis=1), tri[:, :, 1].max(axis=1), tri[:, :, 2].max(axis=1))
    return tri, normals, bounds


def _inside(points: np.ndarray, targets: tuple) -> np.ndarray:
    tri, normals, (xmin, xmax, ymin, ymax, zmax) = targets
    out = np.zeros(len(points), dtype=bool)
    for k, (x, y, z) in enumerate(np.asarray(points, dtype=float)):
        near = np.nonzero((xmin <= x) & (x <= xmax) & (ymin <= y) & (y <= ymax) & (zmax > z))[0]
        if len(near) == 0:
            continue
        a, b, c = tri[near, 0], tri[near, 1], tri[near, 2]
        # barycentric coordinates of (x, y) in the plan of each triangle
        v0, v1 = b[:, :2] - a[:, :2], c[:, :2] - a[:, :2]
        w = np.array([x, y]) - a[:, :2]
        den = v0[:, 0] * v1[:, 1] - v1[:, 0] * v0[:, 1]
        with np.errstate(divide="ignore", invalid="ignore"):
            u = (w[:, 0] * v1[:, 1] - v1[:, 0] * w[:, 1]) / den
            v = (v0[:, 0] * w[:, 1] - w[:, 0] * v0[:, 1]) / den
        hit = (u >= 0) & (v >= 0) & (u + v <= 1) & np.isfinite(u)
        zh = a[:, 2] + u * (b[:, 2] - a[:, 2]) + v * (c[:, 2] - a[:, 2])
        hit &= zh > z
        if not hit.any():
            continue
        first = np.nonzero(hit)[0][np.argmin(zh[hit])]
        out[k] = normals[near[first], 2] > 0
    return out


def band_region(vertices: np.ndarray, faces: np.ndarray, z0: float, z1: float):
    """What of the mesh (vertices (N, 3) m, faces (F, 3)) blocks the band ``[z0, z1]``, as a
    shapely (Multi)Polygon in the floor plane (possibly empty). See the module docstring."""
    import shapely

    v = np.asarray(vertices, dtype=float)
    every = np.asarray(faces, dtype=np.int64)
    tz = v[every][:, :, 2]
    f = every[(tz.min(axis=1) <= z1) & (tz.max(axis=1) >= z0)]
    # what a vertical ray from inside the band can meet
    targets = _ray_targets(v, every[tz.max(axis=1) > z0])
    if len(f) == 0:
        return shapely.Polygon()
    parts = []
    for z in band_levels(z0, z1):
        segs, _ = section_segments(v, f, z)
        if len(segs) == 0:
            continue
        # chains of segments first (a mesh's cut shares its segments' ends), straightened,
        # then noded: far fewer vertices for the union and the buffer
        chains = shapely.line_merge(shapely.multilinestrings(shapely.linestrings(
            np.round(segs, 7))))
        lines = shapely.union_all(shapely.simplify(chains, LINE_SIMPLIFY_M))
        parts.append(shapely.buffer(lines, MIN_WALL_THICKNESS_M / 2, cap_style="square"))
        regions = list(shapely.get_parts(shapely.polygonize(shapely.get_parts(lines))))
        if regions:
            inner = shapely.point_on_surface(regions)
            pts = np.column_stack([shapely.get_x(inner), shapely.get_y(inner),
                                   np.full(len(regions), z)])
            solid = _inside(pts, targets)
            parts.extend(r for r, s in zip(regions, solid, strict=True) if s)
    tz = v[f][:, :, 2]
    flat = f[(tz.min(axis=1) >= z0) & (tz.max(axis=1) <= z1)]
    if len(flat):
        tri = v[flat][:, :, :2]
        e1, e2 = tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
        big = 0.5 * np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]) > MIN_FLAT_AREA_M2
        if big.any():
            parts.append(shapely.union_all(shapely.polygons(tri[big])))
    if not parts:
        return shapely.Polygon()
    return shapely.make_valid(shapely.union_all(parts))


def convex_pieces(region) -> list[np.ndarray]:
    """A shapely (Multi)Polygon split into convex counter-clockwise pieces (M, 2), metres:
    the triangles of its constrained Delaunay triangulation, merged greedily into larger
    convex polygons where two share an edge."""
    import shapely

    region = shapely.simplify(region, SIMPLIFY_TOLERANCE_M)
    out: list[np.ndarray] = []
    for poly in shapely.get_parts(region):
        if poly.geom_type != "Polygon" or poly.is_empty or poly.area <= 0:
            continue
        tris = shapely.get_parts(shapely.constrained_delaunay_triangles(poly))
        rings = [np.asarray(t.exterior.coords)[:3] for t in tris if t.area > 0]
        out.extend(_merge_convex([_ccw(r) for r in rings]))
    return out


def _ccw(ring: np.ndarray) -> np.ndarray:
    x, y = ring[:, 0], ring[:, 1]
    area2 = np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)
    return ring if area2 > 0 else ring[::-1].copy()


def _is_convex(ring: np.ndarray) -> bool:
    d1 = np.roll(ring, -1, axis=0) - ring
    d2 = np.roll(ring, -2, axis=0) - np.roll(ring, -1, axis=0)
    return bool(np.all(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0] >= -1e-12))


def _merge_convex(polys: list[np.ndarray]) -> list[np.ndarray]:
    """Greedy merge of convex CCW polygons across shared edges while the union stays convex
    (Hertel and Mehlhorn's idea: at most four times the fewest convex pieces)."""
    key = lambda p: (round(float(p[0]), 9), round(float(p[1]), 9))  # noqa: E731
    polys = [p for p in polys]
    alive = [True] * len(polys)
    edge_of: dict = {}
    for k, poly in enumerate(polys):
        for i in range(len(poly)):
            edge_of[(key(poly[i]), key(poly[(i + 1) % len(poly)]))] = k
    changed = True
    while changed:
        changed = False
        for k in range(len(polys)):
            if not alive[k]:
                continue
            poly = polys[k]
            for i in range(len(poly)):
                a, b = key(poly[i]), key(poly[(i + 1) % len(poly)])
                other = edge_of.get((b, a))
                if other is None or other == k or not alive[other]:
                    continue
                merged = _join(poly, i, polys[other], b, a, key)
                if merged is None or not _is_convex(merged):
                    continue
                alive[other] = False
                polys[k] = merged
                for j in range(len(merged)):
                    edge_of[(key(merged[j]), key(merged[(j + 1) % len(merged)]))] = k
                changed = True
                break
    return [p for p, ok in zip(polys, alive, strict=True) if ok]


def _join(poly, i, other, b, a, key):
    """Polygon ``poly`` with edge i (a->b) replaced by the rest of ``other`` (which has b->a)."""
    keys = [key(q) for q in other]
    try:
        j = keys.index(b)
    except ValueError:
        return None
    n = len(other)
    if keys[(j + 1) % n] != a:
        return None
    # walk other from a (after b->a) round to b, excluding both ends
    rest = [other[(j + 1 + s) % n] for s in range(1, n - 1)]
    pts = list(poly[: i + 1]) + rest + list(poly[i + 1 :])
    return np.asarray(pts, dtype=float)
