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
from dataclasses import dataclass, field

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra
from scipy.spatial import ConvexHull

from planner.astar import NO_PREDECESSOR, astar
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

SHARED_KERNELS = 8000
"""Kernels (row runs) kept for lattices on other maps with the same shapes, headings,
margin and cell size (a route through each new scan builds a new lattice); the oldest go
first. About 1 kB each; nine shapes at 32 headings make about 1,900 per margin."""

_KERNELS: dict = {}

DENSE_FRACTION = 0.15
"""A mask asked for at more than this fraction of the window (lattice rows and columns)
holding its points is computed for all of that window (strided views are cheaper than
gathers there)."""

BOUND_FACTOR = 1.25
"""The goal-directed search (:meth:`Lattice.shortest_towards`) first bounds the cost by
this factor times the driven-metre lower bound ...; the result does not depend on it."""

BOUND_SLACK_M = 1.0
"""... plus this (turns, a detour the bound does not see), m."""

REACH_ROUNDING = 4
"""An update finds where a kernel may have changed from its bounding box rounded out to
this many cells (kernels of about one size share one look-up; exact either way)."""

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


def _ccw(quads: np.ndarray) -> np.ndarray:
    """Whether each quadrilateral's corners (K, 4, 2) run counter-clockwise, (K,) bool."""
    q = quads
    return ((q[:, 1, 0] - q[:, 0, 0]) * (q[:, 2, 1] - q[:, 1, 1])
            - (q[:, 1, 1] - q[:, 0, 1]) * (q[:, 2, 0] - q[:, 1, 0])) > 0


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
        self._sub: dict = {}

    def blocked_grid(self, runs, first: int, stride: int, shape, corner=(0, 0)) -> np.ndarray:
        """:meth:`blocked_at` for the cells (first + stride J, first + stride I) of a
        lattice of ``shape`` (NY, NX), with strided views instead of gathers; ``corner``
        (J0, I0) shifts the lattice (a window of a larger one)."""
        rows, b0, b1 = runs
        p = self.pad
        NY, NX = shape
        fj, fi = first + stride * corner[0], first + stride * corner[1]
        out = np.zeros(shape, dtype=bool)
        tmp = np.empty(shape, dtype=bool)
        sub = self._strided(stride)
        for a, c0, c1 in zip(rows.tolist(), b0.tolist(), b1.tolist(), strict=True):
            # rows r0, r0 + stride, ... and columns h0 (l0), h0 + stride, ... of the sums:
            # a contiguous block of the sums sampled at their remainders
            r0 = p + fj + a
            h0 = p + fi + c1 + 1
            l0 = p + fi + c0
            rq, rr = divmod(r0, stride)
            hq, hr = divmod(h0, stride)
            lq, lr = divmod(l0, stride)
            np.greater(sub[rr][hr][rq:rq + NY, hq:hq + NX], sub[rr][lr][rq:rq + NY, lq:lq + NX],
                       out=tmp)
            out |= tmp
        return out

    def _strided(self, stride: int) -> list:
        """``sums[r::stride, c::stride]`` as contiguous arrays, ``[r][c]`` (cached; int16
        when every sum fits, which halves the memory each comparison reads)."""
        sub = self._sub.get(stride)
        if sub is None:
            small = int(self.sums[:, -1].max(initial=0)) < np.iinfo(np.int16).max
            dtype = np.int16 if small else self.sums.dtype
            sub = self._sub[stride] = [[np.ascontiguousarray(self.sums[r::stride, c::stride],
                                                             dtype=dtype)
                                        for c in range(stride)] for r in range(stride)]
        return sub

    def blocked_at(self, runs, jj: np.ndarray, ii: np.ndarray) -> np.ndarray:
        """Whether the kernel ``runs`` placed at grid cells (jj, ii) touches an occupied
        cell, bool like ``jj`` (all rows in one gather)."""
        rows, b0, b1 = runs
        p = self.pad
        if len(rows) and (max(abs(rows).max(), abs(b0).max(), abs(b1).max()) >= p):
            raise ValueError("kernel larger than the grid padding")
        jj = np.asarray(jj)
        base = ((jj + p) * self.width + (np.asarray(ii) + p)).reshape(-1, 1)
        if not len(rows):
            return np.zeros(jj.shape, dtype=bool)
        hi = rows * self.width + b1 + 1
        lo = rows * self.width + b0
        return (self.flat[base + hi] > self.flat[base + lo]).any(axis=1).reshape(jj.shape)


@dataclass
class LatticeMasks:
    """Free masks of a lattice.

    Attributes:
        free: (S, H, NY, NX) the state's footprint is free.
        turn: (S, H, NY, NX) the turn from heading h to h + 1 is free (both ends too).
        sweep: {(a, b): (H, NY, NX)} the change a -> b is free (both shapes too, and the
            gate of b where it has one).
        base: {(a, b): (H, NY, NX)} the sweep alone (before the gates); twins share one.
        gate: {b: (H, NY, NX)} the gate of shape b holds no occupied cell (computed where
            some change into b is free).
    """

    free: np.ndarray
    turn: np.ndarray
    sweep: dict
    base: dict = field(default_factory=dict)
    gate: dict = field(default_factory=dict)

    def copy(self) -> LatticeMasks:
        """A deep copy (twins keep sharing one base array)."""
        memo: dict = {}

        def cp(arr):
            return memo.setdefault(id(arr), arr.copy())

        base = {k: cp(v) for k, v in self.base.items()}
        gate = {k: cp(v) for k, v in self.gate.items()}
        sweep = {k: (base[k] if v is self.base.get(k) else cp(v)) for k, v in self.sweep.items()}
        return LatticeMasks(self.free.copy(), self.turn.copy(), sweep, base, gate)


class Lattice:
    """Masks and searches on one occupancy grid for a catalogue's shapes.

    Args:
        grid: occupancy ``grid[ny, nx]`` (True = occupied), row j / column i covering
            ``origin + ([i, i+1], [j, j+1]) * resolution_m``.
        origin_xy, resolution_m: the grid's placement, m.
        catalogue: a :class:`~planner.footprint.FootprintCatalogue`.
        names: the shapes of the lattice (a subset of the catalogue, in order).
        margin_m: the clearance every footprint, turn and sweep keeps to occupied cells, m.
        sweep_margin_m: the clearance a reconfiguration's sweep envelope keeps instead, m
            (default ``margin_m``).
        headings: 8, 16 or 32.
        stride: lattice spacing in grid cells (an integer >= 1).
        gates: {shape name: body-frame polygon (K, 2) m}: a change into that shape is
            planned only where the polygon, placed at the state, covers no occupied cell
            (no margin); e.g. eq. (8)'s region A_d. Default none.
        share: lattices on the same map share their masks and edges (``SHARED_MAPS``); a
            lattice that :meth:`update` moves to a new map leaves the shared ones first.
    """

    def __init__(self, grid, origin_xy, resolution_m: float, catalogue, names,
                 margin_m: float, headings: int = 32, stride: int = 1, gates=None,
                 share: bool = True, sweep_margin_m: float | None = None) -> None:
        self.grid = np.array(grid, dtype=bool)  # a copy: update() compares against it
        self.origin = (float(origin_xy[0]), float(origin_xy[1]))
        self.r = float(resolution_m)
        if isinstance(stride, bool) or int(stride) != stride or stride < 1:
            raise ValueError(f"stride must be an integer >= 1, got {stride!r}")
        self.stride = int(stride)
        self.spacing = self.r * self.stride
        self.catalogue = catalogue
        self.names = list(names)
        self.margin = float(margin_m)
        self.sweep_margin = self.margin if sweep_margin_m is None else float(sweep_margin_m)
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
        self.gates = {}
        for n, poly in (gates or {}).items():
            if n not in self.names:
                raise ValueError(f"gate for {n!r}: not a shape of the lattice "
                                 f"({', '.join(self.names)})")
            poly = np.asarray(poly, dtype=float)
            if poly.ndim != 2 or poly.shape[1] != 2 or len(poly) < 3 or \
                    not np.isfinite(poly).all():
                raise ValueError(f"gate for {n!r} must be a (K >= 3, 2) polygon, got shape "
                                 f"{poly.shape}")
            self.gates[n] = poly
        ny, nx = self.grid.shape
        self.first = self.stride // 2
        self.shape = (max((ny - self.first + self.stride - 1) // self.stride, 1),
                      max((nx - self.first + self.stride - 1) // self.stride, 1))
        radius = max(catalogue.sweep(a, b).bounding_radius_m
                     for a in self.names for b in self.names)
        pad = int(math.ceil((radius + max(self.margin, self.sweep_margin) + TURN_SAMPLE_M +
                             1.0) / self.r)) + 4
        self.prefix = RowPrefix(self.grid, pad)
        reach = max([float(np.hypot(*p.T).max()) for p in self.gates.values()], default=0.0)
        # the gates' own padding: a region may reach farther than the footprints
        self.gate_prefix = RowPrefix(self.grid, int(math.ceil(reach / self.r)) + 4 +
                                     self.stride) if self.gates else None
        self._sums_pad = max(self.prefix.pad, self.gate_prefix.pad if self.gates else 0)
        self._kernels: dict = {}
        if share:
            key = self._key()
            shared = _SHARED.get(key)
            if shared is None:
                shared = _SHARED[key] = {"masks": None, "edges": {}}
                while len(_SHARED) > SHARED_MAPS:
                    _SHARED.pop(next(iter(_SHARED)))
        else:
            shared = {"masks": None, "edges": {}}
        self._shared = shared
        self._edges = shared["edges"]

    def _key(self) -> tuple:
        """What the masks depend on: the grid, its placement, the shapes and sweeps, the
        margin, the lattice and the gates."""
        fps = tuple((n, self.catalogue[n].length_m, self.catalogue[n].width_m,
                     self.catalogue[n].offset_m) for n in self.names)
        sweeps = tuple((a, b, env.length_m, env.width_m, env.offset_m)
                       for a in self.names for b in self.names if a != b
                       for env in (self.catalogue.sweep(a, b),))
        gates = tuple((n, p.tobytes()) for n, p in self.gates.items())
        digest = hashlib.sha1(np.packbits(self.grid).tobytes()).hexdigest()
        return (digest, self.grid.shape, self.origin, self.r, fps, sweeps, self.margin,
                self.sweep_margin, self.H, self.stride, gates)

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
        c = np.asarray(corners, dtype=float)  # (K, 4, 2); each made counter-clockwise
        rects = np.where(_ccw(c)[:, None, None], c, c[:, ::-1])
        return polygon_runs(grown_rectangles(rects, margin, 0.5 * self.r), self.r, delta)

    def free_at(self, corners: np.ndarray, where: np.ndarray | None = None,
                margin: float | None = None) -> np.ndarray:
        """(NY, NX) bool: the hull of ``corners`` placed at each lattice point keeps the
        margin (only the points of ``where`` are tested; the others read False)."""
        m = self.margin if margin is None else margin
        return self._free_runs(self.runs(corners, m), where)

    def _free_runs(self, runs, where: np.ndarray | None, prefix: RowPrefix | None = None
                   ) -> np.ndarray:
        """:meth:`free_at` of a kernel given as row runs, on ``prefix`` (the grid's)."""
        prefix = prefix or self.prefix
        if len(runs[0]) and max(np.abs(runs[0]).max(), np.abs(runs[1]).max(),
                                np.abs(runs[2]).max()) >= prefix.pad - self.stride:
            raise ValueError("kernel larger than the grid padding")
        if where is None:
            return ~prefix.blocked_grid(runs, self.first, self.stride, self.shape)
        out = np.zeros(self.shape, dtype=bool)
        J, I = np.nonzero(where)  # noqa: E741
        if not len(J):
            return out
        j0, j1, i0, i1 = J.min(), J.max() + 1, I.min(), I.max() + 1
        if len(J) > DENSE_FRACTION * (j1 - j0) * (i1 - i0):  # dense: the window holding them
            win = ~prefix.blocked_grid(runs, self.first, self.stride, (j1 - j0, i1 - i0),
                                       (j0, i0))
            out[j0:j1, i0:i1] = win & where[j0:j1, i0:i1]
        else:
            jf, i_f = self.fine(J, I)
            out[J, I] = ~prefix.blocked_at(runs, jf, i_f)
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
        # every heading at once: each one's corners are the ones of its own call
        heads = np.array([h0 + turn * k / n for k in range(n + 1)])
        return list(footprint_corners(footprint, heads).reshape(n + 1, 4, 2))

    def _sweep_envelope(self, a: int, b: int) -> tuple[Footprint, bool]:
        """The envelope whose mask serves the change a -> b, and whether b -> a shares it."""
        env = self.catalogue.sweep(self.names[a], self.names[b])
        back = self.catalogue.sweep(self.names[b], self.names[a])
        twin = _alike(env, back)
        return (_holding(env, back) if twin else env), twin

    def _kernel(self, kind: str, s: int, h: int, b: int = -1):
        """Row runs of one kernel (cached): the footprint of shape s at heading h
        ("free"), its turn to heading h + 1 ("turn"), the change s -> b's envelope
        ("sweep"), shape s's gate ("gate")."""
        key = (kind, s, h, b)
        runs = self._kernels.get(key)
        if runs is None:
            shared = self._kernel_key(kind, s, h, b)
            runs = _KERNELS.get(shared)
            if runs is not None:
                self._kernels[key] = runs
                return runs
            th = self.thetas[h]
            fp = self.catalogue[self.names[s]]
            if kind == "free":
                runs = self.runs(footprint_corners(fp, th), self.margin)
            elif kind == "turn":
                gap = (self.thetas[(h + 1) % self.H] - th) % (2 * math.pi)
                runs = self.runs(self.turn_corners(fp, th, gap),
                                 self.margin + 0.5 * TURN_SAMPLE_M)
            elif kind == "sweep":
                runs = self.runs(footprint_corners(self._sweep_envelope(s, b)[0], th),
                                 self.sweep_margin)
            else:
                c, sn = math.cos(th), math.sin(th)
                runs = self.runs(self.gates[self.names[s]] @ np.array([[c, sn], [-sn, c]]),
                                 0.0)
            self._kernels[key] = runs
            _KERNELS[shared] = runs
            while len(_KERNELS) > SHARED_KERNELS:
                _KERNELS.pop(next(iter(_KERNELS)))
        return runs

    def _kernel_key(self, kind: str, s: int, h: int, b: int) -> tuple:
        """What one kernel's row runs depend on: the rectangle (or the gate polygon), the
        heading (and a turn's end), the margin and the cell size (:data:`_KERNELS`)."""
        th = float(self.thetas[h])
        if kind == "sweep":
            fp = self._sweep_envelope(s, b)[0]
        else:
            fp = self.catalogue[self.names[s]]
        shape = (fp.length_m, fp.width_m, tuple(fp.offset_m))
        if kind == "turn":
            return (kind, shape, th, float(self.thetas[(h + 1) % self.H]), self.margin, self.r)
        if kind == "gate":
            return (kind, self.gates[self.names[s]].tobytes(), th, self.r)
        return (kind, shape, th, self.sweep_margin if kind == "sweep" else self.margin, self.r)

    def masks(self) -> LatticeMasks:
        """The free masks (computed once, then kept up to date by :meth:`update`)."""
        if self._masks is None:
            self._shared["masks"] = self._fill(None, None)
        return self._masks

    def _fill(self, m: LatticeMasks | None, changed: np.ndarray | None) -> LatticeMasks:
        """Compute the masks: all of them (``m`` None), or those of ``m`` after the cells
        ``changed`` (ny, nx) bool changed, each kernel only at the lattice points it
        reaches a changed cell from (:meth:`_reaches`) or where a mask it needs changed."""
        S, H = len(self.names), self.H
        sums = None if changed is None else self._changed_sums(changed)
        memo: dict = {}

        def put(dst, runs, need, prefix=None, also=None):
            """dst = the kernel free (and ``need``) where it may have changed; returns
            those points (None: everywhere)."""
            if sums is None:
                dst[...] = self._free_runs(runs, need, prefix)
                return None
            region = self._reaches(sums, runs, memo)
            for r in also or ():
                region = region | r
            w = region if need is None else need & region
            out = self._free_runs(runs, w, prefix)
            dst[region] = out[region]
            return region

        if m is None:
            m = LatticeMasks(np.zeros((S, H, *self.shape), dtype=bool),
                             np.zeros((S, H, *self.shape), dtype=bool), {})
        free, turn = m.free, m.turn
        where = {}
        for s in range(S):
            for h in range(H):
                where[s, h] = put(free[s, h], self._kernel("free", s, h), None)
            for h in range(H):
                put(turn[s, h], self._kernel("turn", s, h), free[s, h] & free[s, (h + 1) % H],
                    also=(where[s, h], where[s, (h + 1) % H]))
        new = not m.base
        for a in range(S):
            for b in range(S):
                if a == b or (not new and (a, b) not in m.base) or (new and (a, b) in m.base):
                    continue
                owner, twin = (a, b), self._sweep_envelope(a, b)[1]
                if new:
                    m.base[owner] = np.zeros((H, *self.shape), dtype=bool)
                    if twin:  # one mask serves both directions: the box holding both
                        m.base[(b, a)] = m.base[owner]
                elif twin and m.base[(b, a)] is m.base[owner] and (b, a) < owner:
                    continue  # computed as (b, a)
                for h in range(0, H, RECONFIGURE_EVERY):
                    put(m.base[owner][h], self._kernel("sweep", a, h, b), free[a, h] & free[b, h],
                        also=(where[a, h], where[b, h]))
        for n in self.gates:
            b = self.names.index(n)
            g = m.gate.setdefault(b, np.zeros((H, *self.shape), dtype=bool))
            for h in range(0, H, RECONFIGURE_EVERY):
                put(g[h], self._kernel("gate", b, h), None, self.gate_prefix)
        for key, arr in m.base.items():
            m.sweep[key] = arr & m.gate[key[1]] if key[1] in m.gate else arr
        return m

    def _changed_sums(self, changed: np.ndarray) -> np.ndarray:
        """Summed-area table of the changed cells, padded by the kernels' reach (cells
        outside the grid never change)."""
        p = self._sums_pad
        c = np.pad(np.asarray(changed, dtype=np.int32), p)
        out = np.zeros((c.shape[0] + 1, c.shape[1] + 1), dtype=np.int32)
        np.cumsum(np.cumsum(c, axis=0), axis=1, out=out[1:, 1:])
        return out

    def _reaches(self, sums: np.ndarray, runs, memo: dict) -> np.ndarray:
        """(NY, NX) bool: the lattice points from which the kernel ``runs`` reaches a
        changed cell (its bounding box of rows and columns holds one; the box rounded out
        to ``REACH_ROUNDING`` cells so that kernels of about one size share it)."""
        rows, b0, b1 = runs
        if not len(rows):
            return np.zeros(self.shape, dtype=bool)
        q = REACH_ROUNDING
        box = (int(rows.min()) // q * q, -(-int(rows.max()) // q) * q,
               int(b0.min()) // q * q, -(-int(b1.max()) // q) * q)
        out = memo.get(box)
        if out is None:
            p, st = self._sums_pad, self.stride
            NY, NX = self.shape
            j0, j1 = self.first + p + box[0], self.first + p + box[1] + 1
            i0, i1 = self.first + p + box[2], self.first + p + box[3] + 1

            def at(j, i):
                return sums[j:j + st * (NY - 1) + 1:st, i:i + st * (NX - 1) + 1:st]

            out = memo[box] = (at(j1, i1) - at(j0, i1) - at(j1, i0) + at(j0, i0)) > 0
        return out

    def update(self, grid) -> int:
        """Move the lattice to a new occupancy grid of the same shape and placement: the
        masks (when computed) are recomputed only at the lattice points whose kernels
        reach a changed cell; the edges are rebuilt when next asked for. Returns the
        number of changed cells."""
        new = np.asarray(grid, dtype=bool)
        if new.shape != self.grid.shape:
            raise ValueError(f"grid must keep the shape {self.grid.shape}, got {new.shape}")
        changed = new != self.grid
        count = int(np.count_nonzero(changed))
        if not count:
            return 0
        masks = self._masks
        if any(v is self._shared for v in _SHARED.values()):  # leave the shared masks
            self._shared = {"masks": None if masks is None else masks.copy(), "edges": {}}
            masks = self._masks
        self._shared["edges"] = self._edges = {}
        self.grid = new.copy()
        self.prefix = RowPrefix(self.grid, self.prefix.pad)
        if self.gate_prefix is not None:
            self.gate_prefix = RowPrefix(self.grid, self.gate_prefix.pad)
        if masks is not None:
            self._fill(masks, changed)
        return count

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
        if key not in self._edges:
            self._edges[key] = self._edge_arrays(shapes, turn_cost_m_per_rad,
                                                 reconfiguration_cost_m)
        return self._edges[key]

    def _edge_arrays(self, shapes, turn_cost_m_per_rad: float, reconfiguration_cost_m: float,
                     keep: np.ndarray | None = None):
        """:meth:`edges`, only between states at the lattice points of ``keep`` (NY, NX)
        bool when given."""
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
                f = masks.free[s, h] if keep is None else masks.free[s, h] & keep
                j0, j1 = max(0, -dj), NY - max(0, dj)
                i0, i1 = max(0, -di), NX - max(0, di)
                jj, ii = np.nonzero(f[j0:j1, i0:i1] & f[j0 + dj:j1 + dj, i0 + di:i1 + di])
                jj, ii = jj + j0, ii + i0
                add(self.state_index(s, h, jj, ii), self.state_index(s, h, jj + dj, ii + di),
                    float(self.step_m[h]))
                t = masks.turn[s, h] if keep is None else masks.turn[s, h] & keep
                jj, ii = np.nonzero(t)
                gap = (self.thetas[(h + 1) % self.H] - self.thetas[h]) % (2 * math.pi)
                add(self.state_index(s, h, jj, ii),
                    self.state_index(s, (h + 1) % self.H, jj, ii), turn_cost_m_per_rad * gap)
        for (a, b), m in masks.sweep.items():
            if a in shapes and b in shapes:
                m = m[::RECONFIGURE_EVERY] if keep is None else m[::RECONFIGURE_EVERY] & keep
                hh, jj, ii = np.nonzero(m)
                hh = hh * RECONFIGURE_EVERY
                add(self.state_index(a, hh, jj, ii), self.state_index(b, hh, jj, ii),
                    reconfiguration_cost_m, both=False)
        return ((np.concatenate(src), np.concatenate(dst), np.concatenate(cost)) if src
                else (np.zeros(0, int), np.zeros(0, int), np.zeros(0)))

    def _dijkstra(self, edges, starts: dict, limit: float = np.inf):
        """Dijkstra over ``edges`` from a virtual start node joined to ``starts``."""
        dist, pred = dijkstra(self._graph(edges, starts), directed=True, indices=self.n_states,
                              return_predecessors=True, limit=limit)
        return dist, pred, self.n_states

    def _graph(self, edges, starts: dict) -> csr_matrix:
        """The sparse graph of ``edges`` plus the virtual start node (the last row, n) joined
        to ``starts``; a zero cost would vanish from the matrix: a tiny positive one instead.

        The edges make the matrix of the first n rows and the start edges its last row,
        appended in sorted order: the same canonical matrix as one built from all of them
        at once, without copying the edge arrays once more."""
        n = self.n_states
        src, dst, cost = edges
        keys = np.fromiter(starts.keys(), dtype=np.int64, count=len(starts))
        vals = np.fromiter(starts.values(), dtype=float, count=len(starts))
        order = np.argsort(keys, kind="stable")  # the keys are distinct
        base = csr_matrix((np.maximum(cost, 1e-12), (src, dst)), shape=(n + 1, n + 1))
        base.sum_duplicates()  # canonical: sorted indices, no duplicates
        if base.nnz + len(keys) >= np.iinfo(base.indices.dtype).max:
            return csr_matrix((np.maximum(np.concatenate([cost, vals]), 1e-12),
                               (np.concatenate([src, np.full(len(keys), n)]),
                                np.concatenate([dst, keys]))), shape=(n + 1, n + 1))
        indptr = base.indptr.copy()
        indptr[-1] += len(keys)
        return csr_matrix((np.concatenate([base.data, np.maximum(vals[order], 1e-12)]),
                           np.concatenate([base.indices, keys[order].astype(base.indices.dtype)]),
                           indptr), shape=(n + 1, n + 1))

    def shortest(self, shapes, starts: dict, turn_cost_m_per_rad: float,
                 reconfiguration_cost_m: float):
        """Dijkstra from a virtual start node joined to the states ``starts`` ({flat index:
        cost}); returns (distance to every state (inf where unreached), predecessor array,
        the virtual node's index)."""
        return self._dijkstra(self.edges(shapes, turn_cost_m_per_rad, reconfiguration_cost_m),
                              starts)

    def position_distances(self, shapes, sources) -> np.ndarray:
        """Driven metres from the lattice points ``sources`` (flat J NX + I) to every
        lattice point, through the points some state of ``shapes`` holds free, with the
        lattice's drive steps, (NY, NX) (inf where none leads): a lower bound of every
        path's metres, turns and shapes aside."""
        NY, NX = self.shape
        sources = np.unique(np.asarray(sources, dtype=np.int64))
        return dijkstra(self._position_graph(shapes), directed=True, indices=sources,
                        min_only=True).reshape(NY, NX)

    def _position_graph(self, shapes):
        """The graph of :meth:`position_distances` (cached with the edges)."""
        key = ("positions", tuple(shapes))
        graph = self._edges.get(key)
        if graph is not None:
            return graph
        masks = self.masks()
        NY, NX = self.shape
        ok = masks.free[list(shapes)].any(axis=(0, 1))
        src, dst, cost = [], [], []
        for h in range(self.H):
            di, dj = (int(v) for v in self.steps[h])
            j0, j1 = max(0, -dj), NY - max(0, dj)
            i0, i1 = max(0, -di), NX - max(0, di)
            jj, ii = np.nonzero(ok[j0:j1, i0:i1] & ok[j0 + dj:j1 + dj, i0 + di:i1 + di])
            jj, ii = jj + j0, ii + i0
            src.append(jj * NX + ii)
            dst.append((jj + dj) * NX + ii + di)
            cost.append(np.full(len(jj), float(self.step_m[h])))
        graph = csr_matrix((np.concatenate(cost), (np.concatenate(src), np.concatenate(dst))),
                           shape=(NY * NX, NY * NX))
        self._edges[key] = graph
        return graph

    def shortest_towards(self, shapes, starts: dict, goals: np.ndarray,
                         turn_cost_m_per_rad: float, reconfiguration_cost_m: float):
        """:meth:`shortest` with the same cheapest cost to the states ``goals``, searched
        only near the way there: a path costing at most L passes only lattice points whose
        driven-metre bounds from the starts and to the goals (:meth:`position_distances`)
        sum to at most L; the search keeps those points and stops at L, from
        ``BOUND_FACTOR`` x the bound plus ``BOUND_SLACK_M`` (plus one reconfiguration),
        doubling L until a goal state lies within it (then its cost is the cheapest). The
        search is A* (:func:`planner.astar.astar`) guided by the driven metres to the goals,
        which no path undercuts: it stops at the first goal state it settles and opens only
        the states whose cost plus that bound is below the goal's. The distances and
        predecessors are those of the states it reached (tentative where it did not settle
        them), enough to follow the path back from the goal."""
        NY, NX = self.shape
        keys = np.fromiter(starts.keys(), dtype=np.int64, count=len(starts))
        goals = np.asarray(goals, dtype=np.int64)
        to_start = self.position_distances(shapes, keys % (NY * NX))
        to_goal = self.position_distances(shapes, goals % (NY * NX))
        bound = to_start + to_goal
        low = float(bound.min())
        if not math.isfinite(low):  # no lattice point leads from a start to a goal
            n = self.n_states
            return np.full(n + 1, np.inf), np.full(n + 1, NO_PREDECESSOR, dtype=np.int32), n
        limit = BOUND_FACTOR * low + BOUND_SLACK_M + reconfiguration_cost_m
        reachable = np.isfinite(bound)
        n = self.n_states  # the virtual start node
        h = np.append(np.tile(to_goal.reshape(-1), n // (NY * NX)), 0.0)
        goal = np.zeros(n + 1, dtype=bool)
        goal[goals] = True
        while True:
            keep = bound <= limit
            last = bool(keep[reachable].all())
            edges = self._edge_arrays(shapes, turn_cost_m_per_rad, reconfiguration_cost_m, keep)
            dist, pred, reached = astar(self._graph(edges, starts), h, n, goal,
                                        np.inf if last else limit)
            if last or reached >= 0:
                return dist, pred, n
            limit *= 2.0
