"""The oracle: a global planner with the full map.

A* over an occupancy grid inflated once per configuration (by half the shape's width plus
d_s: the corridor a shape needs when it drives along its axis), one layer per shape, with
reconfiguration edges between the layers at every cell free in both. It ignores turning room
(a long shape may not be able to turn where its layer is free), so its path length is a lower
bound: the reference for every other planner's path-length ratio. It also answers "is this
goal reachable at all, and in which shapes".
"""

from __future__ import annotations

import heapq
import math
import numbers
from dataclasses import dataclass

import numpy as np

from planner.base import Planner
from planner.footprint import as_catalogue
from planner.geometry import body_heading
from planner.observation import Decision, Observation, PlannerState, Reason

SQRT2 = math.sqrt(2.0)


def inflate(grid: np.ndarray, radius_cells: float) -> np.ndarray:
    """Dilate occupied cells by a disc of ``radius_cells`` (cells), (ny, nx) bool."""
    occ = np.asarray(grid, dtype=bool)
    r = int(math.floor(radius_cells))
    out = occ.copy()
    ny, nx = occ.shape
    for dj in range(-r, r + 1):
        for di in range(-r, r + 1):
            if (dj == 0 and di == 0) or dj * dj + di * di > radius_cells * radius_cells:
                continue
            src = occ[max(0, -dj):ny - max(0, dj), max(0, -di):nx - max(0, di)]
            out[max(0, dj):ny - max(0, -dj), max(0, di):nx - max(0, -di)] |= src
    return out


@dataclass
class OraclePath:
    """A planned path: cell-centre points (M, 2) m, the configuration on each point, its
    length in m (reconfigurations excluded) and the number of reconfigurations."""

    points: np.ndarray
    configurations: list
    length_m: float
    reconfigurations: int


class Oracle:
    """Grid A* with one layer per configuration.

    Args:
        grid: occupancy ``grid[ny, nx]`` (True = occupied).
        origin_xy: lower-left corner of cell (0, 0), m. resolution_m: cell size, m.
        catalogue: the footprints. safe_distance_m: d_s added to the inflation, m.
        reconfiguration_cost_m: cost of one reconfiguration in path metres.
        configurations: the layers (default every shape in the catalogue).
    """

    def __init__(self, grid, origin_xy, resolution_m: float, catalogue,
                 safe_distance_m: float = 0.1, reconfiguration_cost_m: float = 1.0,
                 configurations=None) -> None:
        occ = np.asarray(grid, dtype=bool)
        if occ.ndim != 2 or occ.size == 0:
            raise ValueError(f"grid must be a non-empty 2-D array, got shape {occ.shape}")
        if not resolution_m > 0:
            raise ValueError(f"resolution_m must be > 0, got {resolution_m!r}")
        self.catalogue = as_catalogue(catalogue)
        self.grid = occ
        self.origin = (float(origin_xy[0]), float(origin_xy[1]))
        self.resolution = float(resolution_m)
        self.reconfiguration_cost = float(reconfiguration_cost_m)
        self.names = list(configurations) if configurations is not None else list(self.catalogue)
        for n in self.names:
            if n not in self.catalogue:
                raise ValueError(f"unknown configuration {n!r}; catalogue has "
                                 f"{', '.join(self.catalogue)}")
        self.layers = np.stack([
            inflate(occ, (0.5 * self.catalogue[n].width_m + safe_distance_m) / self.resolution)
            for n in self.names])

    @classmethod
    def from_world(cls, world, catalogue, resolution_m: float = 0.1, **kw) -> Oracle:
        """An oracle over a :class:`~planner.planar_world.PlanarWorld`'s rasterised map."""
        grid, origin, res = world.to_grid(resolution_m)
        return cls(grid, origin, res, catalogue, **kw)

    # ------------------------------------------------------------------------------------
    def cell(self, xy, what: str = "goal") -> tuple[int, int]:
        """(row j, column i) of a point; ValueError when it lies outside the grid."""
        i = int(math.floor((float(xy[0]) - self.origin[0]) / self.resolution))
        j = int(math.floor((float(xy[1]) - self.origin[1]) / self.resolution))
        ny, nx = self.grid.shape
        if not (0 <= i < nx and 0 <= j < ny):
            x1 = self.origin[0] + nx * self.resolution
            y1 = self.origin[1] + ny * self.resolution
            raise ValueError(f"{what} {tuple(float(v) for v in xy)} is outside the grid "
                             f"({self.origin[0]}, {self.origin[1]}, {x1}, {y1})")
        return j, i

    def centre(self, j: int, i: int) -> np.ndarray:
        """Centre of cell (j, i), m."""
        return np.array([self.origin[0] + (i + 0.5) * self.resolution,
                         self.origin[1] + (j + 0.5) * self.resolution])

    def plan(self, start_xy, goal_xy, start_configuration: str | None = None,
             configurations=None) -> OraclePath | None:
        """Shortest path (A*) from start to goal; the start in ``start_configuration`` (default
        any layer), using only ``configurations`` (default all layers). None if unreachable."""
        sj, si = self.cell(start_xy, "start")
        gj, gi = self.cell(goal_xy, "goal")
        use = [self.names.index(n) for n in (configurations or self.names)]
        free = ~self.layers
        ny, nx = self.grid.shape
        starts = [self.names.index(start_configuration)] if start_configuration else use
        starts = [k for k in starts if k in use and free[k, sj, si]]
        if not starts:
            return None
        r = self.resolution

        def h(j, i):
            return r * math.hypot(j - gj, i - gi)

        best: dict[tuple, float] = {}
        parent: dict[tuple, tuple | None] = {}
        heap = []
        for k in starts:
            node = (k, sj, si)
            best[node] = 0.0
            parent[node] = None
            heapq.heappush(heap, (h(sj, si), 0.0, node))
        moves = [(dj, di, r * (SQRT2 if dj and di else 1.0))
                 for dj in (-1, 0, 1) for di in (-1, 0, 1) if dj or di]
        goal_node = None
        while heap:
            _, g, node = heapq.heappop(heap)
            if g > best.get(node, math.inf):
                continue
            k, j, i = node
            if j == gj and i == gi:
                goal_node = node
                break
            for dj, di, c in moves:
                jj, ii = j + dj, i + di
                if 0 <= jj < ny and 0 <= ii < nx and free[k, jj, ii]:
                    if dj and di and not (free[k, j, ii] and free[k, jj, i]):
                        continue
                    nxt = (k, jj, ii)
                    ng = g + c
                    if ng < best.get(nxt, math.inf):
                        best[nxt] = ng
                        parent[nxt] = node
                        heapq.heappush(heap, (ng + h(jj, ii), ng, nxt))
            for kk in use:
                if kk != k and free[kk, j, i]:
                    nxt = (kk, j, i)
                    ng = g + self.reconfiguration_cost
                    if ng < best.get(nxt, math.inf):
                        best[nxt] = ng
                        parent[nxt] = node
                        heapq.heappush(heap, (ng + h(j, i), ng, nxt))
        if goal_node is None:
            return None
        nodes = []
        node = goal_node
        while node is not None:
            nodes.append(node)
            node = parent[node]
        nodes.reverse()
        pts = np.array([self.centre(j, i) for _, j, i in nodes])
        cfgs = [self.names[k] for k, _, _ in nodes]
        length = float(np.hypot(*np.diff(pts, axis=0).T).sum()) if len(pts) > 1 else 0.0
        recon = sum(1 for a, b in zip(cfgs[:-1], cfgs[1:], strict=True) if a != b)
        return OraclePath(pts, cfgs, length, recon)

    def path_length(self, start_xy, goal_xy, start_configuration: str | None = None,
                    configurations=None) -> float:
        """Length of the oracle path, m (inf if unreachable)."""
        path = self.plan(start_xy, goal_xy, start_configuration, configurations)
        return math.inf if path is None else path.length_m

    def reachable(self, start_xy, goal_xy) -> dict[str, bool]:
        """For each configuration alone (no reconfiguration): can it reach the goal?
        The key ``"any"`` says whether the goal is reachable with reconfigurations."""
        out = {}
        for name in self.names:
            out[name] = self.plan(start_xy, goal_xy, name, [name]) is not None
        out["any"] = self.plan(start_xy, goal_xy) is not None
        return out

    def shapes_needed(self, start_xy, goal_xy, start_configuration: str | None = None) -> list:
        """Configurations used along the best path with reconfigurations (empty if none)."""
        path = self.plan(start_xy, goal_xy, start_configuration)
        return [] if path is None else list(dict.fromkeys(path.configurations))


class OraclePlanner(Planner):
    """Follows the oracle path: each decision advances ``step_m`` along it, in the path's
    configuration. It plans once at :meth:`reset` from the map it was given; it does not use
    the scan and does not check turning room, so a long shape may collide when it turns."""

    name = "oracle"

    def __init__(self, catalogue, params=None, seed: int = 0, grid=None, origin_xy=(0.0, 0.0),
                 resolution_m: float = 0.1, world=None, step_m: float = 0.3,
                 reconfiguration_cost_m: float = 1.0) -> None:
        super().__init__(catalogue, params, seed)
        if grid is None and world is None:
            raise ValueError("the oracle planner needs the map: pass grid=... (with origin_xy "
                             "and resolution_m) or world=...")
        if world is not None:
            grid, origin_xy, resolution_m = world.to_grid(resolution_m)
        self.oracle = Oracle(grid, origin_xy, resolution_m, self.catalogue,
                             self.params.safe_distance_m, reconfiguration_cost_m)
        if isinstance(step_m, bool) or not isinstance(step_m, numbers.Real) or \
                not math.isfinite(step_m) or step_m <= 0:
            raise ValueError(f"step_m must be a finite number > 0, got {step_m!r}")
        self.step_m = float(step_m)
        self.path: OraclePath | None = None

    def reset(self, start_pose, goal_xy, configuration=None) -> None:
        super().reset(start_pose, goal_xy, configuration)
        self.home = configuration or self.catalogue.travelling
        self.path = self.oracle.plan(start_pose[:2], goal_xy, self.home)
        self._index = 0

    def decide(self, obs: Observation) -> Decision:
        q = obs.position
        if self.path is None or math.dist(q, self.goal) <= self.params.goal_tolerance_m:
            reason = "unreachable" if self.path is None else Reason.GOAL_REACHED.value
            dec = Decision((obs.pose[0], obs.pose[1]), obs.configuration, self.state,
                           obs.pose[2], reason, target_goal=tuple(self.goal),
                           index=self.decision_count)
            self.decision_count += 1
            return dec
        pts, cfgs = self.path.points, self.path.configurations
        k = self._index
        travelled = 0.0
        last = q
        while k + 1 < len(pts):
            seg = math.dist(last, pts[k + 1])
            if cfgs[k + 1] != obs.configuration and k + 1 > self._index:
                k += 1
                break
            if travelled + seg > self.step_m and travelled > 0:
                break
            travelled += seg
            last = pts[k + 1]
            k += 1
        self._index = k
        target = self.goal if k + 1 >= len(pts) and math.dist(q, self.goal) < self.step_m \
            else pts[k]
        motion = math.atan2(target[1] - q[1], target[0] - q[0])
        body, _, _ = body_heading(motion, obs.pose[2])
        state = PlannerState.NARROW_SPACE if cfgs[k] != self.catalogue.travelling \
            else PlannerState.REACHING_GOAL
        if state != self.state:
            self._record(state, "oracle_path", q)
        dec = Decision((float(target[0]), float(target[1])), cfgs[k], self.state, body,
                       target_goal=tuple(self.goal), index=self.decision_count)
        self.decision_count += 1
        return dec
