"""A laser range scanner built on PyBullet's ``rayTestBatch``.

The sensor frame is x forward, y left, z up (REP-103). Beam ``b`` of layer ``l`` points at
azimuth ``azimuth_deg[b]`` (about z, 0 = forward, counter-clockwise positive) and elevation
``elevation_deg[l]`` (above the sensor's xy plane). A ray runs from ``range_min_m`` to
``range_max_m`` along its direction. Rays are cast in chunks of at most
:data:`MAX_RAYS_PER_BATCH` (a batch of exactly 16384 rays returns nothing, bullet3 issue
4215) and every chunk's result length is checked.

Self-hits: the excluded bodies (the mount body by default, plus ``exclude_bodies``) are
looked through, never reported. Each is given a collision filter group bit of its own
(:data:`EXCLUSION_BITS`, its collision mask stays "all", so it collides as before) and the
scanner's rays carry a mask without those bits, so Bullet skips them in one cast. For the
time of the cast only (on scanners with beams below the horizontal, by default), the mask
of their links that touch nothing also leaves out the rays' own group (:data:`RAY_GROUP`):
Bullet then skips them before testing their shapes,
which the rays' mask alone does not do (same hits; an 8 x 360 scan on the
robot takes a quarter of the time). Where that
is not possible (single links given as (body, link), or no free bit), a ray whose first hit
is excluded is cast again from just beyond that hit, up to ``ScannerParams.max_self_passes``
times.

The planar obstacle points ``p_j`` of the planner are the world-frame hit points whose
height lies in the robot body's band ``z_band_m`` (metres above the floor, z = 0), projected
to the floor: a slab the robot fits under is not an obstacle, nor is the floor itself.

The steps around the cast (the ray ends in the world, reading pybullet's result tuples, the
ranges, the points and the planar points) run in ``amoeba_bullet._raycast``, a small C
module setup.py builds where a C compiler is. Without it, and for scans that re-cast
self-hits or need more than one batch, numpy makes the same steps; both sum every
R p + o term by term in the same order, so a scan gives the same bits either way.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from contextlib import contextmanager
from dataclasses import dataclass, field
from operator import itemgetter

import numpy as np
import pybullet as p

from amoeba_bullet.errors import UserInputError
from planner.checks import is_int, is_number

try:  # the per-scan work in one C pass each (setup.py builds it where a C compiler is)
    from amoeba_bullet import _raycast
except ImportError:  # built without a C compiler: the same steps in numpy
    _raycast = None

#: Largest rayTestBatch chunk that is safe (16384 itself returns nothing).
MAX_RAYS_PER_BATCH = 16383
#: How far past an excluded (self) hit the ray is cast again, metres.
SELF_HIT_STEP_M = 1e-3
#: Collision filter group bits given to the bodies scanners look through, one per body
#: (bit 0 is Bullet's default group of dynamic bodies, bit 1 that of static ones).
EXCLUSION_BITS = tuple(1 << k for k in range(8, 31))
_exclusion_bits: dict[int, dict[int, int]] = {}  # client id -> {body id: bit}
#: The collision filter group of PyBullet's ray casts (Bullet's DefaultFilter). A ray whose
#: mask lacks a body's group is still tested against that body's shapes and the hit thrown
#: away afterwards (on the robot, whose 25 links the rays start among: about 28 of the
#: 37 CPU ms of an 8 x 360 scan); a body whose own mask lacks the rays' group is skipped
#: before any shape test.
RAY_GROUP = 1
#: The mask excluded bodies carry while a scan casts (every bit but :data:`RAY_GROUP`).
SKIP_RAYS_MASK = -1 & ~RAY_GROUP


def _exclusion_bit(client_id: int, body: int) -> int | None:
    """The group bit of ``body`` in ``client_id`` (the same for every scanner), or None
    when all are taken."""
    owned = _exclusion_bits.setdefault(client_id, {})
    if body not in owned:
        taken = set(owned.values())
        free = [bit for bit in EXCLUSION_BITS if bit not in taken]
        if not free:
            return None
        owned[body] = free[0]
    return owned[body]


def _is_pair(v) -> bool:
    """A tuple, list or array of exactly two finite real numbers."""
    return isinstance(v, (tuple, list, np.ndarray)) and len(v) == 2 and all(is_number(x) for x in v)


FLOOR_NOISE_SIGMAS = 3.5
"""With range noise, a hit of a downward beam lying within this many noise standard
deviations (along the beam) of where the beam meets the floor (z = 0) is a floor return,
not an obstacle (a ray ground test). A floor return's height error is the range error times
the sine of the beam's depression: with 2 cm noise the -45 deg layer's floor returns rise up
to 4 cm at 3 sigma, into the body band (from 0.03 m), and phantom obstacles round the robot
closed every way out. A floor return passes this test about once in 4,300."""

FLOOR_CONFIRM_SIGMAS = 5.0
"""... and a hit above that but within this many deviations of the floor is an obstacle only
where a neighbouring beam (the next one in azimuth or elevation) also hit one: an obstacle
is hit by several beams, while two floor returns that both passed the ground test side by
side are about one in 4 million. A higher single ground test hid the 5-9 cm rubble near the
robot from the steep layers (with 2 cm noise its tracks touched it on building 1000)."""


@dataclass
class ScannerParams:
    """Laser scanner parameters (lengths in metres, angles in degrees).

    ``beams`` per layer over ``fov_deg`` (360 = all around, no duplicated end beam);
    ``layers`` evenly spread over ``vertical_fov_deg`` = (lowest, highest) elevation, or a
    single planar layer at elevation 0 when ``layers == 1``; ranges kept in
    [``range_min_m``, ``range_max_m``]; ``rate_hz`` the nominal scan rate (``period_s``, for
    callers that schedule scans by time; the simulation scans once per decision); Gaussian
    range noise ``noise_std_m`` (applied only with a passed numpy Generator); ``threads``
    for rayTestBatch (0 = all cores); ``z_band_m`` the robot body's height band for planar
    points; ``sensor_height_m`` the sensor height for scans from a planar pose with no
    robot; ``max_self_passes`` the most re-casts through the robot's own links;
    ``hit_bodies`` also record which body each beam hit (``Scan.hit_body``; one more read
    of every ray's result, about 8 us per 360 rays, so it is off unless asked for).
    """

    beams: int = 360
    layers: int = 1
    fov_deg: float = 360.0
    vertical_fov_deg: tuple[float, float] = (-15.0, 15.0)
    range_min_m: float = 0.05
    range_max_m: float = 10.0
    rate_hz: float = 10.0
    noise_std_m: float = 0.0
    threads: int = 0
    z_band_m: tuple[float, float] = (0.03, 0.45)
    sensor_height_m: float = 0.42
    max_self_passes: int = 16
    hit_bodies: bool = False

    def __post_init__(self) -> None:
        def bad(name, expected):
            return UserInputError(
                f"scanner {name}: expected {expected} (got {getattr(self, name)!r})"
            )

        for name, low in (("beams", 1), ("layers", 1), ("threads", 0), ("max_self_passes", 0)):
            if not is_int(getattr(self, name)) or getattr(self, name) < low:
                extra = " (0 = all cores)" if name == "threads" else ""
                raise bad(name, f"an integer >= {low}{extra}")
        if not is_number(self.fov_deg) or not 0 < self.fov_deg <= 360:
            raise bad("fov_deg", "a field of view in (0, 360] degrees")
        if not _is_pair(self.vertical_fov_deg) or not (
            -90 <= self.vertical_fov_deg[0] <= self.vertical_fov_deg[1] <= 90
        ):
            raise bad("vertical_fov_deg", "(lowest, highest) elevations within [-90, 90] degrees")
        if not is_number(self.range_min_m) or self.range_min_m < 0:
            raise bad("range_min_m", "a finite distance >= 0 m")
        if not is_number(self.range_max_m) or not self.range_min_m < self.range_max_m:
            raise bad("range_max_m", f"a finite distance > range_min_m = {self.range_min_m!r} m")
        if not is_number(self.rate_hz) or self.rate_hz <= 0:
            raise bad("rate_hz", "a finite rate > 0 Hz")
        if not is_number(self.noise_std_m) or self.noise_std_m < 0:
            raise bad("noise_std_m", "a finite standard deviation >= 0 m")
        if not isinstance(self.hit_bodies, bool):
            raise bad("hit_bodies", "True or False")
        if not _is_pair(self.z_band_m) or not self.z_band_m[0] < self.z_band_m[1]:
            raise bad("z_band_m", "(low, high) finite heights with low < high")
        if not is_number(self.sensor_height_m) or self.sensor_height_m <= 0:
            raise bad("sensor_height_m", "a finite height > 0 m")

    @property
    def period_s(self) -> float:
        """Time between two scans, seconds."""
        return 1.0 / self.rate_hz

    def azimuths_deg(self) -> np.ndarray:
        """Beam azimuths (beams,), degrees, counter-clockwise from x forward."""
        if self.fov_deg >= 360.0:
            return -180.0 + np.arange(self.beams) * (360.0 / self.beams)
        if self.beams == 1:
            return np.zeros(1)
        return np.linspace(-self.fov_deg / 2, self.fov_deg / 2, self.beams)

    def elevations_deg(self) -> np.ndarray:
        """Layer elevations (layers,), degrees above the sensor's xy plane."""
        if self.layers == 1:
            return np.zeros(1)
        return np.linspace(self.vertical_fov_deg[0], self.vertical_fov_deg[1], self.layers)

    def directions(self) -> np.ndarray:
        """Unit ray directions in the sensor frame, (layers * beams, 3), layer-major."""
        az = np.radians(self.azimuths_deg())[None, :]
        el = np.radians(self.elevations_deg())[:, None]
        d = np.stack(
            [np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el) * np.ones_like(az)],
            axis=-1,
        )
        return d.reshape(-1, 3)


@dataclass
class Scan:
    """One scan. Shapes: L layers, B beams, N hits, M planar points; metres, world = floor frame.

    ``ranges`` (L, B) distance from the sensor origin, ``inf`` where nothing was hit;
    ``hit`` (L, B) bool; ``hit_body`` (L, B) body id hit (-1 none), or None unless
    ``ScannerParams.hit_bodies``; ``points_sensor`` and
    ``points_world`` (N, 3) the hits in layer-major beam order; ``planar_points`` (M, 2) the
    world hits whose z lies in ``z_band_m``, projected to the floor (the planner's ``p_j``),
    less the floor returns of a scan with range noise ``noise_std_m`` (:meth:`band_mask`).
    """

    time_s: float
    origin_world: np.ndarray
    rotation_world: np.ndarray
    azimuth_deg: np.ndarray
    elevation_deg: np.ndarray
    ranges: np.ndarray
    hit: np.ndarray
    hit_body: np.ndarray | None
    points_sensor: np.ndarray
    points_world: np.ndarray
    planar_points: np.ndarray
    z_band_m: tuple[float, float] = (0.03, 0.45)
    noise_std_m: float = 0.0
    _band: np.ndarray | None = field(default=None, init=False, repr=False, compare=False)

    @property
    def n_points(self) -> int:
        return int(self.points_world.shape[0])

    def band_mask(self) -> np.ndarray:
        """(N,) which hits are ``planar_points``: those whose z lies in ``z_band_m``, less,
        in a scan with range noise (``noise_std_m`` > 0), the floor returns of downward
        beams (:data:`FLOOR_NOISE_SIGMAS`) and the lone hits barely above the floor
        (:data:`FLOOR_CONFIRM_SIGMAS`). Computed once per scan."""
        if self._band is None:
            self._band = self._band_mask()
        return self._band

    def _band_mask(self) -> np.ndarray:
        z = self.points_world[:, 2]
        keep = z >= self.z_band_m[0]
        keep &= z <= self.z_band_m[1]
        if self.noise_std_m <= 0 or not len(z):
            return keep
        rel = self.points_world - self.origin_world
        down = -rel[:, 2] / np.maximum(np.linalg.norm(rel, axis=1), 1e-12)
        above = np.where(down > 0, z / (self.noise_std_m * np.maximum(down, 1e-12)), np.inf)
        keep &= above > FLOOR_NOISE_SIGMAS
        unsure = keep & (above <= FLOOR_CONFIRM_SIGMAS)
        if unsure.any():
            grid = np.zeros(self.hit.shape, dtype=bool)
            beam = np.flatnonzero(self.hit.reshape(-1))
            grid.reshape(-1)[beam[keep]] = True
            near = np.zeros_like(grid)
            near[1:] |= grid[:-1]
            near[:-1] |= grid[1:]
            near[:, 1:] |= grid[:, :-1]
            near[:, :-1] |= grid[:, 1:]
            az = np.asarray(self.azimuth_deg, dtype=float)
            if len(az) > 2 and math.isclose((az[1] - az[0]) * len(az), 360.0):
                near[:, 0] |= grid[:, -1]  # all round: the first and last beams are neighbours
                near[:, -1] |= grid[:, 0]
            keep &= ~unsure | near.reshape(-1)[beam]
        return keep

    @property
    def planar_heights_m(self) -> np.ndarray:
        """(M,) the z (m) of each hit of ``planar_points``, in their order: the heights a
        map needs to tell which cells a tilted beam saw free."""
        return self.points_world[self.band_mask(), 2]

    def sector_min_ranges(self, n_sectors: int = 8, in_band: bool = False) -> list[float]:
        """Minimum range (m, ``inf`` if no return) in ``n_sectors`` equal azimuth sectors.

        Sector k covers azimuths [-180 + k * 360 / n, -180 + (k + 1) * 360 / n) degrees in
        the sensor frame, over all layers. ``in_band``: only the returns of the planar points
        (:meth:`band_mask`: obstacles to the body; floor and overhead returns ignored).
        """
        ranges = self.ranges
        if in_band:
            keep = np.zeros(self.hit.size, dtype=bool)
            keep[self.hit.reshape(-1)] = self.band_mask()
            ranges = np.where(keep.reshape(self.hit.shape), ranges, np.inf)
        width = 360.0 / n_sectors
        k = np.floor((np.mod(self.azimuth_deg + 180.0, 360.0)) / width).astype(int) % n_sectors
        per_beam = np.min(ranges, axis=0)
        return [
            float(np.min(per_beam[k == s])) if np.any(k == s) else math.inf
            for s in range(n_sectors)
        ]


def frame_matrix(position, q) -> np.ndarray:
    """(4, 3) matrix ``F = [R^T; t]`` of the frame at ``position`` with quaternion ``q``
    (x, y, z, w): a sensor-frame point ``p`` (row) is ``[p, 1] @ F`` in the world."""
    x, y, z, w = (float(v) for v in q)
    n = x * x + y * y + z * z + w * w
    s = 2.0 / n if n > 0 else 0.0
    tx, ty, tz = (float(v) for v in position)
    return np.array(
        [
            [1 - s * (y * y + z * z), s * (x * y + z * w), s * (x * z - y * w)],
            [s * (x * y - z * w), 1 - s * (x * x + z * z), s * (y * z + x * w)],
            [s * (x * z + y * w), s * (y * z - x * w), 1 - s * (x * x + y * y)],
            [tx, ty, tz],
        ]
    )


def to_world(points: np.ndarray, frame: np.ndarray) -> np.ndarray:
    """Sensor-frame points (M, 3) in the world, (M, 3): R p + o for the (4, 3) ``frame`` of
    :func:`frame_matrix`, summed term by term in the order ``_raycast`` uses (a matrix
    product may fuse or reorder the terms), so both give the same bits."""
    out = np.multiply.outer(points[:, 0], frame[0])
    out += np.multiply.outer(points[:, 1], frame[1])
    out += np.multiply.outer(points[:, 2], frame[2])
    out += frame[3]
    return out


_BODY, _LINK, _FRACTION = itemgetter(0), itemgetter(1), itemgetter(2)


def _read_results(res, m: int, want_links: bool, want_bodies: bool = True):
    if len(res) != m:
        raise RuntimeError(f"rayTestBatch returned {len(res)} results for {m} rays")
    # np.fromiter over C item getters of only the fields needed is the cheapest way to read
    # the result tuples (half the time of zip(*res) with np.array)
    return (
        np.fromiter(map(_BODY, res), np.int64, m) if want_bodies else None,
        np.fromiter(map(_LINK, res), np.int64, m) if want_links else None,
        np.fromiter(map(_FRACTION, res), np.float64, m),
    )


def cast_rays(
    client_id: int,
    ray_from: np.ndarray,
    ray_to: np.ndarray,
    threads: int = 0,
    want_links: bool = True,
    mask: int = -1,
    want_bodies: bool = True,
):
    """Cast rays (N, 3) -> (N, 3) in chunks under the batch limit; ``mask`` is Bullet's
    ``collisionFilterMask`` (bodies whose group shares no bit with it are not hit).

    Returns ``(body_ids (N,) int or None, link_ids (N,) int or None, fractions (N,)
    float)``; body -1 and fraction 1 where nothing was hit (a hit's fraction is always
    below 1); body ids only if ``want_bodies``, link ids only if ``want_links``. Raises
    RuntimeError if PyBullet returns a wrong count.
    """
    n = len(ray_from)
    kw = {} if mask == -1 else {"collisionFilterMask": int(mask)}
    if n <= MAX_RAYS_PER_BATCH:
        res = p.rayTestBatch(ray_from, ray_to, numThreads=threads, physicsClientId=client_id, **kw)
        return _read_results(res, n, want_links, want_bodies)
    parts = []
    for start in range(0, n, MAX_RAYS_PER_BATCH):
        stop = min(start + MAX_RAYS_PER_BATCH, n)
        res = p.rayTestBatch(
            ray_from[start:stop],
            ray_to[start:stop],
            numThreads=threads,
            physicsClientId=client_id,
            **kw,
        )
        parts.append(_read_results(res, stop - start, want_links, want_bodies))
    bodies, links, fractions = (
        np.concatenate(col) if col[0] is not None else None for col in zip(*parts, strict=True)
    )
    return bodies, links, fractions


class LaserScanner:
    """A scanner mounted on a robot link, or scanning from explicit poses.

    ``mount`` = (body_id, link_index) (link -1 = base); the sensor frame is that link's URDF
    frame. ``exclude_bodies``: body ids, or (body_id, link_index) pairs, whose hits are
    self-hits; the whole mount body is excluded unless ``exclude_mount_body`` is False.
    ``filter_excluded``: put whole excluded bodies in a collision filter group of their own
    that the rays skip (module docstring); this sets their group with
    ``setCollisionFilterGroupMask`` (mask all), so rays of other callers that pass a
    ``collisionFilterMask`` without that bit miss them too. False: re-cast only.
    ``prune_excluded``: during each cast, also take the untouched filtered links out of the
    rays' group (:meth:`skipping_excluded`); it costs about 40 us a scan and saves where
    rays run among the robot's links. None (default): when some beam points below the
    sensor's horizontal plane, where the body it is mounted on lies (a level scan from the
    top of the robot crosses none of its links and would only pay the 40 us).
    A client that is not connected, or a mount or excluded body or link that does not exist
    in it, raises :class:`UserInputError` naming the value.
    """

    def __init__(
        self,
        client_id: int,
        params: ScannerParams | None = None,
        mount: tuple[int, int] | None = None,
        exclude_bodies: Iterable[int | tuple[int, int]] = (),
        exclude_mount_body: bool = True,
        filter_excluded: bool = True,
        prune_excluded: bool | None = None,
    ) -> None:
        if not is_int(client_id) or not p.isConnected(physicsClientId=int(client_id)):
            raise UserInputError(
                f"scanner client_id: expected the id of a connected PyBullet physics client "
                f"(got {client_id!r})"
            )
        self.client_id = int(client_id)
        if params is not None and not isinstance(params, ScannerParams):
            raise UserInputError(f"scanner params: expected a ScannerParams (got {params!r})")
        for name, flag in (
            ("exclude_mount_body", exclude_mount_body),
            ("filter_excluded", filter_excluded),
        ):
            if not isinstance(flag, bool):
                raise UserInputError(f"scanner {name}: expected True or False (got {flag!r})")
        if prune_excluded is not None and not isinstance(prune_excluded, bool):
            raise UserInputError("scanner prune_excluded: expected True, False or None "
                                 f"(got {prune_excluded!r})")
        if mount is not None:
            mount = self._body_link(mount, "mount")
        self.params = params or ScannerParams()
        self.mount = mount
        self._dirs = np.ascontiguousarray(self.params.directions(), dtype=np.float64)
        self._az = self.params.azimuths_deg()
        self._el = self.params.elevations_deg()
        if isinstance(exclude_bodies, (str, bytes)) or not isinstance(exclude_bodies, Iterable):
            raise UserInputError(
                "scanner exclude_bodies: expected a list of body ids or (body_id, link_index) "
                f"pairs (got {exclude_bodies!r})"
            )
        bodies, pairs = set(), set()
        for k, item in enumerate(exclude_bodies):
            if isinstance(item, (tuple, list)):
                pairs.add(self._body_link(item, f"exclude_bodies[{k}]"))
            else:
                bodies.add(self._body(item, f"exclude_bodies[{k}]", item))
        if mount is not None and exclude_mount_body:
            bodies.add(int(mount[0]))
        self.exclude_bodies = frozenset(bodies)
        self.exclude_links = frozenset(pairs)
        self.ray_mask = -1
        recast = set(bodies)  # the excluded bodies the rays' mask does not skip
        #: body -> (link, group bit) of every link the rays skip: during a cast its mask
        #: may leave out the rays' group (see :meth:`skipping_excluded`)
        self._filtered_links: dict[int, list[tuple[int, int]]] = {}
        for body in sorted(bodies) if filter_excluded else ():
            bit = _exclusion_bit(self.client_id, body)
            if bit is None:
                continue  # re-cast instead
            for link in range(-1, p.getNumJoints(body, physicsClientId=self.client_id)):
                p.setCollisionFilterGroupMask(body, link, bit, -1, physicsClientId=self.client_id)
                self._filtered_links.setdefault(body, []).append((link, bit))
            self.ray_mask &= ~bit
            recast.discard(body)
        if prune_excluded is None:
            prune_excluded = bool((self._dirs[:, 2] < 0).any())
        if not prune_excluded:
            self._filtered_links.clear()
        self._exclude_array = np.array(sorted(recast), dtype=np.int64)
        self._pair_keys = np.array(sorted(b * 100003 + (l + 1) for b, l in pairs), dtype=np.int64)
        # ray starts then ray ends in sensor coordinates (2 * rays, 3), moved into the world
        # together at each scan
        prm = self.params
        self._ends_sensor = np.ascontiguousarray(
            np.concatenate([self._dirs * prm.range_min_m, self._dirs * prm.range_max_m])
        )
        self._shape = (prm.layers, prm.beams)
        self._cast_kw = {"numThreads": prm.threads, "physicsClientId": self.client_id}
        if self.ray_mask != -1:
            self._cast_kw["collisionFilterMask"] = self.ray_mask
        self._level = not self._dirs[:, 2].any()  # every beam in the sensor's xy plane
        self._dirs_t = np.ascontiguousarray(self._dirs.T)  # (3, rays)
        self._span_m = prm.range_max_m - prm.range_min_m
        self._compiled = _raycast is not None  # False: every scan takes the numpy steps

    def _body(self, body, name: str, given) -> int:
        """``body`` if it is the id of a body in this physics client, else UserInputError
        naming ``name`` and the ``given`` value."""
        if is_int(body):
            try:
                p.getBodyInfo(int(body), physicsClientId=self.client_id)
                return int(body)
            except p.error:
                pass
        missing = ", no such body" if is_int(body) else ""
        raise UserInputError(
            f"scanner {name}: expected the id of a body in physics client {self.client_id} "
            f"(got {given!r}{missing})"
        )

    def _body_link(self, pair, name: str) -> tuple[int, int]:
        """``pair`` as (body_id, link_index) of an existing body and link (-1 = base), else
        UserInputError naming ``name`` and the pair."""
        if not isinstance(pair, (tuple, list)) or len(pair) != 2:
            raise UserInputError(
                f"scanner {name}: expected a pair (body_id, link_index) (got {pair!r})"
            )
        body = self._body(pair[0], name, pair)
        link = pair[1]
        n = p.getNumJoints(body, physicsClientId=self.client_id)
        if not is_int(link) or not -1 <= link < n:
            links = f"-1 (base) or 0..{n - 1}" if n else "-1 (base, it has no other links)"
            raise UserInputError(
                f"scanner {name}: expected link_index {links} of body {body} (got {pair!r})"
            )
        return body, int(link)

    # ------------------------------------------------------------------ pose
    def sensor_pose(self, pose=None) -> tuple[np.ndarray, np.ndarray]:
        """World position (3,) and rotation (3, 3) of the sensor frame.

        ``pose`` may be (x, y, yaw_deg) (sensor at ``params.sensor_height_m``), or
        (position (3,), quaternion (x, y, z, w)); without it, the mount link's frame.
        """
        frame = self.sensor_frame(pose)
        return frame[3], frame[:3].T

    def sensor_frame(self, pose=None) -> np.ndarray:
        """The sensor frame as the (4, 3) matrix of :func:`frame_matrix` (``pose`` as in
        :meth:`sensor_pose`): one product takes sensor-frame points to the world."""
        if pose is not None:
            if len(pose) == 3 and not hasattr(pose[0], "__len__"):  # (x, y, yaw_deg)
                x, y, yaw = pose
                yaw = math.radians(yaw)
                c, s = math.cos(yaw), math.sin(yaw)
                h = self.params.sensor_height_m
                # from a flat tuple: cheaper to convert than nested lists
                return np.array(
                    (c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0, x, y, h), dtype=np.float64
                ).reshape(4, 3)
            pos, quat = pose
            return frame_matrix(pos, quat)
        if self.mount is None:
            raise ValueError("LaserScanner.scan: no mount given, pass pose=(x, y, yaw_deg)")
        body, link = self.mount
        if link < 0:
            pos, quat = p.getBasePositionAndOrientation(body, physicsClientId=self.client_id)
        else:
            state = p.getLinkState(
                body, link, computeForwardKinematics=True, physicsClientId=self.client_id
            )
            pos, quat = state[4], state[5]
        return frame_matrix(pos, quat)

    @contextmanager
    def skipping_excluded(self):
        """While inside, the links the rays look through that touch nothing also leave the
        rays' group out of their collision mask, so Bullet skips them before any shape
        test; their mask is "all" again on leaving.

        PyBullet takes a link out of the collision world and puts it back to change its
        filter, which drops the cached contact points of that link: a link with contact
        points keeps its mask (the rays test its shapes as before). Links that touch
        nothing lose nothing, so a run scans without changing its physics (a test drives
        the robot with and without scans and compares the poses bit for bit)."""
        cid, changed = self.client_id, []
        for body, links in self._filtered_links.items():
            touching = {c[3] for c in p.getContactPoints(bodyA=body, physicsClientId=cid)}
            for link, bit in links:
                if link not in touching:
                    p.setCollisionFilterGroupMask(body, link, bit, SKIP_RAYS_MASK,
                                                  physicsClientId=cid)
                    changed.append((body, link, bit))
        try:
            yield
        finally:
            for body, link, bit in changed:
                p.setCollisionFilterGroupMask(body, link, bit, -1, physicsClientId=cid)

    def _excluded(self, bodies: np.ndarray, links: np.ndarray) -> np.ndarray:
        excl = self._exclude_array
        if len(excl) == 1:  # the usual case, the mount body: one comparison, not np.isin
            mask = bodies == excl[0]
        elif len(excl):
            mask = np.isin(bodies, excl)
        else:
            mask = np.zeros(len(bodies), dtype=bool)
        if len(self._pair_keys):
            mask |= np.isin(bodies * 100003 + (links + 1), self._pair_keys) & (bodies >= 0)
        return mask

    def _recast_self_hits(self, origin, dirs_w, end, bodies, links, dist, again) -> None:
        """Cast again, from just past the hit, every ray whose first hit is an excluded body
        (the robot's own links, mask ``again``); arrays are updated in place."""
        prm = self.params
        # a ray restarted within a link's collision margin reports that link again at
        # fraction 0; the restart step doubles for such rays until they get out
        step = np.full(len(dist), SELF_HIT_STEP_M)
        passes = 0
        while np.any(again) and passes < prm.max_self_passes:
            idx = np.nonzero(again)[0]
            restart = dist[idx] + step[idx]
            ok = restart < prm.range_max_m
            bodies[idx[~ok]], again[idx[~ok]] = -1, False
            idx, restart = idx[ok], restart[ok]
            if len(idx) == 0:
                break
            b2, l2, f2 = cast_rays(
                self.client_id,
                origin + dirs_w[idx] * restart[:, None],
                end[idx],
                prm.threads,
                mask=self.ray_mask,
            )
            bodies[idx], links[idx] = b2, l2
            dist[idx] = restart + f2 * (prm.range_max_m - restart)
            again[:] = False
            again[idx] = self._excluded(b2, l2)
            stuck = again[idx] & (f2 == 0.0)
            step[idx] = np.where(stuck, 2.0 * step[idx], SELF_HIT_STEP_M)
            passes += 1
        bodies[again] = -1  # still a self-hit after max passes: no return

    # ------------------------------------------------------------------ scan
    def scan(self, rng: np.random.Generator | None = None, pose=None, time_s: float = 0.0) -> Scan:
        """Cast all beams once and return a :class:`Scan`.

        Noise ``params.noise_std_m`` is added to hit ranges only when ``rng`` is given.
        """
        frame = self.sensor_frame(pose)
        n = len(self._dirs)
        if self._compiled:
            ends = np.empty((2 * n, 3))
            _raycast.ends(self._ends_sensor, frame, ends)
        else:
            ends = to_world(self._ends_sensor, frame)
        start, end = ends[:n], ends[n:]
        want_links = bool(len(self._pair_keys))
        check_self = want_links or bool(len(self._exclude_array))
        with self.skipping_excluded():
            if self._compiled and not check_self and n <= MAX_RAYS_PER_BATCH:
                scan = self._scan_compiled(frame, start, end, rng, time_s)
            else:
                bodies, hit, dist = self._cast_ranges(frame, start, end, check_self,
                                                      want_links)
                scan = self._scan_from_ranges(frame, bodies, hit, dist, rng, time_s)
        if rng is not None and self.params.noise_std_m > 0:
            # noisy floor returns of downward beams are no obstacles (FLOOR_NOISE_SIGMAS)
            scan.noise_std_m = float(self.params.noise_std_m)
            scan.planar_points = scan.points_world[scan.band_mask(), :2]
        return scan

    def _cast_ranges(self, frame, start, end, check_self: bool, want_links: bool):
        """The numpy steps' cast: (body ids or None, hit mask or None, ranges), each (n,);
        beams that hit the robot's own excluded links are cast again past them."""
        prm = self.params
        n = len(start)
        origin = frame[3]
        want_bodies = check_self or prm.hit_bodies
        if n <= MAX_RAYS_PER_BATCH and not (want_bodies or want_links):
            # one batch, fractions only: cast_rays' steps without its call overhead
            res = p.rayTestBatch(start, end, **self._cast_kw)
            bodies, links, frac = _read_results(res, n, False, False)
            del res
        else:
            bodies, links, frac = cast_rays(
                self.client_id, start, end, prm.threads, want_links, self.ray_mask, want_bodies
            )
        # a hit's fraction is below 1, a miss's exactly 1: the hit mask needs no body ids
        hit = frac < 1.0 if bodies is None else None
        dist = frac  # the fractions become ranges in place
        dist *= self._span_m
        dist += prm.range_min_m
        if check_self:
            again = self._excluded(bodies, links)
            if again.any():
                if links is None:
                    links = np.full(n, -1, dtype=np.int64)
                dirs_w = self._dirs @ frame[:3]
                self._recast_self_hits(origin, dirs_w, end, bodies, links, dist, again)
        return bodies, hit, dist

    def _scan_from_ranges(self, frame, bodies, hit, dist, rng, time_s) -> Scan:
        """The numpy steps after the cast: noise, the points in both frames, the band."""
        prm = self.params
        n = len(dist)
        origin, rot = frame[3], frame[:3].T
        if hit is None:
            hit = bodies >= 0
        # every beam returning (walls all round, the usual indoor case) needs no indexing
        idx = None if np.count_nonzero(hit) == n else np.flatnonzero(hit)
        r = dist if idx is None else dist.take(idx)  # hit ranges
        if rng is not None and prm.noise_std_m > 0 and len(r):
            r = np.clip(
                r + rng.normal(0.0, prm.noise_std_m, size=len(r)), prm.range_min_m, prm.range_max_m
            )
        # points are computed as (3, N) rows, whose element-wise operations run along N
        # instead of broadcasting over rows of 3; the Scan holds their (N, 3) views
        if idx is None:
            ranges = r
            pts_s = self._dirs_t * r
        else:
            ranges = np.full(n, np.inf)
            ranges[idx] = r
            pts_s = self._dirs_t.take(idx, axis=1)
            pts_s *= r
        pts_w = to_world(pts_s.T, frame).T  # (3, N) rows like pts_s
        z0, z1 = prm.z_band_m
        if self._level and frame[0, 2] == 0.0 and frame[1, 2] == 0.0:
            # level beams in a frame whose x and y axes are level: every point lies
            # exactly at the sensor's height
            planar = pts_w[:2].T.copy() if z0 <= origin[2] <= z1 else np.empty((0, 2))
        else:
            z = pts_w[2]
            in_band = z >= z0
            in_band &= z <= z1
            if np.count_nonzero(in_band) == len(in_band):  # a planar scan between walls
                planar = pts_w[:2].T.copy()
            else:
                planar = pts_w[:2].T[in_band]  # boolean indexing copies, row-major
        shape = self._shape
        return Scan(
            time_s=float(time_s),
            origin_world=origin,
            rotation_world=rot,
            azimuth_deg=self._az,
            elevation_deg=self._el,
            ranges=ranges.reshape(shape),
            hit=hit.reshape(shape),
            hit_body=bodies.reshape(shape) if prm.hit_bodies else None,  # -1: no hit
            points_sensor=pts_s.T,
            points_world=pts_w.T,
            planar_points=planar,
            z_band_m=(float(z0), float(z1)),
        )

    def _scan_compiled(self, frame, start, end, rng, time_s) -> Scan:
        """:meth:`scan` for one batch without self-hit checks, its steps in ``_raycast``:
        the same ranges, mask and points, from one pass over pybullet's result tuples and
        one over the hits."""
        prm = self.params
        n = len(start)
        res = p.rayTestBatch(start, end, **self._cast_kw)
        shape = self._shape  # the C code fills the (layers, beams) arrays in ray order
        dist = np.empty(n)
        hit = np.empty(shape, dtype=bool)
        bodies = np.empty(shape, dtype=np.int64) if prm.hit_bodies else None
        n_hit = _raycast.read(res, dist, hit, bodies, self._span_m, prm.range_min_m)
        del res
        noise = None
        if rng is not None and prm.noise_std_m > 0 and n_hit:
            noise = rng.normal(0.0, prm.noise_std_m, size=n_hit)
        ranges = np.empty(shape)
        pts_s = np.empty((n_hit, 3))
        pts_w = np.empty((n_hit, 3))
        planar = np.empty((n_hit, 2))
        z0, z1 = prm.z_band_m
        m = _raycast.points(dist, hit, self._dirs, frame, noise, prm.range_min_m,
                            prm.range_max_m, z0, z1, ranges, pts_s, pts_w, planar)
        return Scan(
            time_s=float(time_s),
            origin_world=frame[3],
            rotation_world=frame[:3].T,
            azimuth_deg=self._az,
            elevation_deg=self._el,
            ranges=ranges,
            hit=hit,
            hit_body=bodies,  # -1: no hit; None unless hit_bodies
            points_sensor=pts_s,
            points_world=pts_w,
            planar_points=planar if m == n_hit else planar[:m].copy(),
            z_band_m=(float(z0), float(z1)),
        )

    @property
    def rays_per_scan(self) -> int:
        return len(self._dirs)
