"""A mapping shape-shifting planner: the oracle's lattice on a map built from the scans.

Each decision fuses the scan into an :class:`~planner.mapping.OccupancyGrid` (the pose is
known), plans on its occupied cells with the oracle's lattice over (x, y, heading, shape)
(unknown space counts as free) and executes the plan one turn, reconfiguration or straight
drive at a time, each first checked with the paper's local rule against the current scan.
It plans again only when a cell on the path ahead turned occupied, the robot is not
where the last decision should have left it, the local rule refuses the next move, or the
plan is used up. See planner/README.md, "Mapping planner".
"""

from __future__ import annotations

import math
import numbers
import time
from dataclasses import dataclass, fields

import numpy as np

from planner.base import Planner
from planner.geometry import footprint_clearance, rectangle_signed_distance, wrap_angle
from planner.mapping import OccupancyGrid
from planner.narrow_space import region_size
from planner.observation import Decision, Observation, PlannerState, Reason
from planner.oracle import REPLAN_HEADING_RAD, REPLAN_POSITION_M, Oracle, _Move, plan_moves, repeats
from planner.reaching_goal import motion_admissible
from planner.state_reaching_goal import BACKOFF_FRACTIONS

SAME_SHAPE_M = 1e-3
"""Shapes whose footprints match an earlier one's to this (sizes and offset) are left out
of the lattice: they add states but no route, m."""

MARGINS = ("cells", "half-cells", "hits")
"""What a lattice's footprints keep their margin to: "cells", d_s + r/2 + ``extra_margin_m``
to the occupied cells' squares, so that every point in such a cell is farther than d_s;
"half-cells", the oracle's own margin d_s - r/2 to them; "hits", d_s + ``extra_margin_m``
to the squares of the fine cells (r / ``hit_subdivision``) holding the hits of the occupied
cells, so that every scan point the map keeps is farther than d_s, as the local rule asks
(:meth:`OccupancyGrid.hit_raster`)."""

REFINEMENTS = ((32, "cells"), (None, "half-cells"), (32, "half-cells"), (32, "hits"))
"""The lattices tried, in order, when the plan's own (``headings``, "cells") finds no route
(``refine``): (heading bins, None for ``headings``; margin, one of ``MARGINS``). A lattice
of 16 headings misses a change of shape whose eq. (8) region fits only between two of its
headings; whole cells close gaps the robot passes with more than d_s to every scan point
(a wall's face may lie anywhere in its cells: up to a cell of the gap lost on each side),
half cells fewer; the hits lose at most a fine cell. A route is "closed" only when none of
them finds one ("hits" only with ``hit_subdivision`` > 1)."""

BACK_OUTS_IN_ROW = 3
"""Back-offs out of a pose closer than d_s (:meth:`MapPlanner._back_out`) with no plan found
in between, after which the goal is called unreachable from there: physics can leave a
long shape against a door jamb again where the back-off ends."""

CELL_REACH = math.sqrt(0.5)
"""An occupied cell's obstacle lies within this many cell sizes of its centre."""


@dataclass(frozen=True)
class MapPlannerParams:
    """Parameters of :class:`MapPlanner` (planner/README.md, "Mapping planner").

    Attributes:
        resolution_m: occupancy grid cell size, m.
        lattice_m: lattice spacing, m (whole grid cells).
        headings: lattice heading bins (8, 16 or 32).
        reconfiguration_cost_m: cost of one shape change, path metres.
        turn_cost_m_per_rad: cost of turning in place, path metres per rad.
        step_m: longest straight drive of one decision, m.
        replan_horizon_m: a cell turned occupied since the last plan makes the planner plan
            again when it blocks the plan within this path distance ahead (drives; turns
            and changes of shape count 0), m; farther blocks wait until they come this near
            (by then more of the same obstacle is seen, and one plan serves all of it).
        occupied_log_odds: log-odds added to a cell holding a hit.
        free_log_odds: log-odds added to a cell a beam crosses (< 0).
        log_odds_clamp: bound of every cell's log-odds.
        occupied_threshold: a cell is occupied above this log-odds.
        extra_margin_m: planned footprints keep d_s + resolution / 2 + this to the occupied
            cells' centres' squares, so that every point in such a cell is farther than d_s
            (the local rule then agrees with the map), m.
        extent_margin_m: without given bounds the map covers the start and goal's box grown
            by this, m.
        access_test: plan a change into a non-travelling shape only where eq. (8)'s region
            A_d ahead is free on the map.
        max_local_failures: consecutive refusals of the local rule (each followed by a new
            plan) after which the planner reports the goal unreachable from here.
        refine: before the known map is said to close every route, plan again on finer
            lattices (``REFINEMENTS``: 32 headings, then the oracle's own margin d_s - r/2
            to the cells, then the hits themselves) and take the first that finds a route.
        hit_subdivision: the hits are also kept on a raster this many times finer than the
            grid (an integer; 1: not kept, and no "hits" lattice), for the last refinement.
    """

    resolution_m: float = 0.05
    lattice_m: float = 0.1
    headings: int = 16
    reconfiguration_cost_m: float = 2.0
    turn_cost_m_per_rad: float = 0.1
    step_m: float = 0.5
    replan_horizon_m: float = 1.0
    occupied_log_odds: float = 0.85
    free_log_odds: float = -0.4
    log_odds_clamp: float = 4.0
    occupied_threshold: float = 0.0
    extra_margin_m: float = 0.005
    extent_margin_m: float = 10.0
    access_test: bool = True
    max_local_failures: int = 6
    refine: bool = True
    hit_subdivision: int = 4

    def __post_init__(self) -> None:
        positive = ("resolution_m", "lattice_m", "step_m", "replan_horizon_m", "occupied_log_odds",
                    "log_odds_clamp", "extent_margin_m")
        for f in fields(self):
            v = getattr(self, f.name)
            if f.name in ("access_test", "refine"):
                if not isinstance(v, bool):
                    raise ValueError(f"{f.name} must be True or False, got {v!r}")
                continue
            if isinstance(v, bool) or not isinstance(v, numbers.Real) or not math.isfinite(v):
                raise ValueError(f"{f.name} must be a finite number, got {v!r}")
            if f.name in positive and not v > 0:
                raise ValueError(f"{f.name} must be > 0, got {v!r}")
        for name in ("reconfiguration_cost_m", "turn_cost_m_per_rad", "extra_margin_m"):
            if getattr(self, name) < 0:
                raise ValueError(f"{name} must be >= 0, got {getattr(self, name)!r}")
        if not self.free_log_odds < 0:
            raise ValueError(f"free_log_odds must be < 0, got {self.free_log_odds!r}")
        if self.headings not in (8, 16, 32):
            raise ValueError(f"headings must be 8, 16 or 32, got {self.headings!r}")
        for name in ("max_local_failures", "hit_subdivision"):
            v = getattr(self, name)
            if int(v) != v or v < 1:
                raise ValueError(f"{name} must be an integer >= 1, got {v!r}")

    @classmethod
    def from_mapping(cls, value) -> MapPlannerParams:
        """``value`` as parameters: None (defaults), an instance, or a dict of fields."""
        if value is None:
            return cls()
        if isinstance(value, cls):
            return value
        if not isinstance(value, dict):
            raise ValueError(f"map_params must be a MapPlannerParams or a dict, got "
                             f"{type(value).__name__}")
        names = {f.name for f in fields(cls)}
        for k in value:
            if k not in names:
                raise ValueError(f"unknown map planner parameter {k!r}; valid: "
                                 f"{', '.join(sorted(names))}")
        return cls(**value)


def _rect_distance(points: np.ndarray, centre, heading: float, fp, extend_back_m=0.0
                   ) -> np.ndarray:
    """Distance from points (K, 2) to the footprint at (centre, heading), lengthened back
    by ``extend_back_m`` (forwards when negative), (K,) m (0 inside)."""
    c, s = math.cos(heading), math.sin(heading)
    dx, dy = points[:, 0] - centre[0], points[:, 1] - centre[1]
    hx, hy = fp.half_extent_m
    ox, oy = fp.offset_m
    hx, ox = hx + 0.5 * abs(extend_back_m), ox - 0.5 * extend_back_m
    xl = c * dx + s * dy - ox
    yl = -s * dx + c * dy - oy
    return np.hypot(np.maximum(np.abs(xl) - hx, 0.0), np.maximum(np.abs(yl) - hy, 0.0))


class MapPlanner(Planner):
    """Plans on the occupancy grid of its own scans; executes with the paper's local rule.

    Args:
        catalogue, params, seed: as every planner (``params`` gives d_s and the local rule's
            tolerances).
        bounds: (x0, y0, x1, y1) of the map, m (the scene's extent; default the start and
            goal's box grown by ``extent_margin_m``). Never the obstacles.
        map_params: a :class:`MapPlannerParams` or a dict of its fields.
    """

    name = "shape-shifting-map"

    def __init__(self, catalogue, params=None, seed: int = 0, bounds=None,
                 map_params=None) -> None:
        super().__init__(catalogue, params, seed)
        self.map_params = MapPlannerParams.from_mapping(map_params)
        if bounds is not None:
            b = np.asarray(bounds, dtype=float).reshape(-1)
            if b.size != 4 or not np.isfinite(b).all() or not (b[2] > b[0] and b[3] > b[1]):
                raise ValueError(f"bounds must be (x0, y0, x1, y1) with x1 > x0 and y1 > y0, "
                                 f"got {bounds!r}")
            bounds = tuple(float(v) for v in b)
        self.bounds = bounds
        self.grid: OccupancyGrid | None = None
        self.oracle: Oracle | None = None
        self.oracles: dict = {}
        self.decision_times_s: list[float] = []
        self.plan_times_s: list[float] = []

    # -- setup ---------------------------------------------------------------------------
    def _shapes(self, start_configuration: str) -> list[str]:
        """The lattice's shapes: the catalogue's, less repeats of an earlier footprint."""
        keep: list[str] = []
        for n in self.catalogue:
            fp = self.catalogue[n]
            same = any(max(abs(fp.length_m - self.catalogue[k].length_m),
                           abs(fp.width_m - self.catalogue[k].width_m),
                           abs(fp.offset_m[0] - self.catalogue[k].offset_m[0]),
                           abs(fp.offset_m[1] - self.catalogue[k].offset_m[1])) < SAME_SHAPE_M
                       for k in keep)
            if not same or n == start_configuration:
                keep.append(n)
        return keep

    def reset(self, start_pose, goal_xy, configuration=None) -> None:
        super().reset(start_pose, goal_xy, configuration)
        mp = self.map_params
        bounds = self.bounds
        if bounds is None:
            m = mp.extent_margin_m
            sx, sy = self.start_pose[:2]
            gx, gy = self.goal
            bounds = (min(sx, gx) - m, min(sy, gy) - m, max(sx, gx) + m, max(sy, gy) + m)
        for what, (x, y) in (("start", self.start_pose[:2]), ("goal", self.goal)):
            if not (bounds[0] <= x < bounds[2] and bounds[1] <= y < bounds[3]):
                raise ValueError(f"{what} ({x:g}, {y:g}) is outside the map bounds {bounds}")
        self.grid = OccupancyGrid(bounds, mp.resolution_m, mp.occupied_log_odds,
                                  mp.free_log_odds, mp.log_odds_clamp, mp.occupied_threshold,
                                  int(mp.hit_subdivision))
        self.names = self._shapes(configuration or self.catalogue.travelling)
        self.path = None
        self.oracle = None
        self.oracles = {}
        self.refinements = 0
        self._moves = []
        self._expected = None
        self._last = None
        self.back_outs = 0
        self._back_outs_in_row = 0
        self._points_at_robot = None
        self._failures = 0
        self._pending = np.zeros(0, np.int64)
        self.replans = 0
        self.decision_times_s = []
        self.plan_times_s = []

    # -- the map -------------------------------------------------------------------------
    def occupancy(self) -> tuple[np.ndarray, tuple[float, float], float]:
        """The map: (log-odds grid[ny, nx] float32, origin (x0, y0) m, resolution m); row
        j, column i covers ``origin + ([i, i+1], [j, j+1]) * resolution``."""
        if self.grid is None:
            raise ValueError("call reset(start_pose, goal_xy) before occupancy()")
        return self.grid.log_odds.copy(), self.grid.origin, self.grid.r

    # -- planning ------------------------------------------------------------------------
    def _gates(self) -> dict:
        """Eq. (8) on the map: a change into a non-travelling shape Y only where the region
        A_d ahead of the pose (l_Y + d_s long, b_Y wide, from the reference point) holds
        no occupied cell, as the lattice's gate of Y."""
        if not self.map_params.access_test:
            return {}
        out = {}
        for name in self.names:
            if name == self.catalogue.travelling:
                continue
            length, width = region_size(self.catalogue[name], self.params)  # eq. (8)
            out[name] = np.array([[0.0, -0.5 * width], [length, -0.5 * width],
                                  [length, 0.5 * width], [0.0, 0.5 * width]])
        return out

    def _lattice(self, headings: int, margin: str) -> Oracle:
        """The oracle of one lattice (built at its first use), moved to the current map;
        ``margin`` one of ``MARGINS``."""
        key = (headings, margin)
        oracle = self.oracles.get(key)
        mp = self.map_params
        grid, r = ((self.grid.occupied, self.grid.r) if margin != "hits"
                   else self.grid.hit_raster())
        if oracle is None:
            safe = self.params.safe_distance_m  # the oracle keeps safe - r / 2
            if margin != "half-cells":
                safe += 0.5 * r + mp.extra_margin_m
            oracle = self.oracles[key] = Oracle(
                grid, self.grid.origin, r, self.catalogue, safe,
                mp.reconfiguration_cost_m, configurations=self.names, headings=headings,
                turn_cost_m_per_rad=mp.turn_cost_m_per_rad,
                goal_tolerance_m=self.params.goal_tolerance_m, lattice_m=mp.lattice_m,
                gates=self._gates(), share=False, goal_directed=True, tight_start=True)
        else:  # only the masks near the cells that changed since its last plan
            oracle.update(grid)
        return oracle

    def _levels(self) -> list[tuple[int, str]]:
        """The lattices :meth:`_plan` tries, in order (each once)."""
        mp = self.map_params
        levels = [(mp.headings, "cells")]
        if mp.refine:  # ``headings`` may be 32 already
            levels += [(h or mp.headings, margin) for h, margin in REFINEMENTS
                       if margin != "hits" or self.grid.hits is not None]
        return list(dict.fromkeys(levels))

    def _plan(self, obs: Observation) -> None:
        mp = self.map_params
        t0 = time.perf_counter()
        cfg = obs.configuration if obs.configuration in self.names else None
        levels = self._levels()
        for level in levels:
            self.oracle = self._lattice(*level)
            # the first move (the turn and drive onto the lattice) must pass the local rule
            self.oracle.set_start_check(lambda x, y, heading, name: self._check(
                obs, _Move((float(x), float(y)), float(heading), name))[1])
            self.path = self.oracle.plan(tuple(obs.pose), self.goal, cfg)
            if self.path is not None:
                break
        if self.path is not None:
            self._back_outs_in_row = 0
            if level != levels[0]:
                self.refinements += 1
        self._moves = [] if self.path is None else plan_moves(self.path, mp.step_m)
        self._expected = (tuple(obs.pose), obs.configuration)
        self._pending = np.zeros(0, np.int64)  # the plan knows every cell so far
        self.replans += 1
        self.plan_times_s.append(time.perf_counter() - t0)

    def _off_plan(self, obs: Observation) -> bool:
        (ex, ey, eh), cfg = self._expected
        return (obs.configuration != cfg or math.dist(obs.pose[:2], (ex, ey)) >
                REPLAN_POSITION_M or abs(wrap_angle(obs.pose[2] - eh)) > REPLAN_HEADING_RAD)

    def _blocked(self, cells: np.ndarray) -> bool:
        """Whether newly occupied cells come within the plan's margin of the rest of the
        plan: each move's drive (footprint lengthened back to its start), its turn (the
        bounding circle) and its change of shape (the sweep envelope)."""
        if len(cells) == 0 or not self._moves:
            return False
        pts = self.grid.centres(cells)
        ahead = 0.0
        reach = self.oracle.margin + CELL_REACH * self.grid.r
        (px, py, ph), cfg = self._expected
        for mv in self._moves:
            if ahead > self.map_params.replan_horizon_m:
                break
            fp = self.catalogue[mv.configuration]
            if mv.configuration != cfg:
                env = self.catalogue.sweep(cfg, mv.configuration)
                if (_rect_distance(pts, (px, py), ph, env) < reach).any():
                    return True
            if abs(wrap_angle(mv.heading - ph)) > 1e-9:
                r = max(fp.bounding_radius_m, self.catalogue[cfg].bounding_radius_m)
                if (np.hypot(pts[:, 0] - px, pts[:, 1] - py) < r + reach).any():
                    return True
            travel = math.dist(mv.target, (px, py))
            ahead += travel
            along = (mv.target[0] - px) * math.cos(mv.heading) + \
                (mv.target[1] - py) * math.sin(mv.heading)
            back = travel if along >= 0 else -travel
            if (_rect_distance(pts, mv.target, mv.heading, fp, back) < reach).any():
                return True
            px, py, ph, cfg = mv.target[0], mv.target[1], mv.heading, mv.configuration
        return False

    # -- deciding ------------------------------------------------------------------------
    def _check(self, obs: Observation, move) -> tuple[float, bool]:
        """The paper's local rule for the next move against the current scan: (D_k, ok).

        A robot that stands closer than d_s to scan points already (physics pushed it
        there, or the scan shows a low obstacle under its body) can make no motion that
        keeps d_s to them, so the turn, drive and change of shape are checked against the
        other points only; the end pose still keeps D_k > d_s to every point, so the move
        is one that gets it clear."""
        pos = obs.position
        fp = self.catalogue[move.configuration]
        old = obs.configuration
        reconf = self.catalogue[old] if move.configuration != old else None
        sweep = self.catalogue.sweep(old, move.configuration) if reconf is not None else None
        turn = wrap_angle(move.heading - obs.pose[2])
        pts, at_robot = self._at_robot(obs)
        end = (np.array([move.target]), np.array([move.heading]), np.array([turn]))
        if not at_robot.any():
            d_k, ok = motion_admissible(pts, pos, obs.pose[2], *end, fp, self.params,
                                        reconf, sweep)
            return float(d_k[0]), bool(ok[0])
        _, ok = motion_admissible(pts[~at_robot], pos, obs.pose[2], *end, fp, self.params,
                                  reconf, sweep)
        d_k = float(footprint_clearance(pts, end[0], end[1], fp,
                                        self.params.clearance_metric)[0])
        return d_k, bool(ok[0]) and d_k > self.params.safe_distance_m

    def _at_robot(self, obs: Observation) -> tuple[np.ndarray, np.ndarray]:
        """The scan points (N, 2) and which of them lie within d_s of the robot's footprint
        where it stands; computed once per observation (the start check of a plan asks for
        it at every start manoeuvre)."""
        if self._points_at_robot is None or self._points_at_robot[0] is not obs:
            pts = np.asarray(obs.obstacle_points, dtype=float).reshape(-1, 2)
            near = _rect_distance(pts, obs.position, obs.pose[2],
                                  self.catalogue[obs.configuration]) <= \
                self.params.safe_distance_m
            self._points_at_robot = (obs, pts, near)
        return self._points_at_robot[1:]

    def _refusing(self, obs: Observation, move) -> np.ndarray:
        """The scan points that can have made the local rule refuse ``move`` and that its
        map may grow by a cell without closing the robot's own pose: those within d_s + one
        cell of its end footprint, else of its drive (the footprint lengthened back to the
        robot), else of the turn (the larger bounding circle), less those within d_s + two
        cells of the robot's footprint where it stands."""
        pts = np.asarray(obs.obstacle_points, dtype=float).reshape(-1, 2)
        if len(pts) == 0:
            return pts
        reach = self.params.safe_distance_m + self.grid.r
        fp = self.catalogue[move.configuration]
        travel = math.dist(move.target, obs.position)
        along = (move.target[0] - obs.position[0]) * math.cos(move.heading) + \
            (move.target[1] - obs.position[1]) * math.sin(move.heading)
        here = _rect_distance(pts, obs.position, obs.pose[2],
                              self.catalogue[obs.configuration]) >= reach + self.grid.r
        r = max(fp.bounding_radius_m, self.catalogue[obs.configuration].bounding_radius_m)
        for near in (_rect_distance(pts, move.target, move.heading, fp) < reach,
                     _rect_distance(pts, move.target, move.heading, fp,
                                    travel if along >= 0 else -travel) < reach,
                     np.hypot(pts[:, 0] - obs.position[0], pts[:, 1] - obs.position[1])
                     < r + reach):
            if near.any():
                return pts[near & here]
        return pts[:0]

    def _back_out(self, obs: Observation) -> Decision | None:
        """With no plan from a pose closer than d_s to the scan (where the execution left
        the robot, never where a plan put it: the lattice has no way out of it that keeps
        its margin), the step along the body axis that the paper's method backs off with
        (``BACKOFF_FRACTIONS`` of ``backoff_step_m``, then of the body length; backwards
        first) and that the local rule admits; the next decision plans from there. At most
        ``BACK_OUTS_IN_ROW`` times until a plan is found again."""
        if self._back_outs_in_row >= BACK_OUTS_IN_ROW or not self._at_robot(obs)[1].any():
            return None
        h = obs.pose[2]
        step = self.params.backoff_step_m
        for scale in dict.fromkeys((step, max(step, self.catalogue[obs.configuration].length_m))):
            for f in BACKOFF_FRACTIONS:
                end = (obs.position[0] + f * scale * math.cos(h),
                       obs.position[1] + f * scale * math.sin(h))
                move = _Move((float(end[0]), float(end[1])), float(h), obs.configuration)
                d_k, ok = self._check(obs, move)
                if ok and self._clear_of_map(obs, move):
                    self._back_outs_in_row += 1
                    self.back_outs += 1
                    self._moves = []  # plan again where it stops
                    self._last = None  # and never undo the back-off as a repeat
                    dec = self._issue(obs, move, d_k)
                    dec.info["back_out"] = True
                    return dec
        return None

    def _clear_of_map(self, obs: Observation, move) -> bool:
        """Whether a back-out's straight drive along the body axis keeps its footprint off
        the map's occupied cells (their squares; cells the footprint touches where it
        stands excepted): the scan alone does not hold everything the map knows. The
        scanner's layers meet the floor in rings, and low rubble between two rings is in
        no scan (a 5 cm plank 3-3.9 m away is between the -10 and -5 deg rings); building
        1003 in physics had a "d" back out its whole 2.56 m length onto such a plank whose
        cells the map held from earlier scans."""
        g = self.grid
        fp = self.catalogue[move.configuration]
        x0, y0, h = obs.pose
        travel = math.dist(move.target, (x0, y0))
        reach = travel + fp.bounding_radius_m + g.r
        occ = np.flatnonzero(g.occupied.reshape(-1))
        if not len(occ):
            return True
        cells = g.centres(occ)
        cells = cells[np.hypot(cells[:, 0] - x0, cells[:, 1] - y0) <= reach]
        if not len(cells):
            return True
        half_diagonal = g.r / math.sqrt(2.0)
        here = rectangle_signed_distance(cells, np.array([[x0, y0]]), np.array([h]), fp)[0]
        cells = cells[here > half_diagonal]  # not the cells it stands on or against
        if not len(cells):
            return True
        n = max(int(math.ceil(travel / (0.5 * g.r))), 1)
        t = np.arange(1, n + 1) / n
        poses = np.stack([x0 + t * (move.target[0] - x0), y0 + t * (move.target[1] - y0)],
                         axis=1)
        clear = footprint_clearance(cells, poses, np.full(n, move.heading), fp,
                                    self.params.clearance_metric)
        return bool((clear > half_diagonal).all())

    def _issue(self, obs: Observation, move, d_k: float) -> Decision:
        """The decision that executes ``move`` (checked, clearance ``d_k``); the pose it
        should leave the robot in is the next decision's off-plan reference."""
        self._expected = ((move.target[0], move.target[1], move.heading), move.configuration)
        state = PlannerState.NARROW_SPACE if move.configuration != self.catalogue.travelling \
            else PlannerState.REACHING_GOAL
        if state != self.state:
            self._record(state, "map_path", obs.position)
        dec = Decision(move.target, move.configuration, self.state, move.heading,
                       clearance_m=d_k, target_goal=tuple(self.goal),
                       index=self.decision_count)
        if move.configuration != obs.configuration:
            dec.info["reconfigured_from"] = obs.configuration
        self.decision_count += 1
        return dec

    def _stop(self, obs: Observation, why: str | None) -> Decision:
        reason = Reason.UNREACHABLE.value if why else Reason.GOAL_REACHED.value
        if why:
            self._record(self.state, reason, obs.position)
        dec = Decision((obs.pose[0], obs.pose[1]), obs.configuration, self.state, obs.pose[2],
                       reason, target_goal=tuple(self.goal), index=self.decision_count,
                       unreachable=why)
        self.decision_count += 1
        return dec

    def decide(self, obs: Observation) -> Decision:
        t0 = time.perf_counter()
        try:
            return self._decide(obs)
        finally:
            self.decision_times_s.append(time.perf_counter() - t0)

    def _decide(self, obs: Observation) -> Decision:
        new_occ, _ = self.grid.integrate(obs.position, obs.obstacle_points,
                                         obs.point_heights_m, obs.sensor_height_m)
        self._pending = np.union1d(self._pending, new_occ) if len(new_occ) else self._pending
        if math.dist(obs.position, self.goal) <= self.params.goal_tolerance_m:
            return self._stop(obs, None)
        if self.oracle is None or self._off_plan(obs) or not self._moves or \
                self._blocked(self._pending[self.grid.occupied.reshape(-1)[self._pending]]):
            self._plan(obs)
        while True:
            if self.path is None:
                back = self._back_out(obs)
                if back is not None:
                    return back
                return self._stop(obs, "shape-shifting-map: the known map closes every "
                                       f"route to the goal ({self.grid.r:g} m grid, "
                                       f"{self.grid.scans} scans)")
            if not self._moves:  # the plan ends here but the goal is not reached
                return self._stop(obs, "shape-shifting-map: no lattice point within the "
                                       "goal tolerance is reachable")
            move = self._moves[0]
            if len(self._moves) > 1 and repeats(self._last, obs, move):
                self._moves.pop(0)  # the engine left it as done, or cannot execute it
                continue
            d_k, ok = self._check(obs, move)
            if ok:
                self._failures = 0
                break
            # the scan refuses what the map allowed: make the map agree, then plan again
            self._failures += 1
            if self._failures > self.map_params.max_local_failures:
                return self._stop(obs, f"shape-shifting-map: the local rule refused "
                                       f"{self._failures - 1} plans in a row")
            self.grid.mark_occupied(obs.obstacle_points)
            self.grid.mark_occupied(self._refusing(obs, move), dilate=True)
            self._plan(obs)
        self._moves.pop(0)
        self._last = (tuple(obs.pose), obs.configuration, move)
        return self._issue(obs, move, d_k)
