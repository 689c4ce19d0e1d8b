"""A kinematic 2-D world: polygon or grid obstacles, a laser scanner, footprint collisions.

It hands a planner the same :class:`~planner.observation.Observation` the PyBullet world does,
moves the robot along each decided segment (reconfigure in place, turn in place, drive
straight) and reports a collision instead of passing through an obstacle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from planner.checks import finite_numbers, is_int, is_number
from planner.footprint import Footprint
from planner.geometry import as_complex, box_excess, min_box_distance, placed, wrap_angle
from planner.observation import Observation
from planner.reaching_goal import turns_in_first

BOUNDARY_SPACING_M = 0.02
"""Spacing of the points sampled along obstacle edges for the collision test, m."""

NEAR_MARGIN_M = 0.25
"""The clearance is first looked for among the boundary points this near the footprint's
reach (the common case, and all a collision test needs); only when none is that close are
the points up to 1 m out looked at, m."""


@dataclass(frozen=True)
class ScannerLayout:
    """Beam layout of the planar laser scanner.

    Attributes:
        beams: number of beams. fov_deg: field of view, deg (360: all round, beams evenly
            spaced; less: centred on the heading, end beams included).
        max_range_m: beams without a hit within this report nothing, m.
        noise_sigma_m: standard deviation of Gaussian range noise, m (needs a Generator).
        noise_std_m: the same under the name the simulation's scanner uses (given, it sets
            ``noise_sigma_m``; afterwards both hold the value).
    """

    beams: int = 360
    fov_deg: float = 360.0
    max_range_m: float = 8.0
    noise_sigma_m: float = 0.0
    noise_std_m: float | None = None

    def __post_init__(self) -> None:
        if self.noise_std_m is not None:
            if self.noise_sigma_m not in (0.0, self.noise_std_m):
                raise ValueError(f"scanner noise given twice: noise_sigma_m="
                                 f"{self.noise_sigma_m!r}, noise_std_m={self.noise_std_m!r}")
            object.__setattr__(self, "noise_sigma_m", float(self.noise_std_m))
        object.__setattr__(self, "noise_std_m", float(self.noise_sigma_m))
        if int(self.beams) != self.beams or self.beams < 1:
            raise ValueError(f"scanner beams must be an integer >= 1, got {self.beams!r}")
        if not 0 < self.fov_deg <= 360:
            raise ValueError(f"scanner fov_deg must be in (0, 360], got {self.fov_deg!r}")
        if not self.max_range_m > 0:
            raise ValueError(f"scanner max_range_m must be > 0, got {self.max_range_m!r}")
        if not self.noise_sigma_m >= 0:
            raise ValueError(f"scanner noise_sigma_m must be >= 0, got {self.noise_sigma_m!r}")

    def beam_angles(self) -> np.ndarray:
        """Beam directions relative to the heading, (beams,) rad."""
        if self.fov_deg >= 360.0:
            return np.arange(self.beams) * (2 * math.pi / self.beams)
        half = math.radians(self.fov_deg) / 2
        return np.linspace(-half, half, self.beams)


@dataclass
class StepResult:
    """Outcome of executing one decision: the new pose, the configuration, a collision."""

    pose: tuple[float, float, float]
    configuration: str
    collided: bool
    reconfiguration_ok: bool | None
    travelled_m: float


def _polygon_edges(poly: np.ndarray) -> np.ndarray:
    return np.hstack([poly, np.roll(poly, -1, axis=0)])


class PlanarWorld:
    """Obstacles in the plane.

    Args:
        polygons: obstacle polygons, each an (M, 2) array of vertices in m (M >= 3).
        bounds: (xmin, ymin, xmax, ymax) of the world, m.
        walled: whether the bounds are walls the scanner sees and the robot may not cross.
    """

    def __init__(self, polygons, bounds, walled: bool = True) -> None:
        b = tuple(float(v) for v in bounds)
        if len(b) != 4 or not (b[0] < b[2] and b[1] < b[3]):
            raise ValueError(f"bounds must be (xmin, ymin, xmax, ymax) with min < max, "
                             f"got {bounds!r}")
        self.bounds = b
        self.polygons = []
        for i, poly in enumerate(polygons):
            arr = np.asarray(poly, dtype=float)
            if arr.ndim != 2 or arr.shape[1] != 2 or len(arr) < 3:
                raise ValueError(f"polygon {i} must be an (M, 2) array with M >= 3, "
                                 f"got shape {arr.shape}")
            self.polygons.append(arr)
        self._grid = None
        self._poly_cache = None
        self._poly_lists = [[(float(x), float(y)) for x, y in p] for p in self.polygons]
        self._poly_boxes = [(float(p[:, 0].min()), float(p[:, 0].max()), float(p[:, 1].min()),
                             float(p[:, 1].max())) for p in self.polygons]
        edges = [_polygon_edges(p) for p in self.polygons]
        self.walled = walled
        if walled:
            x0, y0, x1, y1 = b
            edges.append(_polygon_edges(np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])))
        self._set_segments(np.vstack(edges) if edges else np.zeros((0, 4)))

    # ------------------------------------------------------------------------------------
    @classmethod
    def from_grid(cls, grid, origin_xy, resolution_m: float, walled: bool = True):
        """A world from an occupancy grid ``grid[ny, nx]`` (True = occupied) whose cell (0, 0)
        has its lower-left corner at ``origin_xy`` (m), cells ``resolution_m`` wide."""
        occ = np.asarray(grid, dtype=bool)
        if occ.ndim != 2 or occ.size == 0:
            raise ValueError(f"grid must be a non-empty 2-D boolean array, got shape {occ.shape}")
        if not resolution_m > 0:
            raise ValueError(f"resolution_m must be > 0, got {resolution_m!r}")
        ny, nx = occ.shape
        ox, oy = float(origin_xy[0]), float(origin_xy[1])
        world = cls([], (ox, oy, ox + nx * resolution_m, oy + ny * resolution_m), walled)
        padded = np.pad(occ, 1, constant_values=False)
        segs = []
        r = resolution_m
        jj, ii = np.nonzero(occ)
        x = ox + ii * r
        y = oy + jj * r
        # an edge is a boundary when the neighbour across it is free
        for dj, di, seg in (
            (0, -1, lambda x, y: (x, y, x, y + r)),
            (0, 1, lambda x, y: (x + r, y, x + r, y + r)),
            (-1, 0, lambda x, y: (x, y, x + r, y)),
            (1, 0, lambda x, y: (x, y + r, x + r, y + r)),
        ):
            free = ~padded[jj + 1 + dj, ii + 1 + di]
            if free.any():
                segs.append(np.stack(seg(x[free], y[free]), axis=1))
        world._grid = (occ, (ox, oy), r)
        extra = np.vstack(segs) if segs else np.zeros((0, 4))
        world._set_segments(np.vstack([world.segments, extra]))
        return world

    def _set_segments(self, segments: np.ndarray) -> None:
        self.segments = np.asarray(segments, dtype=float).reshape(-1, 4)
        ax, ay, bx, by = self.segments.T
        ex, ey = bx - ax, by - ay
        self._seg_parts = (ax, ay, ex, ey, np.maximum(ex * ex + ey * ey, 1e-18))
        pts = []
        for x0, y0, x1, y1 in self.segments:
            n = max(int(math.ceil(math.hypot(x1 - x0, y1 - y0) / BOUNDARY_SPACING_M)), 1)
            t = np.arange(n + 1) / n
            pts.append(np.stack([x0 + t * (x1 - x0), y0 + t * (y1 - y0)], axis=1))
        self.boundary_points = np.vstack(pts) if pts else np.zeros((0, 2))
        order = np.argsort(self.boundary_points[:, 0], kind="stable")
        by_x = np.ascontiguousarray(self.boundary_points[order])
        self._bx = by_x[:, 0].copy()
        self._bz_sorted = as_complex(by_x)

    def _min_distance(self, pos, heading: float, footprint: Footprint, extend_back_m: float,
                      reach: float) -> float:
        """Smallest signed distance of the footprint placed at (pos, heading) (lengthened
        back by ``extend_back_m``) to the boundary points in the square of half side
        ``reach`` around ``pos``, m (inf without any)."""
        x, y = float(pos[0]), float(pos[1])
        lo, hi = self._bx.searchsorted(x - reach), self._bx.searchsorted(x + reach)
        near = self._bz_sorted[lo:hi]
        near = near[np.abs(near.imag - y) <= reach]
        if len(near) == 0:
            return math.inf
        # one pose: its rotation e^{-i heading} as a complex scalar (the same value)
        local = ((near - complex(x, y)) * complex(math.cos(heading), -math.sin(heading)))
        return float(min_box_distance(*box_excess(local[None, :], footprint, extend_back_m))[0])

    def _inside_one(self, x: float, y: float) -> bool:
        """:meth:`inside_obstacle` for one point, in plain floats (the same tests)."""
        inside = False
        if self._grid is not None:
            occ, (ox, oy), r = self._grid
            i = math.floor((x - ox) / r)
            j = math.floor((y - oy) / r)
            inside = bool(0 <= i < occ.shape[1] and 0 <= j < occ.shape[0] and occ[j, i])
        for poly, (xmin, xmax, ymin, ymax) in zip(self._poly_lists, self._poly_boxes,
                                                   strict=True):
            if not (xmin <= x <= xmax and ymin <= y <= ymax):
                continue
            for (x0, y0), (x1, y1) in zip(poly, poly[1:] + poly[:1], strict=True):
                if (y0 > y) != (y1 > y) and x < x0 + (y - y0) * (x1 - x0) / (y1 - y0):
                    inside = not inside
        if self.walled:
            x0, y0, x1, y1 = self.bounds
            inside = inside or not (x0 <= x <= x1 and y0 <= y <= y1)
        return inside

    # ------------------------------------------------------------------------------------
    def contains(self, xy) -> bool:
        """Whether a point lies inside the bounds, (x, y) m."""
        x, y = float(xy[0]), float(xy[1])
        x0, y0, x1, y1 = self.bounds
        return x0 <= x <= x1 and y0 <= y <= y1

    def check_inside(self, xy, what: str = "goal") -> None:
        """Raise ValueError when ``xy`` is outside the bounds."""
        if not self.contains(xy):
            raise ValueError(f"{what} {tuple(float(v) for v in xy)} is outside the world "
                             f"bounds {self.bounds}")

    def inside_obstacle(self, points) -> np.ndarray:
        """Whether each point (N, 2) m lies inside an obstacle (or outside walled bounds)."""
        pts = np.atleast_2d(np.asarray(points, dtype=float))
        inside = np.zeros(len(pts), dtype=bool)
        if self._grid is not None:
            occ, (ox, oy), r = self._grid
            i = np.floor((pts[:, 0] - ox) / r).astype(int)
            j = np.floor((pts[:, 1] - oy) / r).astype(int)
            valid = (i >= 0) & (j >= 0) & (i < occ.shape[1]) & (j < occ.shape[0])
            inside[valid] = occ[j[valid], i[valid]]
        if self._poly_cache is None or len(self._poly_cache) != len(self.polygons):
            self._poly_cache = [(p[None, :, 0], p[None, :, 1], np.roll(p[:, 0], -1)[None, :],
                                 np.roll(p[:, 1], -1)[None, :], p[:, 0].min(), p[:, 0].max(),
                                 p[:, 1].min(), p[:, 1].max()) for p in self.polygons]
        x, y = pts[:, 0:1], pts[:, 1:2]
        for x0, y0, x1, y1, xmin, xmax, ymin, ymax in self._poly_cache:
            if len(pts) == 1 and not (xmin <= pts[0, 0] <= xmax and ymin <= pts[0, 1] <= ymax):
                continue  # outside its bounding box
            crosses = (y0 > y) != (y1 > y)
            with np.errstate(divide="ignore", invalid="ignore"):
                xi = x0 + (y - y0) * (x1 - x0) / (y1 - y0)
            inside ^= (np.sum(crosses & (x < xi), axis=1) % 2).astype(bool)
        if self.walled:
            x0, y0, x1, y1 = self.bounds
            inside |= ~((pts[:, 0] >= x0) & (pts[:, 0] <= x1) & (pts[:, 1] >= y0)
                        & (pts[:, 1] <= y1))
        return inside

    # ------------------------------------------------------------------------------------
    def cast_rays(self, origin, angles: np.ndarray, max_range_m: float) -> np.ndarray:
        """Distance along each ray to the first obstacle edge, (B,) m (inf without a hit)."""
        return self._cast(origin, angles, max_range_m)[0]

    def _cast(self, origin, angles: np.ndarray, max_range_m: float) -> tuple:
        """:meth:`cast_rays` and the rays' directions: (distances, cos, sin), each (B,)."""
        o = np.asarray(origin, dtype=float)[:2]
        cos, sin = np.cos(angles), np.sin(angles)
        if len(self.segments) == 0:
            return np.full(len(angles), np.inf), cos, sin
        ax, ay, ex, ey, l2 = self._seg_parts
        if len(ax) > 64:
            # keep segments that can be within range (a segment out of range only gives
            # hits beyond it, which are dropped anyway; with few segments the test costs
            # more than it saves)
            t = np.clip(((o[0] - ax) * ex + (o[1] - ay) * ey) / l2, 0, 1)
            near = np.hypot(ax + t * ex - o[0], ay + t * ey - o[1]) <= max_range_m
            ax, ay, ex, ey = ax[near], ay[near], ex[near], ey[near]
            if len(ax) == 0:
                return np.full(len(angles), np.inf), cos, sin
        dx, dy = cos[:, None], sin[:, None]
        denom = dx * ey[None, :] - dy * ex[None, :]
        wx, wy = (ax - o[0])[None, :], (ay - o[1])[None, :]
        with np.errstate(divide="ignore", invalid="ignore"):
            t_ray = (wx * ey[None, :] - wy * ex[None, :]) / denom
            s_seg = (wx * dy - wy * dx) / denom
        valid = (np.abs(denom) > 1e-12) & (t_ray >= 0) & (s_seg >= 0) & (s_seg <= 1)
        dist = np.where(valid, t_ray, np.inf).min(axis=1)
        return np.where(dist <= max_range_m, dist, np.inf), cos, sin

    def scan(self, pose, layout: ScannerLayout | None = None,
             rng: np.random.Generator | None = None) -> np.ndarray:
        """Obstacle points p_j seen from ``pose`` (x, y, yaw), world frame, (N, 2) m.

        Range noise needs ``rng`` when ``layout.noise_sigma_m`` > 0.
        """
        layout = layout or ScannerLayout()
        angles = pose[2] + layout.beam_angles()
        dist, cos, sin = self._cast(pose, angles, layout.max_range_m)
        hit = np.isfinite(dist)
        d = dist[hit]
        if layout.noise_sigma_m > 0:
            if rng is None:
                raise ValueError("scanner noise_sigma_m > 0 needs a numpy Generator (rng)")
            d = np.maximum(d + rng.normal(0.0, layout.noise_sigma_m, d.shape), 0.0)
        out = np.empty((len(d), 2))
        out[:, 0] = pose[0] + d * cos[hit]
        out[:, 1] = pose[1] + d * sin[hit]
        return out

    def observe(self, pose, configuration: str, goal, time_s: float = 0.0,
                layout: ScannerLayout | None = None, rng: np.random.Generator | None = None,
                last_reconfiguration_ok: bool | None = None) -> Observation:
        """The Observation at ``pose`` (the same the PyBullet world builds)."""
        return Observation(pose=tuple(pose), configuration=configuration,
                           obstacle_points=self.scan(pose, layout, rng), goal=tuple(goal),
                           time_s=time_s, last_reconfiguration_ok=last_reconfiguration_ok)

    # ------------------------------------------------------------------------------------
    def clearance(self, xy, footprint: Footprint, heading: float,
                  extend_back_m: float = 0.0) -> float:
        """True clearance of the footprint at (xy, heading) to every obstacle, m (negative
        when overlapping; accurate to the boundary sampling, ``BOUNDARY_SPACING_M``; values
        above 1 m are lower bounds: farther edges are not looked at)."""
        pos = np.asarray(xy, dtype=float)[:2]
        # every part of the (lengthened) footprint is within R + |extend_back| of pos, so a
        # smallest distance below NEAR_MARGIN_M found among the points that near is the
        # smallest among those up to 1 m farther too
        base = footprint.bounding_radius_m + abs(extend_back_m)
        d = self._min_distance(pos, heading, footprint, extend_back_m, base + NEAR_MARGIN_M)
        if not d < NEAR_MARGIN_M:
            d = self._min_distance(pos, heading, footprint, extend_back_m, base + 1.0)
        if self._inside_one(float(pos[0]), float(pos[1])):
            d = min(d, -1e-9)
        return d

    def collides(self, xy, footprint: Footprint, heading: float,
                 extend_back_m: float = 0.0) -> bool:
        """Whether :meth:`clearance` is <= 0 (the footprint overlaps or touches an obstacle):
        only the boundary points within R + |extend_back| + ``NEAR_MARGIN_M`` are looked
        at (a farther point keeps more than ``NEAR_MARGIN_M``)."""
        x, y = float(xy[0]), float(xy[1])
        reach = footprint.bounding_radius_m + abs(extend_back_m) + NEAR_MARGIN_M
        if self._min_distance((x, y), heading, footprint, extend_back_m, reach) <= 0:
            return True
        return self._inside_one(x, y)

    def _clear_many(self, position, headings, footprint: Footprint) -> np.ndarray:
        pos = np.asarray(position, dtype=float)
        reach = footprint.bounding_radius_m + 0.05
        lo, hi = self._bx.searchsorted(pos[0] - reach), self._bx.searchsorted(pos[0] + reach)
        near = self._bz_sorted[lo:hi]
        near = near[np.abs(near.imag - pos[1]) <= reach]
        if len(near) == 0:
            return np.full(len(headings), np.inf)
        return min_box_distance(*box_excess(placed(near, pos, headings), footprint))

    def step(self, pose, configuration: str, decision, catalogue,
             tolerance_m: float = 0.02) -> StepResult:
        """Execute a decision: turn in place to ``decision.heading_rad`` (sampled so the
        footprint moves at most ``tolerance_m`` between checks) and reconfigure in place (the
        turn is made in the more compact of the two shapes), then drive straight (forwards or
        backwards) to ``decision.target_xy``. Stops before the first colliding pose.

        A reconfiguration is checked with the catalogue's sweep envelope of the change
        (``catalogue.sweep(old, new)``) at the heading where it is made; when the envelope
        overlaps an obstacle it is rejected (``collided`` and ``reconfiguration_ok`` False,
        the shape unchanged). A collision is reported only on a real overlap (clearance <= 0);
        the turn is sampled so that no part moves more than min(``tolerance_m``, 2 cm)
        between checks."""
        x, y, yaw = (float(v) for v in pose)
        pos = np.array([x, y])
        new_cfg = decision.configuration
        reconf_ok = None
        heading = float(decision.heading_rad)
        turn = wrap_angle(heading - yaw)
        turn_cfg = configuration
        if new_cfg != configuration:
            turn_first = turns_in_first(catalogue[configuration], catalogue[new_cfg])
            place_heading = yaw + turn if turn_first else yaw
            if not turn_first:
                turn_cfg = new_cfg
        fp_turn = catalogue[turn_cfg]
        res_m = min(float(tolerance_m), BOUNDARY_SPACING_M)
        n = max(int(math.ceil(abs(turn) * fp_turn.bounding_radius_m / res_m)), 1)
        headings = yaw + turn * np.arange(1, n + 1) / n
        if new_cfg != configuration:
            sweep_fp = catalogue.sweep(configuration, new_cfg) if hasattr(catalogue, "sweep") \
                else catalogue[new_cfg]
        if new_cfg != configuration and not turn_first:
            reconf_ok = not self.collides(pos, sweep_fp, place_heading)
            if not reconf_ok:
                return StepResult((x, y, yaw), configuration, True, False, 0.0)
            configuration = new_cfg
        if abs(turn) > 0:
            clear = self._clear_many(pos, headings, fp_turn) > 0
            if not clear.all():
                bad = int(np.argmin(clear))
                last = float(headings[bad - 1]) if bad > 0 else yaw
                return StepResult((x, y, last), configuration, True, reconf_ok, 0.0)
        if new_cfg != configuration:
            reconf_ok = not self.collides(pos, sweep_fp, place_heading)
            if not reconf_ok:
                return StepResult((x, y, heading), configuration, True, False, 0.0)
            configuration = new_cfg
        fp = catalogue[configuration]
        target = np.asarray(decision.target_xy, dtype=float)
        tx, ty = float(target[0]), float(target[1])
        travel = float(np.hypot(tx - x, ty - y))
        if travel < 1e-9:
            return StepResult((x, y, heading), configuration, False, reconf_ok, 0.0)
        along = (tx - x) * math.cos(heading) + (ty - y) * math.sin(heading)
        back = travel if along >= 0 else -travel
        if self.collides(target, fp, heading, extend_back_m=back):
            # find the last free point along the segment
            ts = np.linspace(0, 1, max(int(travel / tolerance_m), 2))
            last = pos
            for t in ts[1:]:
                p_t = pos + t * (target - pos)
                if self.collides(p_t, fp, heading):
                    break
                last = p_t
            return StepResult((float(last[0]), float(last[1]), heading), configuration, True,
                              reconf_ok, float(np.hypot(*(last - pos))))
        return StepResult((float(target[0]), float(target[1]), heading), configuration, False,
                          reconf_ok, travel)

    # ------------------------------------------------------------------------------------
    def to_grid(self, resolution_m: float = 0.05):
        """Rasterise the obstacles: (grid[ny, nx] bool, origin_xy, resolution_m). A cell is
        occupied when its centre is inside an obstacle or an edge passes through it."""
        if self._grid is not None and math.isclose(self._grid[2], resolution_m):
            occ, origin, r = self._grid
            return occ.copy(), origin, r
        x0, y0, x1, y1 = self.bounds
        nx = int(math.ceil((x1 - x0) / resolution_m))
        ny = int(math.ceil((y1 - y0) / resolution_m))
        xs = x0 + (np.arange(nx) + 0.5) * resolution_m
        ys = y0 + (np.arange(ny) + 0.5) * resolution_m
        gx, gy = np.meshgrid(xs, ys)
        centres = np.stack([gx.ravel(), gy.ravel()], axis=1)
        saved, self.walled = self.walled, False
        occ = self.inside_obstacle(centres).reshape(ny, nx)
        self.walled = saved
        if len(self.polygons):
            pts = np.vstack([self.boundary_points])
            i = np.floor((pts[:, 0] - x0) / resolution_m).astype(int)
            j = np.floor((pts[:, 1] - y0) / resolution_m).astype(int)
            ok = (i >= 0) & (j >= 0) & (i < nx) & (j < ny)
            occ[j[ok], i[ok]] = True
            if self.walled:
                occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = True
        return occ, (x0, y0), resolution_m


# ----------------------------------------------------------------------------------------
PLANAR_SPEED_M_S = 0.5
"""Simulated speed of the planar robot, m/s: about the tracked robot's cruising speed in
physics (its top speed is 0.7 m/s), so both engines' times compare."""

PLANAR_RECONFIGURATION_S = 3.0
"""Simulated duration of one reconfiguration in the planar world, s (the joint motors take
about 2-4 s for a change between the catalogue's shapes in physics)."""


class PlanarEngine:
    """The planar world as an engine of :class:`planner.episode.Episode`.

    Args:
        world: the :class:`PlanarWorld`. catalogue: the planner's footprints (the shapes it
            is checked in). start_pose: (x, y, yaw). layout: the scanner (default 360 beams).
        sweep_tolerance_m: how far a turning footprint may move between checks, m.
        joint_angles: ``configuration name -> arm angles`` of the robot the world stands in
            for (the trajectory records them); default none (the planar robot has no joints).

    Time advances at :data:`PLANAR_SPEED_M_S` along the driven path plus
    :data:`PLANAR_RECONFIGURATION_S` per reconfiguration; a decision that would overlap an
    obstacle stops short (see :meth:`PlanarWorld.step`) and counts in
    ``contacts_with_scene``.
    """

    name = "planar"

    def __init__(self, world: PlanarWorld, catalogue, start_pose,
                 layout: ScannerLayout | None = None, sweep_tolerance_m: float = 0.02,
                 joint_angles=None) -> None:
        self.world, self.catalogue, self.layout = world, catalogue, layout
        self._joint_angles = joint_angles
        self.sweep_tolerance_m = float(sweep_tolerance_m)
        self.start_pose = tuple(float(v) for v in start_pose)
        self.on_tick: list = []
        self.reset()

    physics_error = None  # no physics to break

    def reset(self) -> None:
        self._pose = self.start_pose
        self._time_s = 0.0
        self.contacts_with_scene = 0

    def sanity(self) -> dict:
        """No physics here: penetration and tilt are not measured."""
        return {"max_penetration_m": None, "max_tilt_deg": None, "nan_pose": False}

    def pose(self) -> tuple[float, float, float]:
        return self._pose

    def time_s(self) -> float:
        return self._time_s

    def sense(self, rng: np.random.Generator | None) -> np.ndarray:
        noisy = self.layout is not None and self.layout.noise_sigma_m > 0
        return self.world.scan(self._pose, self.layout, rng if noisy else None)

    def true_clearance(self, decision) -> float:
        return self.world.clearance(decision.target_xy, self.catalogue[decision.configuration],
                                    decision.heading_rad)

    def act(self, decision, configuration: str):
        from planner.episode import Outcome

        res = self.world.step(self._pose, configuration, decision, self.catalogue,
                              self.sweep_tolerance_m)
        entry = None
        if res.reconfiguration_ok is not None:
            ok = bool(res.reconfiguration_ok)
            entry = {"from": configuration, "to": decision.configuration, "reached": ok,
                     "duration_s": 0.0, "max_joint_error_rad": 0.0,
                     "reason": None if ok else "blocked", "ok": ok}
        if res.collided:
            self.contacts_with_scene += 1
        self._time_s += res.travelled_m / PLANAR_SPEED_M_S + \
            (PLANAR_RECONFIGURATION_S if res.reconfiguration_ok else 0.0)
        self._pose = res.pose
        return Outcome(res.configuration, entry)

    def joint_angles(self, configuration: str) -> np.ndarray:
        """The nominal arm angles of the shape (``joint_angles``), else none."""
        if self._joint_angles is None:
            return np.zeros(0)
        return np.asarray(self._joint_angles(configuration), dtype=float)

    def tipped_over(self) -> bool:
        return False

    def close(self) -> None:
        pass


def run_episode(world: PlanarWorld, planner, start_pose, goal, configuration: str | None = None,
                max_decisions: int = 1500, layout: ScannerLayout | None = None,
                rng: np.random.Generator | None = None,
                stuck_decisions: int | None = None,
                goal_tolerance_m: float | None = None,
                record_decisions: bool = False, max_time_s: float = math.inf):
    """Run ``planner`` in ``world`` from ``start_pose`` (x, y, yaw) to ``goal`` (x, y): the
    loop of :class:`planner.episode.Episode` in a :class:`PlanarEngine`, with its stop
    rules (the goal within ``goal_tolerance_m``, default the planner's, plus
    ``ARRIVAL_SLACK_M``: "reached"; ``stuck_decisions`` (default ``STUCK_DECISIONS``)
    decisions without 1 cm of progress: "stuck"; ``max_decisions`` or ``max_time_s``:
    "timeout"; the planner's ``Decision.unreachable``: "unreachable"). ``rng`` drives the
    scanner noise only. Returns a :class:`planner.episode.EpisodeResult`
    (``record_decisions`` is kept for compatibility: the decisions are always in
    ``decision_list``).

    Raises ``ValueError`` for a start or goal outside the world, a goal inside an obstacle
    (it can never be reached), a start pose colliding in ``configuration``, and
    ``max_decisions`` or ``stuck_decisions`` that is not an integer >= 1.
    """
    from planner.episode import STUCK_DECISIONS, Episode, StopRules

    stuck_decisions = STUCK_DECISIONS if stuck_decisions is None else stuck_decisions
    for label, value in (("max_decisions", max_decisions), ("stuck_decisions", stuck_decisions)):
        if not is_int(value) or value < 1:
            raise ValueError(f"{label} must be an integer >= 1, got {value!r}")
    if goal_tolerance_m is not None and not (is_number(goal_tolerance_m)
                                             and goal_tolerance_m > 0):
        raise ValueError(f"goal_tolerance_m must be None or a finite number > 0, "
                         f"got {goal_tolerance_m!r}")
    finite_numbers(start_pose, 3, "start_pose", "(x, y, yaw)")
    finite_numbers(goal, 2, "goal", "(x, y)")
    world.check_inside(goal, "goal")
    world.check_inside(start_pose[:2], "start")
    if world.inside_obstacle(np.array([goal], dtype=float))[0]:
        raise ValueError(f"goal {tuple(float(v) for v in goal)} lies inside an obstacle; "
                         f"expected a goal in free space")
    catalogue = planner.catalogue
    configuration = configuration or getattr(planner, "home", catalogue.travelling)
    if not isinstance(configuration, str) or configuration not in catalogue:
        raise ValueError(f"unknown configuration {configuration!r}; catalogue has "
                         f"{', '.join(catalogue)}")
    if world.clearance(start_pose[:2], catalogue[configuration], start_pose[2]) <= 0:
        raise ValueError(f"start pose {tuple(start_pose)} collides in configuration "
                         f"{configuration!r}")
    tol = goal_tolerance_m if goal_tolerance_m is not None else planner.params.goal_tolerance_m
    engine = PlanarEngine(world, catalogue, start_pose, layout,
                          planner.params.sweep_tolerance_m)
    rules = StopRules(goal_tolerance_m=tol, max_decisions=int(max_decisions),
                      max_time_s=max_time_s, stuck_decisions=int(stuck_decisions))
    episode = Episode(engine, planner, start_pose, goal, configuration, rules, noise_rng=rng,
                      labels={"planner": getattr(planner, "name", "planner"),
                              "engine": "planar", "seed": getattr(planner, "seed", 0),
                              "params": planner.params.to_dict()})
    return episode.run()


def __getattr__(name: str):
    if name == "EpisodeRecord":  # the former name of the one result type
        from planner.episode import EpisodeResult

        return EpisodeResult
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
