"""A state lattice over (x, y, heading, shape) with the robot's own motion model.

The robot's motions are the ones :meth:`planner.planar_world.PlanarWorld.step` executes:
turn in place, reconfigure in place, drive straight forwards or backwards along its axis.
The lattice is made of

- positions: the centres of the occupancy grid's cells, shifted by one sub-cell offset so
  that the start position is a lattice point exactly;
- headings: ``n`` directions of integer cell steps (16: the 8 compass directions plus the
  (2, 1) knight steps; 32: also (4, 1) and (4, 3)), so that a drive along a heading ends on
  a lattice point again and the robot faces exactly the lattice heading;
- shapes: the catalogue's configurations.

Edges: a drive one step (the heading's cell vector) forwards or backwards; a turn in place
to the neighbouring heading; a reconfiguration in place. A state is free when its footprint,
grown by a margin, overlaps no occupied cell (a cell counts as a whole square, so the true
clearance is never smaller than the margin); a turn when every footprint it sweeps is free;
a reconfiguration when the catalogue's sweep envelope (``FootprintCatalogue.sweep``) is
free at that heading. A drive step is shorter than every footprint, so the area it sweeps
is the union of its two end footprints: both ends free make it free.

Each (shape, heading) mask is one pass over the grid: the footprint's kernel (the cells it
touches, grown by the margin) is split into row runs and each run is a difference of row
prefix sums, so the cost does not grow with the kernel's width. The search is Dijkstra
(``scipy.sparse.csgraph``) over the free states.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from planner.footprint import Footprint

HEADING_STEPS = {
    8: ((1, 0), (1, 1)),
    16: ((1, 0), (2, 1), (1, 1), (1, 2)),
    32: ((1, 0), (4, 1), (2, 1), (4, 3), (1, 1), (3, 4), (1, 2), (1, 4)),
}
"""Cell steps (di, dj) of the headings in the first quadrant, per heading count; the other
quadrants are these turned by 90 deg. With 32 the largest angle between neighbours is
14.0 deg, with 16 26.6 deg."""

TURN_SAMPLE_M = 0.02
"""A turn's footprints are sampled so that no part moves more than this between samples;
the margin of each sample is grown by half of it (every pose in between is covered), m."""


def heading_steps(count: int) -> np.ndarray:
    """The (di, dj) cell steps of ``count`` headings, counter-clockwise from +x, (count, 2)."""
    if count not in HEADING_STEPS:
        raise ValueError(f"headings must be one of {sorted(HEADING_STEPS)}, got {count!r}")
    quad = np.array(HEADING_STEPS[count], dtype=int)
    out = [quad]
    for _ in range(3):
        quad = np.stack([-quad[:, 1], quad[:, 0]], axis=1)
        out.append(quad)
    return np.vstack(out)


def _box_distance(px, py, hx, hy):
    """Distance of local points to an axis-aligned box centred at 0 (0 inside)."""
    qx = np.maximum(np.abs(px) - hx, 0.0)
    qy = np.maximum(np.abs(py) - hy, 0.0)
    return np.sqrt(qx * qx + qy * qy)


def rect_square_distance(cx, cy, theta, hx, hy, sx, sy, half):
    """Distance between rectangles (centre (cx, cy), heading ``theta``, half extents hx, hy)
    and axis-aligned squares (centre (sx, sy), half side ``half``), broadcast; 0 when they
    overlap. Separating axes for the overlap, else the nearest corner of either one."""
    c, s = np.cos(theta), np.sin(theta)
    dx, dy = sx - cx, sy - cy
    ac, as_ = np.abs(c), np.abs(s)
    overlap = ((np.abs(dx) <= half + ac * hx + as_ * hy)
               & (np.abs(dy) <= half + as_ * hx + ac * hy)
               & (np.abs(dx * c + dy * s) <= hx + half * (ac + as_))
               & (np.abs(-dx * s + dy * c) <= hy + half * (ac + as_)))
    best = None
    for ex, ey in ((1, 1), (1, -1), (-1, 1), (-1, -1)):
        # a square's corner against the rectangle (in its frame)
        qx, qy = dx + ex * half, dy + ey * half
        d1 = _box_distance(qx * c + qy * s, -qx * s + qy * c, hx, hy)
        # a rectangle's corner against the square
        rx = -dx + ex * hx * c - ey * hy * s
        ry = -dy + ex * hx * s + ey * hy * c
        d2 = _box_distance(rx, ry, half, half)
        d = np.minimum(d1, d2)
        best = d if best is None else np.minimum(best, d)
    return np.where(overlap, 0.0, best)


def kernel(footprint: Footprint, headings, margin_m: float, resolution_m: float,
           delta_xy=(0.0, 0.0)) -> tuple[np.ndarray, int]:
    """The cells within ``margin_m`` of the footprint placed at any of ``headings`` (rad) on a
    lattice point that lies ``delta_xy`` (m) from its cell's centre: (bool kernel (2k+1,
    2k+1) indexed [dj + k, di + k], k)."""
    r = float(resolution_m)
    headings = np.atleast_1d(np.asarray(headings, dtype=float))
    reach = footprint.bounding_radius_m + margin_m + r
    k = int(math.ceil(reach / r)) + 1
    off = np.arange(-k, k + 1) * r
    sx = off[None, None, :] - delta_xy[0]
    sy = off[None, :, None] - delta_xy[1]
    th = headings[:, None, None]
    ox, oy = footprint.offset_m
    cx = np.cos(th) * ox - np.sin(th) * oy
    cy = np.sin(th) * ox + np.cos(th) * oy
    hx, hy = footprint.half_extent_m
    d = rect_square_distance(cx, cy, th, hx, hy, sx, sy, 0.5 * r)
    return (d <= margin_m).any(axis=0), k


def kernels(footprint: Footprint, headings, margin_m: float, resolution_m: float,
            delta_xy=(0.0, 0.0)) -> tuple[np.ndarray, int]:
    """:func:`kernel` of one heading each, for many headings at once: ((K, 2k+1, 2k+1), k)."""
    r = float(resolution_m)
    th = np.atleast_1d(np.asarray(headings, dtype=float))[:, None, None]
    k = int(math.ceil((footprint.bounding_radius_m + margin_m + r) / r)) + 1
    off = np.arange(-k, k + 1) * r
    sx = off[None, None, :] - delta_xy[0]
    sy = off[None, :, None] - delta_xy[1]
    ox, oy = footprint.offset_m
    cx = np.cos(th) * ox - np.sin(th) * oy
    cy = np.sin(th) * ox + np.cos(th) * oy
    hx, hy = footprint.half_extent_m
    return rect_square_distance(cx, cy, th, hx, hy, sx, sy, 0.5 * r) <= margin_m, k


class RowPrefix:
    """Row prefix sums of a padded occupancy grid: any kernel's collision mask in one pass
    per kernel row run. Cells outside the grid count as occupied."""

    def __init__(self, occupied: np.ndarray, pad: int) -> None:
        occ = np.pad(np.asarray(occupied, dtype=bool), pad, constant_values=True)
        self.pad = pad
        self.shape = occupied.shape
        self.sums = np.zeros((occ.shape[0], occ.shape[1] + 1), dtype=np.int32)
        np.cumsum(occ, axis=1, out=self.sums[:, 1:])

    @staticmethod
    def runs(kern: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The kernel's row runs: (row a, first column, one past the last), arrays."""
        padded = np.zeros((kern.shape[0], kern.shape[1] + 2), dtype=np.int8)
        padded[:, 1:-1] = kern
        step = np.diff(padded, axis=1)
        a0, b0 = np.nonzero(step == 1)
        _, b1 = np.nonzero(step == -1)
        return a0, b0, b1

    def blocked(self, kern: np.ndarray, k: int, where: np.ndarray | None = None) -> np.ndarray:
        """(ny, nx) bool: the kernel placed at each cell touches an occupied cell; with
        ``where`` (bool (ny, nx)) only those cells are tested (the others read True)."""
        ny, nx = self.shape
        p = self.pad
        if k > p:
            raise ValueError(f"kernel half size {k} exceeds the grid padding {p}")
        if where is not None:
            jj, ii = np.nonzero(where)
            hit = np.zeros(len(jj), dtype=bool)
            flat = self.sums.ravel()
            width = self.sums.shape[1]
            base = (jj + p - k) * width + (ii + p - k)
            for a, b0, b1 in zip(*self.runs(kern), strict=True):
                row = base + a * width
                hit |= flat[row + b1] > flat[row + b0]
            out = np.ones((ny, nx), dtype=bool)
            out[jj, ii] = hit
            return out
        out = np.zeros((ny, nx), dtype=bool)
        for a, b0, b1 in zip(*self.runs(kern), strict=True):
            rows = self.sums[p + a - k:p + a - k + ny]
            out |= rows[:, p + b1 - k:p + b1 - k + nx] > rows[:, p + b0 - k:p + b0 - k + nx]
        return out


@dataclass
class LatticeMasks:
    """Free masks of one lattice (one sub-cell offset).

    Attributes:
        free: (S, H, ny, nx) the state's footprint is free.
        turn: (S, H, ny, nx) the turn from heading h to h + 1 is free (both ends too).
        sweep: {(a, b): (H, ny, nx)} the change a -> b is free (both shapes too).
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
    """

    def __init__(self, grid, origin_xy, resolution_m: float, catalogue, names,
                 margin_m: float, headings: int = 32) -> None:
        self.grid = np.asarray(grid, dtype=bool)
        self.origin = (float(origin_xy[0]), float(origin_xy[1]))
        self.r = float(resolution_m)
        self.catalogue = catalogue
        self.names = list(names)
        self.margin = float(margin_m)
        self.steps = heading_steps(headings)
        self.H = len(self.steps)
        self.thetas = np.arctan2(self.steps[:, 1], self.steps[:, 0])
        self.step_m = self.r * np.hypot(self.steps[:, 0], self.steps[:, 1])
        longest = max(self.step_m)
        for n in self.names:
            fp = catalogue[n]
            if fp.length_m < longest:
                raise ValueError(f"configuration {n!r} is {fp.length_m:.3f} m long, shorter "
                                 f"than the lattice's longest drive step {longest:.3f} m; "
                                 f"use a finer resolution_m or fewer headings")
        radius = max(catalogue.sweep(a, b).bounding_radius_m
                     for a in self.names for b in self.names)
        pad = int(math.ceil((radius + self.margin + TURN_SAMPLE_M) / self.r)) + 4
        self.prefix = RowPrefix(self.grid, pad)
        self._masks: dict = {}

    # ------------------------------------------------------------------------------------
    def _mask(self, footprint, headings, margin, delta, cache, where=None,
              given=None) -> np.ndarray:
        """Free mask of one kernel (cached by the kernel's cells and ``where``); ``given``:
        the kernel and its half size, already computed."""
        kern, k = given or kernel(footprint, headings, margin, self.r, delta)
        key = (kern.tobytes(), kern.shape, None if where is None else where.tobytes())
        hit = cache.get(key)
        if hit is None:
            hit = ~self.prefix.blocked(kern, k, where)
            cache[key] = hit
        return hit

    def masks(self, delta=(0.0, 0.0)) -> LatticeMasks:
        """The free masks for lattice points ``delta`` (m) from the cell centres (cached)."""
        key = (round(float(delta[0]), 9), round(float(delta[1]), 9))
        if key in self._masks:
            return self._masks[key]
        cache: dict = {}
        S, H = len(self.names), self.H
        ny, nx = self.grid.shape
        free = np.zeros((S, H, ny, nx), dtype=bool)
        turn = np.zeros((S, H, ny, nx), dtype=bool)
        for s, name in enumerate(self.names):
            fp = self.catalogue[name]
            kerns, k = kernels(fp, self.thetas, self.margin, self.r, key)
            for h in range(H):
                free[s, h] = self._mask(fp, None, None, key, cache, given=(kerns[h], k))
            for h in range(H):
                t0 = self.thetas[h]
                gap = (self.thetas[(h + 1) % H] - t0) % (2 * math.pi)
                n = max(int(math.ceil(gap * fp.bounding_radius_m / TURN_SAMPLE_M)), 1)
                samples = t0 + gap * np.arange(n + 1) / n
                ends = free[s, h] & free[s, (h + 1) % H]
                turn[s, h] = ends & self._mask(fp, samples, self.margin + 0.5 * TURN_SAMPLE_M,
                                               key, cache, ends)
        sweep = {}
        for a, na in enumerate(self.names):
            for b, nb in enumerate(self.names):
                if a == b:
                    continue
                env = self.catalogue.sweep(na, nb)
                both = free[a] & free[b]
                kerns, k = kernels(env, self.thetas, self.margin, self.r, key)
                sweep[(a, b)] = np.stack([
                    both[h] & self._mask(env, None, None, key, cache, both[h], (kerns[h], k))
                    for h in range(H)])
        out = LatticeMasks(free, turn, sweep)
        self._masks[key] = out
        return out

    # ------------------------------------------------------------------------------------
    def state_index(self, s, h, j, i):
        """Flat index of states (shape s, heading h, row j, column i)."""
        ny, nx = self.grid.shape
        return ((np.asarray(s) * self.H + h) * ny + j) * nx + i

    def decode(self, index):
        """(s, h, j, i) of flat state indices."""
        ny, nx = self.grid.shape
        index = np.asarray(index)
        i = index % nx
        j = (index // nx) % ny
        h = (index // (nx * ny)) % self.H
        s = index // (nx * ny * self.H)
        return s, h, j, i

    def edges(self, masks: LatticeMasks, shapes, turn_cost_m_per_rad: float,
              reconfiguration_cost_m: float):
        """(source, target, cost) arrays of the lattice's edges among ``shapes`` (indices)."""
        ny, nx = self.grid.shape
        src, dst, cost = [], [], []

        def add(a_idx, b_idx, c, both=True):
            src.append(a_idx)
            dst.append(b_idx)
            cost.append(np.full(len(a_idx), c))
            if both:
                src.append(b_idx)
                dst.append(a_idx)
                cost.append(np.full(len(a_idx), c))

        for s in shapes:
            for h in range(self.H):
                di, dj = (int(v) for v in self.steps[h])
                f = masks.free[s, h]
                # drive: (j, i) -> (j + dj, i + di), both ends free (forwards; reversed: back)
                j0, j1 = max(0, -dj), ny - max(0, dj)
                i0, i1 = max(0, -di), nx - max(0, di)
                ok = f[j0:j1, i0:i1] & f[j0 + dj:j1 + dj, i0 + di:i1 + di]
                jj, ii = np.nonzero(ok)
                jj, ii = jj + j0, ii + i0
                add(self.state_index(s, h, jj, ii), self.state_index(s, h, jj + dj, ii + di),
                    float(self.step_m[h]))
                jj, ii = np.nonzero(masks.turn[s, h])
                gap = (self.thetas[(h + 1) % self.H] - self.thetas[h]) % (2 * math.pi)
                add(self.state_index(s, h, jj, ii),
                    self.state_index(s, (h + 1) % self.H, jj, ii), turn_cost_m_per_rad * gap)
        for (a, b), m in masks.sweep.items():
            if a in shapes and b in shapes:
                hh, jj, ii = np.nonzero(m)
                add(self.state_index(a, hh, jj, ii), self.state_index(b, hh, jj, ii),
                    reconfiguration_cost_m, both=False)
        if not src:
            return np.zeros(0, int), np.zeros(0, int), np.zeros(0)
        return np.concatenate(src), np.concatenate(dst), np.concatenate(cost)

    def shortest(self, masks: LatticeMasks, shapes, starts: dict, turn_cost_m_per_rad: float,
                 reconfiguration_cost_m: float):
        """Dijkstra from a virtual start node joined to the states ``starts`` ({flat index:
        cost}); returns (distance to every state (inf where unreached), predecessor array,
        the virtual node's index)."""
        n_states = len(self.names) * self.H * self.grid.size
        src, dst, cost = self.edges(masks, shapes, turn_cost_m_per_rad,
                                    reconfiguration_cost_m)
        start = n_states
        keys = np.fromiter(starts.keys(), dtype=np.int64, count=len(starts))
        vals = np.fromiter(starts.values(), dtype=float, count=len(starts))
        src = np.concatenate([src, np.full(len(keys), start)])
        dst = np.concatenate([dst, keys])
        # zero-cost edges would vanish from a sparse matrix: a tiny positive cost instead
        cost = np.concatenate([cost, np.maximum(vals, 1e-12)])
        cost = np.maximum(cost, 1e-12)
        graph = csr_matrix((cost, (src, dst)), shape=(n_states + 1, n_states + 1))
        dist, pred = dijkstra(graph, directed=True, indices=start, return_predecessors=True)
        return dist, pred, start
