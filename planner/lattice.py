"""A state lattice over (x, y, heading, shape) with the robot's own motion model.

The robot's motions are the ones :meth:`planner.planar_world.PlanarWorld.step` executes:
turn in place, reconfigure in place, drive straight forwards or backwards along its axis.
The lattice is made of

- positions: every ``stride``-th cell centre of the occupancy grid (the lattice spacing is
  ``stride`` cells, so a fine grid keeps the obstacles exact while the search stays small);
- headings: ``n`` directions of integer lattice steps (16: the 8 compass directions plus
  the (2, 1) knight steps; 32: also (4, 1) and (4, 3)), so that a drive along a heading
  ends on a lattice point again and the robot faces exactly the lattice heading;
- shapes: the catalogue's configurations.

Edges: a drive one step (the heading's lattice vector) forwards or backwards; a turn in
place to the neighbouring heading; a reconfiguration in place. A state is free when its
footprint, grown by a margin, overlaps no occupied cell (each cell counted as a whole
square, so the true clearance is never smaller than the margin); a turn when the
footprints sampled along it are free (each row of the kernel from the first to the last
cell any sample holds); a reconfiguration when the catalogue's sweep
envelope (``FootprintCatalogue.sweep``) is free at that heading. A drive step is shorter
than every footprint, so the area it sweeps is the union of its two end footprints: both
ends free make it free.

Each (shape, heading) mask is one pass over the lattice points: the kernel (the cells the
grown footprint touches) is a convex polygon, so each of its rows is one run of cells, and
each run is a difference of row prefix sums of the grid; the cost does not grow with the
kernel's width. The search is Dijkstra (``scipy.sparse.csgraph``) over the states.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra
from scipy.spatial import ConvexHull

from planner.footprint import Footprint

HEADING_STEPS = {
    8: ((1, 0), (1, 1)),
    16: ((1, 0), (2, 1), (1, 1), (1, 2)),
    32: ((1, 0), (4, 1), (2, 1), (4, 3), (1, 1), (3, 4), (1, 2), (1, 4)),
}
"""Lattice steps (di, dj) of the headings in the first quadrant, per heading count; the
other quadrants are these turned by 90 deg. With 32 the largest angle between neighbours is
14.0 deg, with 16 26.6 deg."""

TURN_SAMPLE_M = 0.02
"""A turn's footprints are sampled so that no part moves more than this between samples;
their margin is grown by half of it (every pose in between is covered), m."""

RECONFIGURE_EVERY = 2
"""Reconfigurations are planned at every this-many-th heading bin (the robot turns to one
first): with nine shapes the changes were two thirds of all edges. Turns add no metres, so
the path length changes only where a change fits at no such heading."""

SHARED_MAPS = 4
"""Lattices on the same map (grid, shapes, margin, headings) share their masks and edges;
this many maps are kept."""

_SHARED: dict = {}

DENSE_FRACTION = 0.15
"""A mask asked for at more than this fraction of the lattice is computed for all of it
(strided views are cheaper than gathers there)."""

DISC_SIDES = 16
"""The margin disc is replaced by the regular polygon of this many sides around it."""


def heading_steps(count: int) -> np.ndarray:
    """The (di, dj) steps of ``count`` headings, counter-clockwise from +x, (count, 2)."""
    if count not in HEADING_STEPS:
        raise ValueError(f"headings must be one of {sorted(HEADING_STEPS)}, got {count!r}")
    quad = np.array(HEADING_STEPS[count], dtype=int)
    out = [quad]
    for _ in range(3):
        quad = np.stack([-quad[:, 1], quad[:, 0]], axis=1)
        out.append(quad)
    return np.vstack(out)


def footprint_corners(footprint: Footprint, headings, extend_back_m: float = 0.0
                      ) -> np.ndarray:
    """Corners of the footprint (lengthened back by ``extend_back_m``) at each heading,
    relative to the reference point, (4 K, 2) m."""
    hx, hy = footprint.half_extent_m
    ox, oy = footprint.offset_m
    hx, ox = hx + 0.5 * abs(extend_back_m), ox - 0.5 * extend_back_m
    local = np.array([[ox + hx, oy + hy], [ox - hx, oy + hy], [ox - hx, oy - hy],
                      [ox + hx, oy - hy]])
    th = np.atleast_1d(np.asarray(headings, dtype=float))
    c, s = np.cos(th)[:, None], np.sin(th)[:, None]
    x = c * local[None, :, 0] - s * local[None, :, 1]
    y = s * local[None, :, 0] + c * local[None, :, 1]
    return np.stack([x.ravel(), y.ravel()], axis=1)


def _lowest_first(poly: np.ndarray) -> np.ndarray:
    """A counter-clockwise polygon's vertices starting at the lowest (then leftmost)."""
    k = int(np.lexsort((poly[:, 0], poly[:, 1]))[0])
    return np.roll(poly, -k, axis=0)


def minkowski_sum(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Vertices of the Minkowski sum of two convex counter-clockwise polygons: their edges
    merged by direction, from the sum of their lowest vertices."""
    p, q = _lowest_first(p), _lowest_first(q)
    edges = np.vstack([np.roll(p, -1, axis=0) - p, np.roll(q, -1, axis=0) - q])
    ang = np.mod(np.arctan2(edges[:, 1], edges[:, 0]), 2 * math.pi)
    edges = edges[np.argsort(ang, kind="stable")]
    return p[0] + q[0] + np.vstack([[0.0, 0.0], np.cumsum(edges[:-1], axis=0)])


_GROW_CACHE: dict = {}


def _grow_polygon(margin_m: float, half_cell_m: float) -> np.ndarray:
    """disc(margin) + square(half cell), the disc as the regular polygon around it,
    counter-clockwise from its lowest vertex (cached)."""
    key = (round(margin_m, 12), round(half_cell_m, 12))
    grow = _GROW_CACHE.get(key)
    if grow is None:
        a = (np.arange(DISC_SIDES) + 0.5) * (2 * math.pi / DISC_SIDES)
        rad = margin_m / math.cos(math.pi / DISC_SIDES)
        disc = np.stack([rad * np.cos(a), rad * np.sin(a)], axis=1)
        h = half_cell_m
        square = np.array([[h, -h], [h, h], [-h, h], [-h, -h]])
        grow = _lowest_first(minkowski_sum(disc, square) if margin_m > 0 else square)
        _GROW_CACHE[key] = grow
    return grow


def grown_hull(points: np.ndarray, margin_m: float, half_cell_m: float) -> np.ndarray:
    """Vertices (counter-clockwise) of hull(points) + disc(margin) + square(half cell): the
    cell centres inside it are the cells whose squares come within the margin of the hull.
    The disc is replaced by the regular polygon around it (``DISC_SIDES``)."""
    grow = _grow_polygon(margin_m, half_cell_m)
    pts = np.asarray(points, dtype=float)
    if len(pts) != 4:
        pts = pts[ConvexHull(pts).vertices]
    elif ((pts[1, 0] - pts[0, 0]) * (pts[2, 1] - pts[1, 1])
          - (pts[1, 1] - pts[0, 1]) * (pts[2, 0] - pts[1, 0])) < 0:  # a rectangle: CCW
        pts = pts[::-1]
    return minkowski_sum(pts, grow)


def grown_rectangles(corners: np.ndarray, margin_m: float, half_cell_m: float
                     ) -> np.ndarray:
    """:func:`grown_hull` of K rectangles at once: corners (K, 4, 2) counter-clockwise ->
    vertices (K, V, 2)."""
    grow = _grow_polygon(margin_m, half_cell_m)
    c = np.asarray(corners, dtype=float)
    edges_r = np.roll(c, -1, axis=1) - c
    edges_g = np.roll(grow, -1, axis=0) - grow
    edges = np.concatenate([edges_r, np.broadcast_to(edges_g, (len(c), *edges_g.shape))],
                           axis=1)
    ang = np.mod(np.arctan2(edges[..., 1], edges[..., 0]), 2 * math.pi)
    order = np.argsort(ang, axis=1, kind="stable")
    edges = np.take_along_axis(edges, order[..., None], axis=1)
    low = np.lexsort((c[..., 0], c[..., 1]), axis=-1)[:, 0]
    start = c[np.arange(len(c)), low] + grow[0]
    out = np.concatenate([np.zeros((len(c), 1, 2)), np.cumsum(edges[:, :-1], axis=1)], axis=1)
    return out + start[:, None, :]


def polygon_runs(vertices: np.ndarray, resolution_m: float, delta_xy=(0.0, 0.0)
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Cells (centres k r - delta, k integer) inside a convex polygon, as row runs:
    (row offsets dj, first column offset, last column offset), int arrays. ``vertices``
    (V, 2), or (K, V, 2) for K polygons: each row's run then goes from the first to the
    last cell any of them holds."""
    r = float(resolution_m)
    v = np.asarray(vertices, dtype=float) + np.asarray(delta_xy, dtype=float)
    v = v.reshape(-1, 2) if v.ndim == 2 else v
    if v.ndim == 3:  # all polygons' edges together (each edge from its own polygon)
        w = np.roll(v, -1, axis=1).reshape(-1, 2)
        v = v.reshape(-1, 2)
    else:
        w = np.roll(v, -1, axis=0)
    j_lo = int(math.ceil(v[:, 1].min() / r - 1e-9))
    j_hi = int(math.floor(v[:, 1].max() / r + 1e-9))
    rows = np.arange(j_lo, j_hi + 1)
    y = rows[:, None] * r
    dy = w[None, :, 1] - v[None, :, 1]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (y - v[None, :, 1]) / dy
    ok = (t >= -1e-9) & (t <= 1 + 1e-9) & (np.abs(dy) > 1e-12)
    x = v[None, :, 0] + np.clip(t, 0, 1) * (w[None, :, 0] - v[None, :, 0])
    # horizontal edges on a row line: both of their ends count
    flat = (np.abs(dy) <= 1e-12) & (np.abs(y - v[None, :, 1]) <= 1e-9)
    lo = np.minimum(np.where(ok, x, np.inf).min(axis=1),
                    np.where(flat, np.minimum(v[None, :, 0], w[None, :, 0]), np.inf).min(axis=1))
    hi = np.maximum(np.where(ok, x, -np.inf).max(axis=1),
                    np.where(flat, np.maximum(v[None, :, 0], w[None, :, 0]), -np.inf).max(axis=1))
    b0 = np.ceil(lo / r - 1e-9)
    b1 = np.floor(hi / r + 1e-9)
    keep = np.isfinite(lo) & (b1 >= b0)
    return rows[keep], b0[keep].astype(int), b1[keep].astype(int)


SWEEP_ALIKE_M = 0.005
"""The envelopes of a -> b and b -> a closer than this (sizes and offsets) share one mask,
made with the rectangle holding both, m."""


def _alike(p: Footprint, q: Footprint) -> bool:
    """Whether two rectangles differ by less than ``SWEEP_ALIKE_M`` in size and placement."""
    return max(abs(p.length_m - q.length_m), abs(p.width_m - q.width_m),
               abs(p.offset_m[0] - q.offset_m[0]), abs(p.offset_m[1] - q.offset_m[1])
               ) < SWEEP_ALIKE_M


def _holding(p: Footprint, q: Footprint) -> Footprint:
    """The smallest body-frame rectangle holding both."""
    x0 = min(p.offset_m[0] - p.length_m / 2, q.offset_m[0] - q.length_m / 2)
    x1 = max(p.offset_m[0] + p.length_m / 2, q.offset_m[0] + q.length_m / 2)
    y0 = min(p.offset_m[1] - p.width_m / 2, q.offset_m[1] - q.width_m / 2)
    y1 = max(p.offset_m[1] + p.width_m / 2, q.offset_m[1] + q.width_m / 2)
    return Footprint(p.name, p.code, x1 - x0, y1 - y0, (0.5 * (x0 + x1), 0.5 * (y0 + y1)))


def _ccw(quad: np.ndarray) -> bool:
    """Whether a quadrilateral's corners run counter-clockwise."""
    return ((quad[1, 0] - quad[0, 0]) * (quad[2, 1] - quad[1, 1])
            - (quad[1, 1] - quad[0, 1]) * (quad[2, 0] - quad[1, 0])) > 0


class RowPrefix:
    """Row prefix sums of a padded occupancy grid: a kernel's collision test at many cells,
    one vectorised step per kernel row. Cells outside the grid count as occupied."""

    def __init__(self, occupied: np.ndarray, pad: int) -> None:
        occ = np.pad(np.asarray(occupied, dtype=bool), pad, constant_values=True)
        self.pad = pad
        self.shape = occupied.shape
        self.sums = np.zeros((occ.shape[0], occ.shape[1] + 1), dtype=np.int32)
        np.cumsum(occ, axis=1, out=self.sums[:, 1:])
        self.flat = self.sums.ravel()
        self.width = self.sums.shape[1]

    def blocked_grid(self, runs, first: int, stride: int, shape) -> np.ndarray:
        """:meth:`blocked_at` for the cells (first + stride J, first + stride I) of a
        lattice of ``shape`` (NY, NX), with strided views instead of gathers."""
        rows, b0, b1 = runs
        p = self.pad
        NY, NX = shape
        out = np.zeros(shape, dtype=bool)
        for a, c0, c1 in zip(rows.tolist(), b0.tolist(), b1.tolist(), strict=True):
            r0 = p + first + a
            band = self.sums[r0:r0 + stride * (NY - 1) + 1:stride]
            h0 = p + first + c1 + 1
            l0 = p + first + c0
            out |= band[:, h0:h0 + stride * (NX - 1) + 1:stride] > \
                band[:, l0:l0 + stride * (NX - 1) + 1:stride]
        return out

    def blocked_at(self, runs, jj: np.ndarray, ii: np.ndarray) -> np.ndarray:
        """Whether the kernel ``runs`` placed at grid cells (jj, ii) touches an occupied
        cell, bool like ``jj``."""
        rows, b0, b1 = runs
        p = self.pad
        if len(rows) and (max(abs(rows).max(), abs(b0).max(), abs(b1).max()) >= p):
            raise ValueError("kernel larger than the grid padding")
        base = (np.asarray(jj) + p) * self.width + (np.asarray(ii) + p)
        hit = np.zeros(base.shape, dtype=bool)
        for a, c0, c1 in zip(rows.tolist(), b0.tolist(), b1.tolist(), strict=True):
            row = base + a * self.width
            hit |= self.flat[row + c1 + 1] > self.flat[row + c0]
        return hit


@dataclass
class LatticeMasks:
    """Free masks of a lattice.

    Attributes:
        free: (S, H, NY, NX) the state's footprint is free.
        turn: (S, H, NY, NX) the turn from heading h to h + 1 is free (both ends too).
        sweep: {(a, b): (H, NY, NX)} the change a -> b is free (both shapes too).
    """

    free: np.ndarray
    turn: np.ndarray
    sweep: dict


class Lattice:
    """Masks and searches on one occupancy grid for a catalogue's shapes.

    Args:
        grid: occupancy ``grid[ny, nx]`` (True = occupied), row j / column i covering
            ``origin + ([i, i+1], [j, j+1]) * resolution_m``.
        origin_xy, resolution_m: the grid's placement, m.
        catalogue: a :class:`~planner.footprint.FootprintCatalogue`.
        names: the shapes of the lattice (a subset of the catalogue, in order).
        margin_m: the clearance every footprint, turn and sweep keeps to occupied cells, m.
        headings: 8, 16 or 32.
        stride: lattice spacing in grid cells (an integer >= 1).
    """

    def __init__(self, grid, origin_xy, resolution_m: float, catalogue, names,
                 margin_m: float, headings: int = 32, stride: int = 1) -> None:
        self.grid = np.asarray(grid, dtype=bool)
        self.origin = (float(origin_xy[0]), float(origin_xy[1]))
        self.r = float(resolution_m)
        if isinstance(stride, bool) or int(stride) != stride or stride < 1:
            raise ValueError(f"stride must be an integer >= 1, got {stride!r}")
        self.stride = int(stride)
        self.spacing = self.r * self.stride
        self.catalogue = catalogue
        self.names = list(names)
        self.margin = float(margin_m)
        self.steps = heading_steps(headings)
        self.H = len(self.steps)
        self.thetas = np.arctan2(self.steps[:, 1], self.steps[:, 0])
        self.step_m = self.spacing * np.hypot(self.steps[:, 0], self.steps[:, 1])
        longest = float(self.step_m.max())
        for n in self.names:
            if catalogue[n].length_m < longest:
                raise ValueError(f"configuration {n!r} is {catalogue[n].length_m:.3f} m long, "
                                 f"shorter than the lattice's longest drive step "
                                 f"{longest:.3f} m; use a finer lattice or fewer headings")
        ny, nx = self.grid.shape
        self.first = self.stride // 2
        self.shape = (max((ny - self.first + self.stride - 1) // self.stride, 1),
                      max((nx - self.first + self.stride - 1) // self.stride, 1))
        radius = max(catalogue.sweep(a, b).bounding_radius_m
                     for a in self.names for b in self.names)
        pad = int(math.ceil((radius + self.margin + TURN_SAMPLE_M + 1.0) / self.r)) + 4
        self.prefix = RowPrefix(self.grid, pad)
        key = self._key()
        shared = _SHARED.get(key)
        if shared is None:
            shared = _SHARED[key] = {"masks": None, "edges": {}}
            while len(_SHARED) > SHARED_MAPS:
                _SHARED.pop(next(iter(_SHARED)))
        self._shared = shared
        self._edges = shared["edges"]

    def _key(self) -> tuple:
        """What the masks depend on: the grid, its placement, the shapes and sweeps, the
        margin and the lattice."""
        fps = tuple((n, self.catalogue[n].length_m, self.catalogue[n].width_m,
                     self.catalogue[n].offset_m) for n in self.names)
        sweeps = tuple((a, b, env.length_m, env.width_m, env.offset_m)
                       for a in self.names for b in self.names if a != b
                       for env in (self.catalogue.sweep(a, b),))
        digest = hashlib.sha1(np.packbits(self.grid).tobytes()).hexdigest()
        return (digest, self.grid.shape, self.origin, self.r, fps, sweeps, self.margin,
                self.H, self.stride)

    @property
    def _masks(self) -> LatticeMasks | None:
        return self._shared["masks"]

    # ------------------------------------------------------------------------------------
    def point(self, J, I):  # noqa: E741 (lattice row and column)
        """Positions (x, y) of lattice points (J, I), m: arrays like J."""
        jf = self.first + self.stride * np.asarray(J)
        i_f = self.first + self.stride * np.asarray(I)
        return (self.origin[0] + (i_f + 0.5) * self.r, self.origin[1] + (jf + 0.5) * self.r)

    def fine(self, J, I):  # noqa: E741
        """Grid cells (j, i) of lattice points (J, I)."""
        return self.first + self.stride * np.asarray(J), self.first + self.stride * np.asarray(I)

    def runs(self, corners, margin: float, delta=(0.0, 0.0)):
        """Row runs of the cells within ``margin`` of the hull of ``corners`` (relative to
        a point ``delta`` from its cell's centre); ``corners`` a list of arrays: the union
        of their hulls, each row's run from the first to the last cell any of them holds
        (a turn: one hull per sampled heading)."""
        if isinstance(corners, np.ndarray):
            return polygon_runs(grown_hull(corners, margin, 0.5 * self.r), self.r, delta)
        rects = np.stack([c if _ccw(c) else c[::-1] for c in corners])
        return polygon_runs(grown_rectangles(rects, margin, 0.5 * self.r), self.r, delta)

    def free_at(self, corners: np.ndarray, where: np.ndarray | None = None,
                margin: float | None = None) -> np.ndarray:
        """(NY, NX) bool: the hull of ``corners`` placed at each lattice point keeps the
        margin (only the points of ``where`` are tested; the others read False)."""
        m = self.margin if margin is None else margin
        runs = self.runs(corners, m)
        if len(runs[0]) and max(np.abs(runs[0]).max(), np.abs(runs[1]).max(),
                                np.abs(runs[2]).max()) >= self.prefix.pad - self.stride:
            raise ValueError("kernel larger than the grid padding")
        if where is None or np.count_nonzero(where) > DENSE_FRACTION * where.size:
            out = ~self.prefix.blocked_grid(runs, self.first, self.stride, self.shape)
            return out if where is None else out & where
        out = np.zeros(self.shape, dtype=bool)
        J, I = np.nonzero(where)  # noqa: E741
        jf, i_f = self.fine(J, I)
        out[J, I] = ~self.prefix.blocked_at(runs, jf, i_f)
        return out

    def pose_free(self, xy, corners: np.ndarray, margin: float | None = None) -> bool:
        """Whether the hull of ``corners`` placed at the point ``xy`` (any position) keeps
        the margin."""
        m = self.margin if margin is None else margin
        i = math.floor((xy[0] - self.origin[0]) / self.r)
        j = math.floor((xy[1] - self.origin[1]) / self.r)
        delta = (xy[0] - self.origin[0] - (i + 0.5) * self.r,
                 xy[1] - self.origin[1] - (j + 0.5) * self.r)
        runs = self.runs(corners, m, delta)
        return not bool(self.prefix.blocked_at(runs, np.array([j]), np.array([i]))[0])

    def turn_corners(self, footprint: Footprint, h0: float, turn: float) -> list:
        """Corners of the footprint at each sampled heading of a turn from ``h0`` by
        ``turn`` rad, a list of (4, 2) arrays."""
        n = max(int(math.ceil(abs(turn) * footprint.bounding_radius_m / TURN_SAMPLE_M)), 1)
        return [footprint_corners(footprint, h0 + turn * k / n) for k in range(n + 1)]

    def masks(self) -> LatticeMasks:
        """The free masks (computed once)."""
        if self._masks is not None:
            return self._masks
        S, H = len(self.names), self.H
        free = np.zeros((S, H, *self.shape), dtype=bool)
        turn = np.zeros((S, H, *self.shape), dtype=bool)
        for s, name in enumerate(self.names):
            fp = self.catalogue[name]
            for h in range(H):
                free[s, h] = self.free_at(footprint_corners(fp, self.thetas[h]))
            for h in range(H):
                gap = (self.thetas[(h + 1) % H] - self.thetas[h]) % (2 * math.pi)
                ends = free[s, h] & free[s, (h + 1) % H]
                turn[s, h] = self.free_at(self.turn_corners(fp, self.thetas[h], gap), ends,
                                          self.margin + 0.5 * TURN_SAMPLE_M)
        sweep = {}
        for a, na in enumerate(self.names):
            for b, nb in enumerate(self.names):
                if a == b or (a, b) in sweep:
                    continue
                env, back = self.catalogue.sweep(na, nb), self.catalogue.sweep(nb, na)
                both = free[a] & free[b]
                twin = _alike(env, back)
                if twin:  # one mask serves both directions: the box holding both envelopes
                    env = _holding(env, back)
                sweep[(a, b)] = np.stack([
                    self.free_at(footprint_corners(env, self.thetas[h]), both[h])
                    if h % RECONFIGURE_EVERY == 0 else np.zeros(self.shape, dtype=bool)
                    for h in range(H)])
                if twin:
                    sweep[(b, a)] = sweep[(a, b)]
        self._shared["masks"] = LatticeMasks(free, turn, sweep)
        return self._masks

    # ------------------------------------------------------------------------------------
    def state_index(self, s, h, J, I):  # noqa: E741
        """Flat index of states (shape s, heading h, lattice row J, column I)."""
        NY, NX = self.shape
        return ((np.asarray(s) * self.H + h) * NY + J) * NX + I

    def decode(self, index):
        """(s, h, J, I) of flat state indices."""
        NY, NX = self.shape
        index = np.asarray(index)
        return (index // (NX * NY * self.H), (index // (NX * NY)) % self.H,
                (index // NX) % NY, index % NX)

    @property
    def n_states(self) -> int:
        return len(self.names) * self.H * self.shape[0] * self.shape[1]

    def edges(self, shapes, turn_cost_m_per_rad: float, reconfiguration_cost_m: float):
        """(source, target, cost) arrays of the lattice's edges among ``shapes`` (indices),
        cached."""
        key = (tuple(shapes), turn_cost_m_per_rad, reconfiguration_cost_m)
        if key in self._edges:
            return self._edges[key]
        masks = self.masks()
        NY, NX = self.shape
        src, dst, cost = [], [], []

        def add(a_idx, b_idx, c, both=True):
            for x, y in ((a_idx, b_idx), (b_idx, a_idx)) if both else ((a_idx, b_idx),):
                src.append(x)
                dst.append(y)
                cost.append(np.full(len(x), c))

        for s in shapes:
            for h in range(self.H):
                di, dj = (int(v) for v in self.steps[h])
                f = masks.free[s, h]
                j0, j1 = max(0, -dj), NY - max(0, dj)
                i0, i1 = max(0, -di), NX - max(0, di)
                jj, ii = np.nonzero(f[j0:j1, i0:i1] & f[j0 + dj:j1 + dj, i0 + di:i1 + di])
                jj, ii = jj + j0, ii + i0
                add(self.state_index(s, h, jj, ii), self.state_index(s, h, jj + dj, ii + di),
                    float(self.step_m[h]))
                jj, ii = np.nonzero(masks.turn[s, h])
                gap = (self.thetas[(h + 1) % self.H] - self.thetas[h]) % (2 * math.pi)
                add(self.state_index(s, h, jj, ii),
                    self.state_index(s, (h + 1) % self.H, jj, ii), turn_cost_m_per_rad * gap)
        for (a, b), m in masks.sweep.items():
            if a in shapes and b in shapes:
                hh, jj, ii = np.nonzero(m[::RECONFIGURE_EVERY])
                hh = hh * RECONFIGURE_EVERY
                add(self.state_index(a, hh, jj, ii), self.state_index(b, hh, jj, ii),
                    reconfiguration_cost_m, both=False)
        out = ((np.concatenate(src), np.concatenate(dst), np.concatenate(cost)) if src
               else (np.zeros(0, int), np.zeros(0, int), np.zeros(0)))
        self._edges[key] = out
        return out

    def shortest(self, shapes, starts: dict, turn_cost_m_per_rad: float,
                 reconfiguration_cost_m: float):
        """Dijkstra from a virtual start node joined to the states ``starts`` ({flat index:
        cost}); returns (distance to every state (inf where unreached), predecessor array,
        the virtual node's index)."""
        n = self.n_states
        src, dst, cost = self.edges(shapes, turn_cost_m_per_rad, reconfiguration_cost_m)
        keys = np.fromiter(starts.keys(), dtype=np.int64, count=len(starts))
        vals = np.fromiter(starts.values(), dtype=float, count=len(starts))
        src = np.concatenate([src, np.full(len(keys), n)])
        dst = np.concatenate([dst, keys])
        # a zero cost would vanish from the sparse matrix: a tiny positive one instead
        cost = np.maximum(np.concatenate([cost, vals]), 1e-12)
        graph = csr_matrix((cost, (src, dst)), shape=(n + 1, n + 1))
        dist, pred = dijkstra(graph, directed=True, indices=n, return_predecessors=True)
        return dist, pred, n
