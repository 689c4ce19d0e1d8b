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
from dataclasses import dataclass, field

import numpy as np

from planner.base import Planner
from planner.checks import is_number
from planner.footprint import as_catalogue
from planner.geometry import body_heading, wrap_angle
from planner.lattice import TURN_SAMPLE_M, Lattice, footprint_corners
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

REPLAN_HEADING_RAD = math.radians(5.0)
"""... or turned more than this from the heading it should have, rad: more than the 4 deg
within which the physics follower calls a turn done (``amoeba_bullet.robot``), so that a
move it ended within its tolerance does not count as off the plan."""

STILL_M = 0.01
"""A robot within this of where it was given its last decision (and within ``STILL_RAD``
of that heading) has not moved since, m."""

STILL_RAD = math.radians(1.0)
"""... rad."""

MIN_MARGIN_FRACTION = 0.25
"""The clearance kept to occupied cells is d_s - resolution / 2, but at least this fraction
of d_s (a grid coarser than d_s)."""

START_REACH = 2
"""The start joins the lattice points up to this many lattice steps around it (a farther
point is reached at a smaller angle to the current heading, needing a smaller turn)."""

START_LINE_M = 1.0
"""... and the lattice points nearest the line of its heading up to this far ahead and
behind (joined by a small turn where the room is tight), m."""

START_MARGIN_FRACTION = 0.25
"""When no way out of the start keeps the margin, the start manoeuvre (turn, drive to the
nearest lattice point, turn to a heading bin) keeps this fraction of it."""

DEFAULT_LATTICE_M = 0.1
"""Lattice spacing, m: the nearest whole number of grid cells (at least one)."""

MAX_REPLANS = 20
"""Re-plans after which the planner gives up (reports the goal unreachable from here)."""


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
        lattice_m: lattice spacing, m (rounded to whole grid cells, at least one).
        gates: {shape: body-frame polygon}: changes into that shape only where it covers no
            occupied cell (``Lattice``'s gates). Default none.
        share: share masks with oracles on the same map (``Lattice``'s ``share``).
        goal_directed: search only near the way to each goal
            (:meth:`Lattice.shortest_towards`: the same cheapest cost, far fewer states
            searched; each search serves one goal).
        tight_start: when no path leaves the start pose with the margin kept, plan again
            with the start manoeuvres keeping ``START_MARGIN_FRACTION`` of it (without it
            they do so only when no start manoeuvre keeps the margin at all). For a robot
            planning from where it stands: a pose a few centimetres too close to rubble
            for any turn may still leave by a slight turn towards the open side.
        sweep_margin_m: the clearance a reconfiguration's sweep envelope keeps to the
            cells' squares instead of the margin (d_s less half a cell), m; default the
            margin.
        margin_m: the clearance every footprint and turn keeps to the cells' squares, m;
            default d_s less half a cell (at least ``MIN_MARGIN_FRACTION`` of d_s). With
            ``safe_distance_m`` it keeps d_s to every obstacle, since an occupied cell
            holds the obstacle's part in it (``Simulation.oracle_length(at_safe_distance=True)``).
    """

    def __init__(self, grid, origin_xy, resolution_m: float, catalogue,
                 safe_distance_m: float = 0.1, reconfiguration_cost_m: float = 1.0,
                 configurations=None, headings: int = DEFAULT_HEADINGS,
                 turn_cost_m_per_rad: float = DEFAULT_TURN_COST_M_PER_RAD,
                 goal_tolerance_m: float = DEFAULT_GOAL_TOLERANCE_M,
                 lattice_m: float = DEFAULT_LATTICE_M, gates=None, share: bool = True,
                 goal_directed: bool = False, tight_start: bool = False,
                 sweep_margin_m: float | None = None, margin_m: float | None = None
                 ) -> None:
        occ = np.asarray(grid, dtype=bool)
        if occ.ndim != 2 or occ.size == 0:
            raise ValueError(f"grid must be a non-empty 2-D array, got shape {occ.shape}")
        if not resolution_m > 0:
            raise ValueError(f"resolution_m must be > 0, got {resolution_m!r}")
        for label, value in (("safe_distance_m", safe_distance_m),
                             ("reconfiguration_cost_m", reconfiguration_cost_m),
                             ("turn_cost_m_per_rad", turn_cost_m_per_rad),
                             ("goal_tolerance_m", goal_tolerance_m)):
            if not is_number(value) or value < 0:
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
        if margin_m is not None:
            if not is_number(margin_m) or not margin_m > 0:
                raise ValueError(f"margin_m must be a number > 0, got {margin_m!r}")
            self.margin = float(margin_m)
        if not is_number(lattice_m) or not lattice_m > 0:
            raise ValueError(f"lattice_m must be a number > 0, got {lattice_m!r}")
        stride = max(int(round(lattice_m / self.resolution)), 1)
        self.lattice = Lattice(occ, self.origin, self.resolution, self.catalogue, self.names,
                               self.margin, headings, stride, gates=gates, share=share,
                               sweep_margin_m=sweep_margin_m)
        self.goal_directed = bool(goal_directed)
        self.tight_start = bool(tight_start)
        self.start_check = None
        """None, or a callable (x, y, heading, configuration) -> bool: whether the start
        manoeuvre that turns to ``heading`` and drives to the lattice point (x, y) may be
        taken (e.g. a local rule against the current scan), besides keeping the margin."""
        self._searches: dict = {}

    def set_start_check(self, check) -> None:
        """Set :attr:`start_check` (None for none); earlier searches are dropped."""
        if check is not None and not callable(check):
            raise ValueError(f"start_check must be callable or None, got {check!r}")
        self.start_check = check
        self._searches.clear()

    def update(self, grid) -> int:
        """Move the oracle to a new occupancy grid of the same shape: the lattice updates
        its masks near the changed cells (:meth:`Lattice.update`) and earlier searches are
        dropped. Returns the number of changed cells."""
        count = self.lattice.update(np.asarray(grid, dtype=bool))
        self.grid = self.lattice.grid
        if count:
            self._searches.clear()
        return count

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

    def _start_edges(self, pose, shapes, heading, margin) -> dict:
        """{state index: (cost, body heading of the drive)} of the lattice states the start
        pose joins: a turn towards one of the lattice points around it (the square of
        2 ``START_REACH`` points a side; forwards or backwards, the smaller turn), the
        straight drive there and a turn to the heading bin either side; each swept hull
        keeps ``margin``. Without a start heading the turn at the start is free."""
        lat = self.lattice
        masks = lat.masks()
        x, y = float(pose[0]), float(pose[1])
        u = ((x - self.origin[0]) / self.resolution - 0.5 - lat.first) / lat.stride
        v = ((y - self.origin[1]) / self.resolution - 0.5 - lat.first) / lat.stride
        out: dict = {}
        NY, NX = lat.shape
        turn_margin = margin + 0.5 * TURN_SAMPLE_M
        start_turns: dict = {}  # (shape, turn) -> whether the turn at the start is free
        cands = {(J, I) for J in range(math.floor(v) - START_REACH + 1,
                                       math.floor(v) + START_REACH + 1)
                 for I in range(math.floor(u) - START_REACH + 1, math.floor(u) + START_REACH + 1)}
        if heading is not None:  # and the points near the line of the current heading
            along = np.arange(-START_LINE_M, START_LINE_M + 1e-9, 0.5 * lat.spacing)
            cands |= {(round(v + a * math.sin(heading) / lat.spacing),
                       round(u + a * math.cos(heading) / lat.spacing)) for a in along}
        for J, I in sorted(cands):  # noqa: E741
            if 0 <= J < NY and 0 <= I < NX:
                px, py = (float(c) for c in lat.point(J, I))
                dist = math.hypot(px - x, py - y)
                for s in shapes:
                    fp = self.catalogue[self.names[s]]
                    if dist < 1e-9:
                        betas = [heading] if heading is not None else list(lat.thetas)
                    elif heading is None:
                        phi = math.atan2(py - y, px - x)
                        betas = [phi, wrap_angle(phi + math.pi)]
                    else:
                        betas = [body_heading(math.atan2(py - y, px - x), heading)[0]]
                    for beta in betas:
                        diff = wrap_angle(lat.thetas - beta)
                        bins = {int(np.argmin(np.where(diff >= -1e-12, diff, np.inf))),
                                int(np.argmax(np.where(diff <= 1e-12, diff, -np.inf)))}
                        # the checks below are pure and all must pass: the cheapest first
                        bins = [h for h in bins if masks.free[s, h, J, I]]
                        if not bins:
                            continue
                        cost = dist
                        if heading is not None and abs(wrap_angle(beta - heading)) > 1e-12:
                            t0 = wrap_angle(beta - heading)
                            turn_ok = start_turns.get((s, t0))
                            if turn_ok is None:
                                turn_ok = start_turns[s, t0] = lat.pose_free(
                                    (x, y), lat.turn_corners(fp, heading, t0), turn_margin)
                            if not turn_ok:
                                continue
                            cost += self.turn_cost * abs(t0)
                        if dist >= 1e-9:
                            c0 = footprint_corners(fp, beta)
                            hull = np.vstack([c0, c0 + [px - x, py - y]])
                            if not lat.pose_free((x, y), hull, margin):
                                continue
                        moves = dist >= 1e-9 or cost > 0
                        if self.start_check is not None and moves and \
                                not self.start_check(px, py, beta, self.names[s]):
                            continue
                        for h in bins:
                            t1 = float(diff[h])
                            if abs(t1) > 1e-12 and not lat.pose_free(
                                    (px, py), lat.turn_corners(fp, beta, t1), turn_margin):
                                continue
                            idx = int(lat.state_index(s, h, J, I))
                            total = cost + self.turn_cost * abs(t1)
                            if idx not in out or total < out[idx][0]:
                                out[idx] = (total, float(beta))
        return out

    def _search(self, start, start_configuration, configurations, goal_xy=None,
                tight: bool = False):
        """The Dijkstra tables from a start (cached per start and shape set, and goal when
        goal-directed); ``tight``: the start manoeuvres keep only ``START_MARGIN_FRACTION``
        of the margin."""
        pose = np.asarray(start, dtype=float).reshape(-1)
        if pose.size not in (2, 3) or not np.isfinite(pose).all():
            raise ValueError(f"start must be (x, y) or (x, y, heading), got {start!r}")
        heading = float(pose[2]) if pose.size == 3 else None
        self.cell(pose, "start")
        use = configurations or self.names
        for n in list(use) + ([start_configuration] if start_configuration else []):
            if n not in self.names:
                raise ValueError(f"unknown configuration {n!r}; the oracle plans with "
                                 f"{', '.join(self.names)}")
        shapes = sorted(self.names.index(n) for n in use)
        first = [self.names.index(start_configuration)] if start_configuration else shapes
        first = [s for s in first if s in shapes]
        goal = tuple(goal_xy) if self.goal_directed else None
        key = (tuple(pose), tuple(shapes), tuple(first), goal, tight)
        if key not in self._searches:
            starts = {} if tight else self._start_edges(pose, first, heading, self.margin)
            fell_back = not starts
            if fell_back:  # no way out keeping the margin: a quarter of it at the start
                starts = self._start_edges(pose, first, heading,
                                           START_MARGIN_FRACTION * self.margin)
            if not starts:
                self._searches[key] = None
            else:
                costs = {k: c for k, (c, _) in starts.items()}
                if goal is None:
                    dist, pred, node = self.lattice.shortest(
                        shapes, costs, self.turn_cost, self.reconfiguration_cost)
                else:
                    dist, pred, node = self.lattice.shortest_towards(
                        shapes, costs, self._goal_states(goal, shapes), self.turn_cost,
                        self.reconfiguration_cost)
                self._searches[key] = (dist, pred, node, starts, pose, heading)
            if fell_back:  # the tight search is this one
                self._searches[key[:-1] + (True,)] = self._searches[key]
            if len(self._searches) > 16:
                self._searches.pop(next(iter(self._searches)))
        return self._searches[key]

    def _goal_states(self, goal_xy, shapes) -> np.ndarray:
        """Indices of the states at the lattice points within the goal tolerance (else at
        the one nearest the goal)."""
        self.cell(goal_xy, "goal")
        lat = self.lattice
        k = int(math.ceil(self.goal_tolerance / lat.spacing)) + 2
        gx = ((goal_xy[0] - self.origin[0]) / self.resolution - 0.5 - lat.first) / lat.stride
        gy = ((goal_xy[1] - self.origin[1]) / self.resolution - 0.5 - lat.first) / lat.stride
        NY, NX = lat.shape
        J, I = np.meshgrid(np.arange(max(round(gy) - k, 0), min(round(gy) + k + 1, NY)),  # noqa: E741
                           np.arange(max(round(gx) - k, 0), min(round(gx) + k + 1, NX)),
                           indexing="ij")
        x, y = lat.point(J, I)
        d = np.hypot(x - goal_xy[0], y - goal_xy[1])
        near = d <= self.goal_tolerance * (1 - 1e-9)
        if not near.any():
            near = d == d.min()
        s, h = np.meshgrid(shapes, np.arange(lat.H), indexing="ij")
        return lat.state_index(s.reshape(-1, 1), h.reshape(-1, 1), J[near][None, :],
                               I[near][None, :]).ravel()

    def plan(self, start_xy, goal_xy, start_configuration: str | None = None,
             configurations=None) -> OraclePath | None:
        """The cheapest executable path from the start to the goal, or None.

        Args:
            start_xy: (x, y) or the start pose (x, y, heading); without a heading the robot
                may start in any heading.
            goal_xy: (x, y); the path ends at the first lattice point within the goal
                tolerance.
            start_configuration: the start shape (default: any shape free at the start).
            configurations: the shapes the path may use (default all).
        """
        self.cell(goal_xy, "goal")
        shapes = sorted(self.names.index(n) for n in (configurations or self.names))
        idx = self._goal_states(goal_xy, shapes)
        for tight in (False, True) if self.tight_start else (False,):
            found = self._search(start_xy, start_configuration, configurations, goal_xy,
                                 tight)
            if found is not None and np.isfinite(found[0][idx]).any():
                break
        else:
            return None
        dist, pred, node, starts, pose, heading = found
        lat = self.lattice
        best = int(idx[np.argmin(dist[idx])])
        chain = []
        cur = best
        while cur != node and cur >= 0:
            chain.append(cur)
            cur = int(pred[cur])
        chain.reverse()
        ss, hh, jj, ii = lat.decode(np.array(chain))
        x, y = lat.point(jj, ii)
        beta = starts[chain[0]][1]
        first_heading = beta if heading is None else heading
        # start pose, the turn towards the first lattice point, the drive there, the lattice
        lattice_pts = np.stack([x, y], axis=1)
        pts = np.vstack([[pose[:2]], [pose[:2]], lattice_pts[:1], lattice_pts])
        heads = np.concatenate([[first_heading, beta, beta], lat.thetas[hh]])
        cfgs = [self.names[ss[0]]] * 3 + [self.names[k] for k in ss]
        keep = np.ones(len(pts), dtype=bool)
        for k in range(1, len(pts)):  # drop states repeating the previous one
            keep[k] = not (np.allclose(pts[k], pts[k - 1]) and abs(wrap_angle(
                heads[k] - heads[k - 1])) < 1e-12 and cfgs[k] == cfgs[k - 1])
        pts, heads = pts[keep], heads[keep]
        cfgs = [c for c, k in zip(cfgs, keep, strict=True) if k]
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


# ----------------------------------------------------------------------------------------
@dataclass
class _Move:
    """One decision of the executed plan and the pose it should leave the robot in."""

    target: tuple[float, float]
    heading: float
    configuration: str


def repeats(last, obs: Observation, move: _Move) -> bool:
    """Whether ``move`` is the decision last issued (``last``: the pose, shape and move of
    that decision, or None) to a robot that has not moved since: the engine took it as done
    within its own tolerances, or could not execute it, and issuing it again would loop.
    The planners skip such a move."""
    if last is None:
        return False
    (x, y, h), cfg, prev = last
    return (obs.configuration == cfg and move.configuration == prev.configuration and
            math.dist(obs.pose[:2], (x, y)) < STILL_M and
            abs(wrap_angle(obs.pose[2] - h)) < STILL_RAD and
            math.dist(move.target, prev.target) < 1e-6 and
            abs(wrap_angle(move.heading - prev.heading)) < 1e-6)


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
        if not is_number(step_m) or step_m <= 0:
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
        self._last = None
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
        if self._moves and repeats(self._last, obs, move):
            move = self._moves.pop(0)
        self._last = (tuple(obs.pose), obs.configuration, move)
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
