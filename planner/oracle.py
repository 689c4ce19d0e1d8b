"""The oracle: a global planner with the full map and the robot's own motion model.

It plans over (x, y, heading, shape) on a :class:`~planner.lattice.Lattice`: turn in place
where the footprint swept by the turn is free, reconfigure in place where the catalogue's
sweep envelope is free at that heading, drive straight forwards or backwards along the
heading. Every footprint keeps the margin (d_s) to the occupied cells, so the plan is
executable by :meth:`planner.planar_world.PlanarWorld.step` and its length is an upper bound
of the shortest executable path (near it: see planner/README.md, "Oracle"). It also answers
"is this goal reachable, and in which shapes".
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field

import numpy as np

from planner.base import Planner
from planner.footprint import as_catalogue
from planner.geometry import wrap_angle
from planner.lattice import Lattice, kernel
from planner.observation import Decision, Observation, PlannerState, Reason

DEFAULT_HEADINGS = 32
"""Heading bins of the lattice (largest turn between neighbours 14.0 deg)."""

DEFAULT_TURN_COST_M_PER_RAD = 0.1
"""Cost of turning in place, path metres per radian: among paths of nearly equal length the
one with fewer and smaller turns wins."""

DEFAULT_GOAL_TOLERANCE_M = 0.2
"""A lattice point this near the goal ends the plan, m (``PlannerParams.goal_tolerance_m``)."""

REPLAN_POSITION_M = 0.05
"""The planner re-plans from the observed pose when it is farther than this from where the
last decision should have left it, m (never in the planar world, which executes exactly)."""

REPLAN_HEADING_RAD = math.radians(3.0)
"""... or turned more than this from the heading it should have, rad."""

MIN_MARGIN_FRACTION = 0.25
"""The clearance kept to occupied cells is d_s - resolution / 2, but at least this fraction
of d_s (a grid coarser than d_s)."""

MAX_REPLANS = 20
"""Re-plans after which the planner gives up (reports the goal unreachable from here)."""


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
    """A planned path: the lattice states from the start pose to the goal.

    Attributes:
        points: reference point of each state, (M, 2) m (the first is the start).
        headings: heading of each state, (M,) rad.
        configurations: the shape of each state.
        length_m: metres driven (turns and reconfigurations add none).
        reconfigurations: number of shape changes.
        cost: the search's cost (metres + turn cost + reconfiguration cost).
    """

    points: np.ndarray
    configurations: list
    length_m: float
    reconfigurations: int
    headings: np.ndarray = field(default_factory=lambda: np.zeros(0))
    cost: float = 0.0


class Oracle:
    """Lattice planner over (cell, heading, shape) on an occupancy grid.

    Args:
        grid: occupancy ``grid[ny, nx]`` (True = occupied).
        origin_xy: lower-left corner of cell (0, 0), m. resolution_m: cell size, m (also the
            lattice's spacing).
        catalogue: the footprints (and sweep envelopes).
        safe_distance_m: d_s, the clearance every footprint, turn and sweep keeps to the
            occupied cells, m (> 0: the planar world needs a strictly positive clearance).
        reconfiguration_cost_m: cost of one reconfiguration in path metres.
        configurations: the shapes to plan with (default every shape in the catalogue).
        headings: heading bins, 8, 16 or 32.
        turn_cost_m_per_rad: cost of turning in place, m per rad.
        goal_tolerance_m: the plan ends at the first lattice point this near the goal, m.
    """

    def __init__(self, grid, origin_xy, resolution_m: float, catalogue,
                 safe_distance_m: float = 0.1, reconfiguration_cost_m: float = 1.0,
                 configurations=None, headings: int = DEFAULT_HEADINGS,
                 turn_cost_m_per_rad: float = DEFAULT_TURN_COST_M_PER_RAD,
                 goal_tolerance_m: float = DEFAULT_GOAL_TOLERANCE_M) -> None:
        occ = np.asarray(grid, dtype=bool)
        if occ.ndim != 2 or occ.size == 0:
            raise ValueError(f"grid must be a non-empty 2-D array, got shape {occ.shape}")
        if not resolution_m > 0:
            raise ValueError(f"resolution_m must be > 0, got {resolution_m!r}")
        for label, value in (("safe_distance_m", safe_distance_m),
                             ("reconfiguration_cost_m", reconfiguration_cost_m),
                             ("turn_cost_m_per_rad", turn_cost_m_per_rad),
                             ("goal_tolerance_m", goal_tolerance_m)):
            if isinstance(value, bool) or not isinstance(value, numbers.Real) or \
                    not math.isfinite(value) or value < 0:
                raise ValueError(f"{label} must be a finite number >= 0, got {value!r}")
        if not safe_distance_m > 0:
            raise ValueError(f"safe_distance_m must be > 0, got {safe_distance_m!r}")
        self.catalogue = as_catalogue(catalogue)
        self.grid = occ
        self.origin = (float(origin_xy[0]), float(origin_xy[1]))
        self.resolution = float(resolution_m)
        self.safe_distance = float(safe_distance_m)
        self.reconfiguration_cost = float(reconfiguration_cost_m)
        self.turn_cost = float(turn_cost_m_per_rad)
        self.goal_tolerance = float(goal_tolerance_m)
        self.names = list(configurations) if configurations is not None else list(self.catalogue)
        for n in self.names:
            if n not in self.catalogue:
                raise ValueError(f"unknown configuration {n!r}; catalogue has "
                                 f"{', '.join(self.catalogue)}")
        # an occupied cell holds an obstacle somewhere in it: keeping d_s - r/2 to the cells'
        # squares keeps at least that to the obstacles, d_s on average (README, "Oracle")
        self.margin = max(self.safe_distance - 0.5 * self.resolution,
                          MIN_MARGIN_FRACTION * self.safe_distance)
        self.lattice = Lattice(occ, self.origin, self.resolution, self.catalogue, self.names,
                               self.margin, headings)
        self._searches: dict = {}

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
            raise ValueError(f"{what} {tuple(float(v) for v in xy[:2])} is outside the grid "
                             f"({self.origin[0]}, {self.origin[1]}, {x1}, {y1})")
        return j, i

    def centre(self, j: int, i: int) -> np.ndarray:
        """Centre of cell (j, i), m."""
        return np.array([self.origin[0] + (i + 0.5) * self.resolution,
                         self.origin[1] + (j + 0.5) * self.resolution])

    def _start_edges(self, masks, j0, i0, delta, shapes, heading) -> dict:
        """{state index: cost} of the lattice states the start pose joins: every free
        heading bin at no cost when the heading is unknown, else the two bins either side of
        it, reached by a turn whose swept footprints keep the margin."""
        lat = self.lattice
        out = {}
        for s in shapes:
            if heading is None:
                for h in np.flatnonzero(masks.free[s, :, j0, i0]):
                    out[int(lat.state_index(s, h, j0, i0))] = 0.0
                continue
            fp = self.catalogue[self.names[s]]
            diff = wrap_angle(lat.thetas - heading)
            for h in (int(np.argmin(np.where(diff >= 0, diff, np.inf))),
                      int(np.argmax(np.where(diff <= 0, diff, -np.inf)))):
                if not masks.free[s, h, j0, i0]:
                    continue
                turn = float(diff[h])
                n = max(int(math.ceil(abs(turn) * fp.bounding_radius_m / 0.02)), 1)
                samples = heading + turn * np.arange(n + 1) / n
                kern, k = kernel(fp, samples, self.margin + 0.01, self.resolution, delta)
                if not lat.prefix.blocked(kern, k, _one(self.grid.shape, j0, i0))[j0, i0]:
                    out[int(lat.state_index(s, h, j0, i0))] = self.turn_cost * abs(turn)
        return out

    def _search(self, start, start_configuration, configurations):
        """The Dijkstra tables from a start (cached per start and shape set)."""
        pose = np.asarray(start, dtype=float).reshape(-1)
        if pose.size not in (2, 3) or not np.isfinite(pose).all():
            raise ValueError(f"start must be (x, y) or (x, y, heading), got {start!r}")
        heading = float(pose[2]) if pose.size == 3 else None
        j0, i0 = self.cell(pose, "start")
        delta = (float(pose[0] - self.centre(j0, i0)[0]), float(pose[1] - self.centre(j0, i0)[1]))
        use = configurations or self.names
        for n in list(use) + ([start_configuration] if start_configuration else []):
            if n not in self.names:
                raise ValueError(f"unknown configuration {n!r}; the oracle plans with "
                                 f"{', '.join(self.names)}")
        shapes = sorted(self.names.index(n) for n in use)
        first = [self.names.index(start_configuration)] if start_configuration else shapes
        first = [s for s in first if s in shapes]
        key = (tuple(pose), tuple(shapes), tuple(first))
        if key not in self._searches:
            masks = self.lattice.masks(delta)
            starts = self._start_edges(masks, j0, i0, delta, first, heading)
            if not starts:
                self._searches[key] = None
            else:
                dist, pred, node = self.lattice.shortest(masks, shapes, starts, self.turn_cost,
                                                         self.reconfiguration_cost)
                self._searches[key] = (dist, pred, node, delta, pose, heading)
            if len(self._searches) > 16:
                self._searches.pop(next(iter(self._searches)))
        return self._searches[key]

    def _goal_points(self, goal_xy, delta) -> tuple[np.ndarray, np.ndarray]:
        """Rows and columns of the lattice points within the goal tolerance (else the one
        nearest the goal)."""
        gj, gi = self.cell(goal_xy, "goal")
        r = self.resolution
        k = int(math.ceil(self.goal_tolerance / r)) + 1
        ny, nx = self.grid.shape
        jj, ii = np.meshgrid(np.arange(max(gj - k, 0), min(gj + k + 1, ny)),
                             np.arange(max(gi - k, 0), min(gi + k + 1, nx)), indexing="ij")
        x = self.origin[0] + (ii + 0.5) * r + delta[0]
        y = self.origin[1] + (jj + 0.5) * r + delta[1]
        d = np.hypot(x - goal_xy[0], y - goal_xy[1])
        near = d <= self.goal_tolerance * (1 - 1e-9)
        if not near.any():
            near = d == d.min()
        return jj[near], ii[near]

    def plan(self, start_xy, goal_xy, start_configuration: str | None = None,
             configurations=None) -> OraclePath | None:
        """The cheapest executable path from the start to the goal, or None.

        Args:
            start_xy: (x, y) or the start pose (x, y, heading); without a heading the robot
                may start in any heading bin free at the start.
            goal_xy: (x, y); the path ends at the first lattice point within the goal
                tolerance.
            start_configuration: the start shape (default: any shape free at the start).
            configurations: the shapes the path may use (default all).
        """
        self.cell(goal_xy, "goal")
        found = self._search(start_xy, start_configuration, configurations)
        if found is None:
            return None
        dist, pred, node, delta, pose, heading = found
        lat = self.lattice
        gj, gi = self._goal_points(goal_xy, delta)
        shapes = sorted(self.names.index(n) for n in (configurations or self.names))
        s, h = np.meshgrid(shapes, np.arange(lat.H), indexing="ij")
        idx = lat.state_index(s.reshape(-1, 1), h.reshape(-1, 1), gj[None, :], gi[None, :])
        idx = idx.ravel()
        best = idx[np.argmin(dist[idx])]
        if not np.isfinite(dist[best]):
            return None
        chain = []
        cur = int(best)
        while cur != node and cur >= 0:
            chain.append(cur)
            cur = int(pred[cur])
        chain.reverse()
        ss, hh, jj, ii = lat.decode(np.array(chain))
        r = self.resolution
        pts = np.stack([self.origin[0] + (ii + 0.5) * r + delta[0],
                        self.origin[1] + (jj + 0.5) * r + delta[1]], axis=1)
        heads = lat.thetas[hh]
        first_heading = heads[0] if heading is None else heading
        pts = np.vstack([pose[None, :2], pts])
        heads = np.concatenate([[first_heading], heads])
        cfgs = [self.names[ss[0]]] + [self.names[k] for k in ss]
        length = float(np.hypot(*np.diff(pts, axis=0).T).sum())
        recon = sum(1 for a, b in zip(cfgs[:-1], cfgs[1:], strict=True) if a != b)
        return OraclePath(pts, cfgs, length, recon, heads, float(dist[best]))

    def path_length(self, start_xy, goal_xy, start_configuration: str | None = None,
                    configurations=None) -> float:
        """Length of the oracle path, m (inf if unreachable)."""
        path = self.plan(start_xy, goal_xy, start_configuration, configurations)
        return math.inf if path is None else path.length_m

    def reachable(self, start_xy, goal_xy, start_configuration: str | None = None
                  ) -> dict[str, bool]:
        """For each shape alone (a fixed robot starting in it): can it reach the goal? The
        key ``"any"``: can the shape-shifting robot, starting in ``start_configuration``
        (default the catalogue's travelling shape when the oracle plans with it, else any)?"""
        out = {name: self.plan(start_xy, goal_xy, name, [name]) is not None
               for name in self.names}
        first = start_configuration
        if first is None and self.catalogue.travelling in self.names:
            first = self.catalogue.travelling
        out["any"] = self.plan(start_xy, goal_xy, first) is not None
        return out

    def shapes_needed(self, start_xy, goal_xy, start_configuration: str | None = None) -> list:
        """Configurations used along the best path with reconfigurations (empty if none)."""
        path = self.plan(start_xy, goal_xy, start_configuration)
        return [] if path is None else list(dict.fromkeys(path.configurations))


def _one(shape, j, i) -> np.ndarray:
    """A (ny, nx) mask with one cell set."""
    m = np.zeros(shape, dtype=bool)
    m[j, i] = True
    return m


# ----------------------------------------------------------------------------------------
@dataclass
class _Move:
    """One decision of the executed plan and the pose it should leave the robot in."""

    target: tuple[float, float]
    heading: float
    configuration: str


def plan_moves(path: OraclePath, max_drive_m: float = math.inf) -> list[_Move]:
    """The decisions that execute a path: turns in place (consecutive turns one way merged,
    each under half a revolution), reconfigurations in place, and straight drives (steps
    along one heading in one direction merged, at most ``max_drive_m``); a turn followed by
    a drive is one decision (the world turns first, then drives)."""
    pts, heads, cfgs = path.points, path.headings, path.configurations
    moves: list[_Move] = []
    k, n = 0, len(pts)
    while k + 1 < n:
        if cfgs[k + 1] != cfgs[k]:
            moves.append(_Move(tuple(pts[k]), float(heads[k]), cfgs[k + 1]))
            k += 1
            continue
        # turns at this point (one direction, under pi in all)
        heading, total = float(heads[k]), 0.0
        while k + 1 < n and cfgs[k + 1] == cfgs[k] and np.allclose(pts[k + 1], pts[k]):
            step = wrap_angle(float(heads[k + 1]) - float(heads[k]))
            if (total and step * total < 0) or abs(total + step) >= math.pi - 1e-6:
                break
            total += step
            heading = float(heads[k + 1])
            k += 1
        # drives along that heading (one direction)
        start, sign, end = pts[k], 0.0, pts[k]
        while k + 1 < n and cfgs[k + 1] == cfgs[k] and not np.allclose(pts[k + 1], pts[k]):
            d = pts[k + 1] - pts[k]
            s = math.copysign(1.0, d[0] * math.cos(heading) + d[1] * math.sin(heading))
            if sign and (s != sign or math.dist(start, pts[k + 1]) > max_drive_m + 1e-9):
                break
            sign, end = s, pts[k + 1]
            k += 1
        moves.append(_Move((float(end[0]), float(end[1])), heading, cfgs[k]))
    return moves


class OraclePlanner(Planner):
    """Executes the oracle's plan: one decision per turn, reconfiguration or straight drive
    (merged along the plan, at most ``step_m`` each). It plans at :meth:`reset` from the map
    it was given and does not use the scan. When the observed pose is not where the last
    decision should have left it (another engine's execution error, a failed change of
    shape) it re-plans from there; with no plan it reports the goal unreachable
    (``Decision.unreachable``)."""

    name = "oracle"

    def __init__(self, catalogue, params=None, seed: int = 0, grid=None, origin_xy=(0.0, 0.0),
                 resolution_m: float = 0.1, world=None, step_m: float = 1.5,
                 reconfiguration_cost_m: float = 1.0, headings: int = DEFAULT_HEADINGS,
                 turn_cost_m_per_rad: float = DEFAULT_TURN_COST_M_PER_RAD) -> None:
        super().__init__(catalogue, params, seed)
        if grid is None and world is None:
            raise ValueError("the oracle planner needs the map: pass grid=... (with origin_xy "
                             "and resolution_m) or world=...")
        if world is not None:
            grid, origin_xy, resolution_m = world.to_grid(resolution_m)
        if isinstance(step_m, bool) or not isinstance(step_m, numbers.Real) or \
                not math.isfinite(step_m) or step_m <= 0:
            raise ValueError(f"step_m must be a finite number > 0, got {step_m!r}")
        self.oracle = Oracle(grid, origin_xy, resolution_m, self.catalogue,
                             self.params.safe_distance_m, reconfiguration_cost_m,
                             headings=headings, turn_cost_m_per_rad=turn_cost_m_per_rad,
                             goal_tolerance_m=self.params.goal_tolerance_m)
        self.step_m = float(step_m)
        self.path: OraclePath | None = None

    def reset(self, start_pose, goal_xy, configuration=None) -> None:
        super().reset(start_pose, goal_xy, configuration)
        self.home = configuration or self.catalogue.travelling
        self.replans = 0
        self._replan(self.start_pose, self.home)

    def _replan(self, pose, configuration) -> None:
        self.path = self.oracle.plan(tuple(pose), self.goal, configuration)
        self._moves = [] if self.path is None else plan_moves(self.path, self.step_m)
        self._expected = (tuple(pose), configuration)

    def _off_plan(self, obs: Observation) -> bool:
        (ex, ey, eh), cfg = self._expected
        return (obs.configuration != cfg or math.dist(obs.pose[:2], (ex, ey)) >
                REPLAN_POSITION_M or abs(wrap_angle(obs.pose[2] - eh)) > REPLAN_HEADING_RAD)

    def decide(self, obs: Observation) -> Decision:
        q = obs.position
        if self.path is not None and (self._off_plan(obs) or not self._moves) and \
                math.dist(q, self.goal) > self.params.goal_tolerance_m:
            self.replans += 1
            if self.replans > MAX_REPLANS:
                self.path = None
            else:
                self._replan(obs.pose, obs.configuration)
        if self.path is None or math.dist(q, self.goal) <= self.params.goal_tolerance_m:
            reason = Reason.GOAL_REACHED.value
            why = None
            if self.path is None:
                reason = Reason.UNREACHABLE.value
                why = (f"oracle: no executable path in its lattice "
                       f"({self.oracle.resolution:g} m, {self.oracle.lattice.H} headings)"
                       if self.replans <= MAX_REPLANS else
                       f"oracle: off its plan {MAX_REPLANS} times")
            dec = Decision((obs.pose[0], obs.pose[1]), obs.configuration, self.state,
                           obs.pose[2], reason, target_goal=tuple(self.goal),
                           index=self.decision_count, unreachable=why)
            self.decision_count += 1
            return dec
        move = self._moves.pop(0)
        self._expected = ((move.target[0], move.target[1], move.heading), move.configuration)
        state = PlannerState.NARROW_SPACE if move.configuration != self.catalogue.travelling \
            else PlannerState.REACHING_GOAL
        if state != self.state:
            self._record(state, "oracle_path", q)
        dec = Decision(move.target, move.configuration, self.state, move.heading,
                       target_goal=tuple(self.goal), index=self.decision_count)
        if move.configuration != obs.configuration:
            dec.info["reconfigured_from"] = obs.configuration
        self.decision_count += 1
        return dec
