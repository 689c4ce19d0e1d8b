"""An occupancy grid built from the robot's own scans (log-odds, known pose).

Every beam of a scan runs from the sensor to its hit: the cells it crosses before the hit
cell are evidence of free space, the hit cell of an obstacle. Each cell holds the log-odds
of being occupied, starting at 0 (unknown, probability 1/2); a scan adds
``occupied_log_odds`` to every cell holding a hit and ``free_log_odds`` (negative) once to
every other cell its beams cross, and the sum is clamped to ``[-clamp, clamp]``. A cell is
*occupied* when its log-odds is above ``occupied_threshold``: unknown and free cells both
count as free for planning.

With ``hit_subdivision`` k > 1 the grid also keeps where in its cell each hit lay, on a
raster k times finer (:meth:`OccupancyGrid.hit_raster`): the hits of the cells that are
occupied now, a map of the scan points themselves to within r / k rather than whole cells.

A planar scanner's beam sweeps the body's whole height band, so every cell it crosses is
free at every height. A scan of tilted beams projected to the floor (a multi-layer scanner
whose hits in the band become the points) is not: a beam that passes 0.3 m above a 5 cm
plank and ends on the wall behind crosses the plank's cells in the plane without saying
anything about the plank. Given the hits' heights and the sensor's, :meth:`integrate`
follows each beam's height along its projection: a cell holding hits is free evidence only
where the beam runs no higher than the highest hit seen in it (:attr:`OccupancyGrid.top`;
that low, it would have hit what was seen), and the first hit in a cell lower than every
beam that called it free so far (:attr:`OccupancyGrid.low`) voids that evidence (the
cell's log-odds restart from 0, unknown), so that it is occupied at once.
"""

from __future__ import annotations

import math

import numpy as np

BEAM_SAMPLE_FRACTION = 1.0
"""Beams are sampled every this many cells (a cell a beam only clips may be missed)."""

HIT_STANDOFF_FRACTION = 0.5
"""A beam's free samples stop this fraction of a cell short of its hit (the hit cell and
the half cell before it are not called free by their own beam)."""


class OccupancyGrid:
    """Log-odds occupancy grid over a fixed rectangle of the plane.

    Args:
        bounds: (x0, y0, x1, y1) m; points outside are ignored.
        resolution_m: cell size, m.
        occupied_log_odds: added to a cell holding a hit (> 0).
        free_log_odds: added to a cell a beam crosses before its hit (< 0).
        clamp: the log-odds stay within [-clamp, clamp] (> 0).
        occupied_threshold: a cell is occupied above this log-odds.
        hit_subdivision: k, an integer >= 1: with k > 1 the hits are also kept on a raster of
            cells resolution_m / k (:meth:`hit_raster`).

    Row j, column i covers ``origin + ([i, i+1], [j, j+1]) * resolution_m``.
    """

    def __init__(self, bounds, resolution_m: float, occupied_log_odds: float = 0.85,
                 free_log_odds: float = -0.4, clamp: float = 4.0,
                 occupied_threshold: float = 0.0, hit_subdivision: int = 1) -> None:
        b = np.asarray(bounds, dtype=float).reshape(-1)
        if b.size != 4 or not np.isfinite(b).all() or not (b[2] > b[0] and b[3] > b[1]):
            raise ValueError(f"bounds must be (x0, y0, x1, y1) with x1 > x0 and y1 > y0, "
                             f"got {bounds!r}")
        if not resolution_m > 0:
            raise ValueError(f"resolution_m must be > 0, got {resolution_m!r}")
        if not occupied_log_odds > 0 or not free_log_odds < 0 or not clamp > 0:
            raise ValueError(f"expected occupied_log_odds > 0, free_log_odds < 0, clamp > 0; "
                             f"got {occupied_log_odds!r}, {free_log_odds!r}, {clamp!r}")
        if isinstance(hit_subdivision, bool) or int(hit_subdivision) != hit_subdivision or \
                hit_subdivision < 1:
            raise ValueError(f"hit_subdivision must be an integer >= 1, got {hit_subdivision!r}")
        self.r = float(resolution_m)
        self.origin = (float(b[0]), float(b[1]))
        self.nx = max(int(math.ceil((b[2] - b[0]) / self.r - 1e-9)), 1)
        self.ny = max(int(math.ceil((b[3] - b[1]) / self.r - 1e-9)), 1)
        self.l_occ, self.l_free = float(occupied_log_odds), float(free_log_odds)
        self.clamp, self.threshold = float(clamp), float(occupied_threshold)
        self.log_odds = np.zeros((self.ny, self.nx), dtype=np.float32)
        self.occupied = np.zeros((self.ny, self.nx), dtype=bool)
        self._mark = np.zeros(self.ny * self.nx + 1, dtype=bool)
        self.k = int(hit_subdivision)
        self.hits = (np.zeros((self.ny * self.k, self.nx * self.k), dtype=bool)
                     if self.k > 1 else None)
        self.top = np.full(self.ny * self.nx + 1, -np.inf, dtype=np.float32)
        """Per flat cell (and the spare last one), the highest hit height seen in it, m
        (-inf: none; +inf: marked occupied without a height, which any beam may clear)."""
        self.low = np.full(self.ny * self.nx + 1, np.inf, dtype=np.float32)
        """Per flat cell, the lowest height at which a beam crossed it, m (+inf: none, or
        no heights given)."""
        self.scans = 0

    @property
    def shape(self) -> tuple[int, int]:
        return self.ny, self.nx

    def cells(self, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(row j, column i, inside) of points (N, 2)."""
        i = np.floor((xy[:, 0] - self.origin[0]) / self.r).astype(np.int64)
        j = np.floor((xy[:, 1] - self.origin[1]) / self.r).astype(np.int64)
        return j, i, (i >= 0) & (i < self.nx) & (j >= 0) & (j < self.ny)

    def _keep_hits(self, xy: np.ndarray, j: np.ndarray, i: np.ndarray, inside: np.ndarray
                   ) -> None:
        """Mark the fine cells of the points ``xy`` (N, 2) whose cells (j, i) lie inside:
        the fine cell is found within the point's own cell, so that the two agree."""
        if self.hits is None or not inside.any():
            return
        k, xy, j, i = self.k, xy[inside], j[inside], i[inside]
        fi = np.clip(np.floor(((xy[:, 0] - self.origin[0]) / self.r - i) * k), 0, k - 1)
        fj = np.clip(np.floor(((xy[:, 1] - self.origin[1]) / self.r - j) * k), 0, k - 1)
        self.hits[j * k + fj.astype(np.int64), i * k + fi.astype(np.int64)] = True

    def hit_raster(self) -> tuple[np.ndarray, float]:
        """(grid[ny k, nx k] bool, cell size m): the fine cells holding a hit of a cell
        that is occupied now (a cell that turns free forgets its hits; one marked occupied
        without a hit, by :meth:`mark_occupied`'s dilation, adds none). Same
        origin as the grid. ValueError without ``hit_subdivision`` > 1."""
        if self.hits is None:
            raise ValueError("hit_raster() needs an OccupancyGrid made with "
                             "hit_subdivision > 1")
        k = self.k
        occ = np.repeat(np.repeat(self.occupied, k, axis=0), k, axis=1)
        return self.hits & occ, self.r / k

    def probability(self) -> np.ndarray:
        """P(occupied) of every cell, (ny, nx) float (0.5 where never seen)."""
        return 1.0 / (1.0 + np.exp(-self.log_odds.astype(float)))

    def known(self) -> np.ndarray:
        """Cells some beam has updated, (ny, nx) bool."""
        return self.log_odds != 0

    def integrate(self, sensor_xy, points, heights=None, sensor_height_m=None
                  ) -> tuple[np.ndarray, np.ndarray]:
        """Fuse one scan: beams from ``sensor_xy`` to each hit ``points`` (N, 2), world m.

        ``heights`` (N,) m: the hits' heights above the floor, with ``sensor_height_m`` the
        sensor's (both or neither): the beams are straight lines between the two in 3-D;
        a cell with hits counts as free only where a beam runs no higher than its highest
        hit, and a hit below every beam that crossed its cell voids their free evidence
        (see the module docstring). Without them every beam sweeps the whole band (a
        planar scanner): every crossed cell is free evidence.

        Returns the flat indices of the cells that became occupied and of those that became
        free (for the planner's replanning test).
        """
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        ox, oy = float(sensor_xy[0]), float(sensor_xy[1])
        if (heights is None) != (sensor_height_m is None):
            raise ValueError("give the hits' heights and the sensor height together, or "
                             "neither")
        if heights is not None:
            heights = np.asarray(heights, dtype=float).reshape(-1)
            if len(heights) != len(pts):
                raise ValueError(f"heights: expected {len(pts)} (one per point), got "
                                 f"{len(heights)}")
            sensor_height_m = float(sensor_height_m)
        self.scans += 1
        if len(pts) == 0:
            return np.zeros(0, np.int64), np.zeros(0, np.int64)
        d = np.hypot(pts[:, 0] - ox, pts[:, 1] - oy) / self.r  # in cells
        free_len = d - HIT_STANDOFF_FRACTION
        # each beam's own samples only (not all padded to the longest): beam b holds the
        # samples k = 0, 1, ... while k * BEAM_SAMPLE_FRACTION < free_len[b]
        count = np.ceil(np.maximum(free_len, 0.0) / BEAM_SAMPLE_FRACTION).astype(np.int64)
        first = (np.cumsum(count) - count).astype(np.float32)  # exact below 2**24 samples
        n = int(count.sum())
        k = (np.arange(n, dtype=np.float32) - np.repeat(first, count)) * \
            np.float32(BEAM_SAMPLE_FRACTION)
        with np.errstate(invalid="ignore", divide="ignore"):
            ux = np.where(d > 0, (pts[:, 0] - ox) / (d * self.r), 0.0).astype(np.float32)
            uy = np.where(d > 0, (pts[:, 1] - oy) / (d * self.r), 0.0).astype(np.float32)
        sx, sy = (ox - self.origin[0]) / self.r, (oy - self.origin[1]) / self.r
        cx = np.float32(sx) + np.repeat(ux, count) * k
        cy = np.float32(sy) + np.repeat(uy, count) * k
        size = self.nx * self.ny
        hj, hi, hin = self.cells(pts)
        if hin.all() and 0 <= sx < self.nx and 0 <= sy < self.ny and size < 2 ** 31:
            # sensor and hits on the grid, so every sample between them (float rounding
            # aside, which the clip keeps on the grid)
            samples = np.minimum(cy.astype(np.int32), self.ny - 1) * np.int32(self.nx) + \
                np.minimum(cx.astype(np.int32), self.nx - 1)
        else:  # samples off the grid land on the spare last cell of the marks
            ok = (cx >= 0) & (cx < self.nx) & (cy >= 0) & (cy < self.ny)
            samples = np.where(ok, cy.astype(np.int64) * self.nx + cx.astype(np.int64), size)
        self._keep_hits(pts, hj, hi, hin)
        hit = hj[hin] * self.nx + hi[hin]
        void = None
        if heights is not None:
            along = k / np.repeat(np.maximum(d, 1e-9), count).astype(np.float32)
            beam_z = np.float32(sensor_height_m) + along * np.repeat(
                (heights - sensor_height_m).astype(np.float32), count)
            np.minimum.at(self.low, samples, beam_z)
            hz = heights[hin].astype(np.float32)
            void = hit[self.low[hit] > hz]  # every beam that called them free passed above
            # the highest hit of each cell (this scan's count for its own beams; a height
            # replaces the mark of :meth:`mark_occupied`), then the cells with hits take
            # only the samples where the beam runs no higher
            self.top[hit[np.isposinf(self.top[hit])]] = -np.inf
            np.maximum.at(self.top, hit, hz)
            top = self.top[samples]
            samples = samples[(beam_z <= top) | np.isneginf(top)]
        mark = self._mark
        mark[samples] = True
        mark[hit] = False  # a hit of this scan outweighs its own beams crossing the cell
        mark[size] = False
        free = np.flatnonzero(mark)
        mark[free] = False
        hit = np.unique(hit)
        flat = self.log_odds.reshape(-1)
        flat[free] = np.maximum(flat[free] + self.l_free, -self.clamp)
        if void is not None and len(void):
            flat[void] = np.maximum(flat[void], 0.0)
        flat[hit] = np.minimum(flat[hit] + self.l_occ, self.clamp)
        occ = self.occupied.reshape(-1)
        touched = np.concatenate([free, hit])
        now = flat[touched] > self.threshold
        was = occ[touched]
        occ[touched] = now
        freed = touched[~now & was]
        if self.hits is not None and len(freed):  # its hits go with it
            self.hits.reshape(self.ny, self.k, self.nx, self.k)[
                freed // self.nx, :, freed % self.nx, :] = False
        return touched[now & ~was], freed

    def mark_occupied(self, points, dilate: bool = False) -> np.ndarray:
        """Set the cells holding ``points`` to occupied (log-odds at least just above the
        threshold), with ``dilate`` also their eight neighbours; returns the flat indices
        that changed."""
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        self._keep_hits(pts, *self.cells(pts))
        if dilate and len(pts):
            step = np.array([-self.r, 0.0, self.r])
            offsets = np.stack(np.meshgrid(step, step), axis=-1).reshape(-1, 2)
            pts = (pts[:, None, :] + offsets[None, :, :]).reshape(-1, 2)
        j, i, inside = self.cells(pts)
        idx = np.unique(j[inside] * self.nx + i[inside])
        occ = self.occupied.reshape(-1)
        changed = idx[~occ[idx]]
        flat = self.log_odds.reshape(-1)
        flat[idx] = np.maximum(flat[idx], min(self.threshold + self.l_occ, self.clamp))
        occ[idx] = True
        # without a height, a cell no hit has reached yet may be cleared by any beam (as a
        # planar scan's), so that a marking made to agree with one scan does not stay
        no_top = idx[np.isneginf(self.top[idx])]
        self.top[no_top] = np.inf
        return changed

    def centres(self, flat: np.ndarray) -> np.ndarray:
        """Centres of cells given by flat index, (K, 2) m."""
        j, i = np.divmod(np.asarray(flat, dtype=np.int64), self.nx)
        return np.stack([self.origin[0] + (i + 0.5) * self.r,
                         self.origin[1] + (j + 0.5) * self.r], axis=1)
