"""Small numpy geometry used by scenes: rotations, convex solids, band slices, rasters.

Every solid obstacle of a scene is reduced to a convex polytope (its vertices and edges in
the world frame, metres). The part of a solid that lies in a horizontal band ``z0 <= z <= z1``
projects to the floor as a convex polygon: the 2-D convex hull of the vertices inside the band
and of the points where edges cross the band's two planes. Polygons are returned
counter-clockwise as ``(N, 2)`` float arrays in metres.
"""

from __future__ import annotations

import math

import numpy as np

#: The 12 edges of a box whose 8 corners are ordered as in :func:`box_vertices`.
BOX_EDGES = np.array(
    [
        [0, 1],
        [2, 3],
        [4, 5],
        [6, 7],  # along x
        [0, 2],
        [1, 3],
        [4, 6],
        [5, 7],  # along y
        [0, 4],
        [1, 5],
        [2, 6],
        [3, 7],
    ],  # along z
    dtype=np.int64,
)


def rotation_matrix(roll_deg: float = 0.0, pitch_deg: float = 0.0, yaw_deg: float = 0.0):
    """Rotation ``R = Rz(yaw) @ Ry(pitch) @ Rx(roll)`` (angles in degrees), a (3, 3) array.

    This is the convention of PyBullet's ``getQuaternionFromEuler([roll, pitch, yaw])``.
    """
    r, p, y = (math.radians(a) for a in (roll_deg, pitch_deg, yaw_deg))
    cr, sr, cp, sp, cy, sy = (
        math.cos(r),
        math.sin(r),
        math.cos(p),
        math.sin(p),
        math.cos(y),
        math.sin(y),
    )
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def quaternion_from_matrix(rot: np.ndarray) -> tuple[float, float, float, float]:
    """Unit quaternion ``(x, y, z, w)`` (PyBullet's order) of a (3, 3) rotation matrix."""
    m = np.asarray(rot, dtype=float)
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    if tr > 0:
        s = math.sqrt(tr + 1.0) * 2
        w, x, y, z = (
            0.25 * s,
            (m[2, 1] - m[1, 2]) / s,
            (m[0, 2] - m[2, 0]) / s,
            (m[1, 0] - m[0, 1]) / s,
        )
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2]) * 2
        w, x, y, z = (
            (m[2, 1] - m[1, 2]) / s,
            0.25 * s,
            (m[0, 1] + m[1, 0]) / s,
            (m[0, 2] + m[2, 0]) / s,
        )
    elif m[1, 1] > m[2, 2]:
        s = math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2]) * 2
        w, x, y, z = (
            (m[0, 2] - m[2, 0]) / s,
            (m[0, 1] + m[1, 0]) / s,
            0.25 * s,
            (m[1, 2] + m[2, 1]) / s,
        )
    else:
        s = math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1]) * 2
        w, x, y, z = (
            (m[1, 0] - m[0, 1]) / s,
            (m[0, 2] + m[2, 0]) / s,
            (m[1, 2] + m[2, 1]) / s,
            0.25 * s,
        )
    return (float(x), float(y), float(z), float(w))


def box_vertices(center, size, rot: np.ndarray) -> np.ndarray:
    """The 8 corners (8, 3) of a box with ``center`` (3,), full ``size`` (3,) and rotation."""
    half = 0.5 * np.asarray(size, dtype=float)
    signs = np.array([[sx, sy, sz] for sz in (-1, 1) for sy in (-1, 1) for sx in (-1, 1)], float)
    return (signs * half) @ np.asarray(rot, float).T + np.asarray(center, dtype=float)


def convex_hull_2d(points: np.ndarray) -> np.ndarray:
    """Counter-clockwise convex hull (M, 2) of 2-D points (N, 2) (Andrew's monotone chain).

    Degenerate inputs (fewer than 3 distinct points, or collinear points) return the
    distinct extreme points, which may be fewer than 3.
    """
    pts = np.unique(np.round(np.asarray(points, dtype=float).reshape(-1, 2), 9), axis=0)
    if len(pts) < 3:
        return pts

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 1e-12:
            lower.pop()
        lower.append(p)
    upper: list = []
    for p in pts[::-1]:
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 1e-12:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1], dtype=float)


def band_polygon(
    vertices: np.ndarray, edges: np.ndarray, z0: float, z1: float
) -> np.ndarray | None:
    """Floor projection (M, 2) of the part of a convex solid with ``z0 <= z <= z1``.

    ``vertices`` (N, 3) in metres, ``edges`` (E, 2) vertex index pairs. Returns None when the
    solid does not reach into the band or its slice has no area.
    """
    v = np.asarray(vertices, dtype=float)
    if v[:, 2].max() < z0 or v[:, 2].min() > z1:
        return None
    parts = [v[(v[:, 2] >= z0) & (v[:, 2] <= z1), :2]]
    a, b = v[edges[:, 0]], v[edges[:, 1]]
    dz = b[:, 2] - a[:, 2]
    for zc in (z0, z1):
        crossing = (np.minimum(a[:, 2], b[:, 2]) < zc) & (np.maximum(a[:, 2], b[:, 2]) > zc)
        if np.any(crossing):
            t = (zc - a[crossing, 2]) / dz[crossing]
            parts.append(a[crossing, :2] + t[:, None] * (b[crossing, :2] - a[crossing, :2]))
    hull = convex_hull_2d(np.concatenate(parts))
    if len(hull) < 3:
        return None
    return hull


def points_in_convex_polygon(points: np.ndarray, polygon: np.ndarray, tol: float = 0.0):
    """Boolean mask (N,) of 2-D points (N, 2) inside a counter-clockwise convex polygon."""
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    poly = np.asarray(polygon, dtype=float)
    inside = np.ones(len(pts), dtype=bool)
    nxt = np.roll(poly, -1, axis=0)
    for a, b in zip(poly, nxt, strict=True):
        edge = b - a
        length = math.hypot(edge[0], edge[1])
        if length == 0:
            continue
        cross = edge[0] * (pts[:, 1] - a[1]) - edge[1] * (pts[:, 0] - a[0])
        inside &= cross >= -tol * length
    return inside


def rasterize_polygons(polygons, shape: tuple[int, int], origin_xy, resolution_m: float):
    """Occupancy raster (ny, nx) bool of convex polygons; True where a polygon covers a cell.

    A cell counts as covered when its centre lies inside a polygon, or a polygon edge
    passes through it (so obstacles thinner than a cell are never lost).
    """
    ny, nx = shape
    grid = np.zeros((ny, nx), dtype=bool)
    ox, oy = float(origin_xy[0]), float(origin_xy[1])
    res = float(resolution_m)
    for poly in polygons:
        poly = np.asarray(poly, dtype=float)
        i0 = max(int(math.floor((poly[:, 0].min() - ox) / res)), 0)
        i1 = min(int(math.floor((poly[:, 0].max() - ox) / res)), nx - 1)
        j0 = max(int(math.floor((poly[:, 1].min() - oy) / res)), 0)
        j1 = min(int(math.floor((poly[:, 1].max() - oy) / res)), ny - 1)
        if i1 < i0 or j1 < j0:
            continue
        ii, jj = np.meshgrid(np.arange(i0, i1 + 1), np.arange(j0, j1 + 1))
        centres = np.stack([ox + (ii.ravel() + 0.5) * res, oy + (jj.ravel() + 0.5) * res], axis=1)
        inside = points_in_convex_polygon(centres, poly)
        grid[jj.ravel()[inside], ii.ravel()[inside]] = True
        nxt = np.roll(poly, -1, axis=0)
        for a, b in zip(poly, nxt, strict=True):
            n = max(int(math.ceil(np.linalg.norm(b - a) / (0.5 * res))), 1)
            s = np.linspace(0.0, 1.0, n + 1)[:, None]
            pts = a + s * (b - a)
            ci = np.floor((pts[:, 0] - ox) / res).astype(int)
            cj = np.floor((pts[:, 1] - oy) / res).astype(int)
            ok = (ci >= 0) & (ci < nx) & (cj >= 0) & (cj < ny)
            grid[cj[ok], ci[ok]] = True
    return grid


def mesh_components(faces: np.ndarray, n_vertices: int) -> list[np.ndarray]:
    """Split a triangle mesh into connected components (shared vertices connect faces).

    Returns one array of face indices per component, ordered by each component's first face.
    Union-find in numpy/python; no scipy or networkx needed.
    """
    parent = np.arange(n_vertices)

    def find(i):
        root = i
        while parent[root] != root:
            root = parent[root]
        while parent[i] != root:
            parent[i], i = root, parent[i]
        return root

    for f in np.asarray(faces, dtype=np.int64):
        r0, r1, r2 = find(f[0]), find(f[1]), find(f[2])
        r = min(r0, r1, r2)
        parent[r0] = parent[r1] = parent[r2] = r
    roots = np.array([find(f[0]) for f in np.asarray(faces, dtype=np.int64)], dtype=np.int64)
    order: dict[int, list[int]] = {}
    for idx, r in enumerate(roots.tolist()):
        order.setdefault(r, []).append(idx)
    return [np.array(v, dtype=np.int64) for v in order.values()]


def mesh_edges(faces: np.ndarray) -> np.ndarray:
    """Unique undirected edges (E, 2) of a triangle face array (F, 3)."""
    f = np.asarray(faces, dtype=np.int64)
    e = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    return np.unique(np.sort(e, axis=1), axis=0)
