"""The planner's own record of its run: the driven path with the shape at each point, and
the Boundary Following episode (hit point, D_block, side, loop closure).

The method sees only the current scan and this record (and the memory table); nothing here
looks at the scene. The path is what the observations reported, one row per decision, so
the way back to a memory position P_mi is known exactly: drive the rows in reverse order,
undoing each change of shape where it was made.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from planner.geometry import wrap_angle

LOOP_CLOSE_M = 0.6
"""The followed boundary has closed on itself when the robot comes within this of a point
of the same episode's path, heading the same way (a Boundary Following step is
c1 min|q - p_j| ~ 0.2-0.5 m beside a wall, so consecutive points are closer than this), m."""

LOOP_HEADING_RAD = math.radians(60.0)
"""... and the motion directions at the two visits differ by less than this: driving back
out of a dead-end corridor along its other wall passes the same points the other way round,
which is no loop."""

LOOP_LEAVE_M = 1.5
"""A return to a point of the episode's path is a loop once the robot has been at least this
far from that point in between (out and back: dithering in a tight corner, which the
follower gets out of, is no loop), m."""


REVISIT_M = 0.1
"""A pose is visited again when the robot comes back within this of an earlier row (a
step is at least ``min_step_m`` and a reactive step 0.2-0.5 m, so it does not stay this
close to where it was without going back), m."""

REVISIT_RAD = math.radians(11.25)
"""... in the same shape and with the body heading within this of that row's: half the
22.5 deg between two of the c3 = 16 sampled headings, rad."""


class DrivenPath:
    """Poses (x, y, heading), shapes and motion directions, one row per decision."""

    def __init__(self) -> None:
        self._xy: list[tuple[float, float]] = []
        self._heading: list[float] = []
        self._config: list[str] = []
        self._motion: list[float] = []  # direction of the last move into this row (nan: none)
        self._travel: list[float] = []  # path length driven up to this row, m

    def __len__(self) -> int:
        return len(self._xy)

    def append(self, xy, heading: float, configuration: str) -> int:
        """Record the pose observed at a decision; returns its row index."""
        x, y = float(xy[0]), float(xy[1])
        if self._xy:
            px, py = self._xy[-1]
            step = math.hypot(x - px, y - py)
            motion = math.atan2(y - py, x - px) if step > 1e-6 else math.nan
            if math.isnan(motion) and self._motion:
                motion = self._motion[-1]
            self._travel.append(self._travel[-1] + step)
        else:
            motion = math.nan
            self._travel.append(0.0)
        self._xy.append((x, y))
        self._heading.append(float(heading))
        self._config.append(str(configuration))
        self._motion.append(motion)
        return len(self._xy) - 1

    def truncate(self, rows: int) -> None:
        """Keep only the first ``rows`` rows (the rest was driven back along)."""
        for column in (self._xy, self._heading, self._config, self._motion, self._travel):
            del column[rows:]

    def xy(self, row: int) -> np.ndarray:
        """Position of a row, (2,) m."""
        return np.array(self._xy[row])

    def positions(self, first_row: int = 0) -> np.ndarray:
        """Positions of the rows from ``first_row`` on, (K, 2) m."""
        return np.array(self._xy[first_row:], dtype=float).reshape(-1, 2)

    def heading(self, row: int) -> float:
        """Body heading recorded at a row, rad."""
        return self._heading[row]

    def configuration(self, row: int) -> str:
        """Shape recorded at a row (the shape the robot drove in to get there)."""
        return self._config[row]

    def reverse_of(self, row: int) -> tuple[np.ndarray, float, str]:
        """Where the drive from ``row`` to the next row, made backwards, ends: ``row``'s
        position in the body heading and shape of that drive (the next row's), as
        (xy, heading, configuration)."""
        return self.xy(row), self._heading[row + 1], self._config[row + 1]

    def travel(self, row: int) -> float:
        """Path length driven up to a row, m."""
        return self._travel[row]

    def closes_loop(self, first_row: int, radius_m: float = LOOP_CLOSE_M,
                    heading_rad: float = LOOP_HEADING_RAD,
                    leave_m: float = LOOP_LEAVE_M) -> bool:
        """Whether the newest row comes back to a row of the path since ``first_row``
        (within ``radius_m``, driving the same way within ``heading_rad``) after having been
        ``leave_m`` or more away from it: the followed boundary closed on itself (Bug1's
        return to the hit point, for any point of the boundary)."""
        last = len(self._xy) - 1
        if last <= first_row or math.isnan(self._motion[last]):
            return False
        xy = np.array(self._xy[first_row:last + 1])
        here = xy[-1]
        near = np.flatnonzero(np.hypot(xy[:-1, 0] - here[0], xy[:-1, 1] - here[1]) < radius_m)
        for k in near:
            m = self._motion[first_row + k]
            if math.isnan(m) or abs(wrap_angle(m - self._motion[last])) >= heading_rad:
                continue
            spread = np.hypot(xy[k:, 0] - xy[k, 0], xy[k:, 1] - xy[k, 1]).max()
            if spread >= leave_m:
                return True
        return False

    def revisits(self, first_row: int, radius_m: float = REVISIT_M,
                 heading_rad: float = REVISIT_RAD) -> int:
        """How many rows since ``first_row``, before the newest, hold the newest row's pose:
        within ``radius_m``, in the same shape, the body heading within ``heading_rad``."""
        last = len(self._xy) - 1
        first_row = max(0, first_row)
        if last <= first_row:
            return 0
        xy = np.array(self._xy[first_row:last])
        x, y = self._xy[last]
        near = np.hypot(xy[:, 0] - x, xy[:, 1] - y) < radius_m
        head, config = self._heading[last], self._config[last]
        return sum(1 for k in np.flatnonzero(near)
                   if self._config[first_row + k] == config and
                   abs(wrap_angle(self._heading[first_row + k] - head)) < heading_rad)

    def drove_near(self, points, configurations, radius_m: float = LOOP_CLOSE_M) -> bool:
        """Whether one of ``points`` (M, 2) lies within ``radius_m`` of the path driven in
        one of ``configurations`` (a name or several): the rows in those shapes and the
        straight moves into them (a decision changes shape where the robot stands, then
        moves): the robot was there in such a shape before."""
        shapes = {configurations} if isinstance(configurations, str) else set(configurations)
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        rows = [k for k, c in enumerate(self._config) if c in shapes]
        if not len(pts) or not rows:
            return False
        b = np.array([self._xy[k] for k in rows])
        a = np.array([self._xy[max(k - 1, 0)] for k in rows])
        ab = b - a
        rel = pts[:, None, :] - a[None, :, :]
        t = np.clip(np.einsum("mkd,kd->mk", rel, ab) / np.maximum(
            np.einsum("kd,kd->k", ab, ab), 1e-12), 0.0, 1.0)
        gap = rel - t[..., None] * ab[None, :, :]
        return bool((np.einsum("mkd,mkd->mk", gap, gap) < radius_m ** 2).any())

    def dithers(self, first_row: int, rows: int, leave_m: float = LOOP_LEAVE_M) -> bool:
        """Whether the last ``rows`` rows (all since ``first_row``) stay within ``leave_m``
        of the first of them: the robot moved back and forth without getting anywhere (a
        follower shuttling at a wall closes no loop, as it never gets ``leave_m`` away)."""
        last = len(self._xy) - 1
        if rows < 1 or last - first_row < rows:
            return False
        xy = np.array(self._xy[last - rows:last + 1])
        return bool(np.hypot(xy[:, 0] - xy[0, 0], xy[:, 1] - xy[0, 1]).max() < leave_m)


@dataclass
class FollowEpisode:
    """One Boundary Following episode: from a deadlock (DL) until the robot leaves.

    Attributes:
        hit_xy: the deadlock position q_{i-1}, m.
        d_block: D_block, the target distance at the hit point, m.
        leave_below_m: the robot leaves once D_rG is below this (D_block, or a smaller
            D_block of an earlier episode towards the same target, minus the margin), m.
        side: "left" or "right", the side the boundary is kept on.
        first_row: the path row where the current side's following began.
        direction: the direction of following, rad (the last move's, unless it went
            backwards: see ``BoundaryFollowingState._followed``); the followed side is
            reckoned from it.
        sides_done: the sides that closed on themselves.
        route_m: the length of the route through the scan at the hit point, m (inf
            without one).
    """

    hit_xy: tuple[float, float]
    d_block: float
    leave_below_m: float
    side: str
    first_row: int
    direction: float
    sides_done: list[str] = field(default_factory=list)
    route_m: float = math.inf

    def other_side(self) -> str | None:
        """The side not yet tried, or None when both are done."""
        rest = [s for s in ("right", "left") if s not in self.sides_done and s != self.side]
        return rest[0] if rest else None
