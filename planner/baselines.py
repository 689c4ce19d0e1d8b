"""Classic local planners to compare with, on the same Observation/Decision interface.

Both keep one shape (the travelling one unless told otherwise), use the footprint's clearance
to the scan points, and never decide a position closer than d_s.
"""

from __future__ import annotations

import math

import numpy as np

from planner.base import Planner
from planner.checks import is_int, is_number
from planner.geometry import body_heading, rectangle_signed_distance, wrap_angle
from planner.observation import Decision, Observation, PlannerState, Reason
from planner.reaching_goal import motion_admissible
from planner.record import LOOP_LEAVE_M, DrivenPath

BF = PlannerState.BOUNDARY_FOLLOWING
RG = PlannerState.REACHING_GOAL

HIT_LEAVE_M = 1.5
"""Bug2: the robot has left the hit point once it was this far from it, m."""

HIT_RETURN_M = 1.0
"""Bug2: meeting the m-line again within this of the hit point after leaving it, the
followed boundary has closed on itself without a leave point: the goal is unreachable
(Lumelsky & Stepanov). Not zero: the robot keeps turning room from the boundary, so its
loop passes beside the hit point, not through it, m."""

LEAVE_WINDOW_M = 1.0
"""Bug2: after meeting the m-line closer to the goal than the hit point, the robot leaves
as soon as a step towards the goal is admissible (the turn there may not be), within this
distance of the meeting point along the boundary, m."""

FOLLOW_BAND_M = 0.4
"""Bug2 follows the boundary within this beyond the turning room (the heading from the right
that keeps an obstacle that near wins); a loop during which no obstacle was that near was
no boundary loop and does not make the goal unreachable, m."""

ROOM_DETOUR_RAD = math.radians(60.0)
"""Bug2 takes a heading that keeps turning room instead of the hugging one when it is at most
this much further left (along a wall); farther left the hugging heading turns into a passage
and is kept, rad."""

TOWARDS_OFFSETS = np.radians([0.0, 15.0, -15.0, 30.0, -30.0, 45.0, -45.0])
"""Bug2's motion "towards the goal" (along the m-line, and leaving the boundary): the
bearing first, then these offsets, rad: a robot with a footprint beside a wall may be
unable to turn all the way to the bearing where it meets the m-line."""

APF_PROGRESS_M = 0.1
"""APF: an improvement of the best goal distance smaller than this is no progress, m."""



def _positive(name: str, value, upper: float = math.inf) -> None:
    """Raise unless ``value`` is a finite number in (0, ``upper``]."""
    if not is_number(value) or not 0 < value <= upper:
        bound = "" if upper == math.inf else f" and <= {upper:g}"
        raise ValueError(f"{name} must be a finite number > 0{bound}, got {value!r}")

class _SingleShape(Planner):
    def __init__(self, catalogue, params=None, seed: int = 0, configuration: str | None = None,
                 step_m: float = 0.3, heading_resolution_deg: float = 10.0) -> None:
        super().__init__(catalogue, params, seed)
        self.home = configuration or self.catalogue.travelling
        if self.home not in self.catalogue:
            raise ValueError(f"unknown configuration {self.home!r}; catalogue has "
                             f"{', '.join(self.catalogue)}")
        _positive("step_m", step_m)
        _positive("heading_resolution_deg", heading_resolution_deg, 360.0)
        self.step_m = float(step_m)
        self.offsets = np.radians(np.arange(0.0, 360.0, heading_resolution_deg))

    def _evaluate(self, obs: Observation, headings: np.ndarray, step: float):
        q = obs.position
        h = obs.pose[2]
        pos = q[None, :] + step * np.stack([np.cos(headings), np.sin(headings)], axis=1)
        body, turns, _ = body_heading(headings, h)
        d, ok = motion_admissible(obs.obstacle_points, q, h, pos, body, turns,
                                  self.catalogue[self.home], self.params)
        return pos, body, d, ok

    def _decision(self, obs, pos, body, d, reason=None) -> Decision:
        dec = Decision(target_xy=(float(pos[0]), float(pos[1])), configuration=self.home,
                       state=self.state, heading_rad=float(body), reason=reason,
                       clearance_m=float(d), target_goal=tuple(self.goal),
                       index=self.decision_count)
        self.decision_count += 1
        return dec

    def _stay(self, obs, reason, unreachable: str | None = None) -> Decision:
        dec = Decision(target_xy=(obs.pose[0], obs.pose[1]), configuration=obs.configuration,
                       state=self.state, heading_rad=obs.pose[2], reason=reason,
                       target_goal=tuple(self.goal), index=self.decision_count,
                       unreachable=unreachable)
        self.decision_count += 1
        return dec


class Bug2Planner(_SingleShape):
    """Bug2: drive along the line start-goal (the m-line); on meeting an obstacle follow its
    boundary (kept on the right) until the m-line is met again closer to the goal than the hit
    point. Fixed step ``step_m`` (clipped to the goal distance); headings sampled every
    ``heading_resolution_deg``. The goal is unreachable when the followed boundary brings the
    robot back to the hit point, or, since a follower with a footprint can lose the boundary
    it hit, when it comes round a loop of its own followed path a second time or goes back
    and forth on the spot for ``stall_decisions`` (planner/README.md)."""

    name = "bug2"
    follow_m = 0.3
    """Extra probe length that keeps the followed boundary within reach, m."""

    def reset(self, start_pose, goal_xy, configuration=None) -> None:
        super().reset(start_pose, goal_xy, configuration)
        self.start = np.asarray(start_pose[:2], dtype=float)
        self.hit_distance: float | None = None
        self.hit_point: np.ndarray | None = None
        self._left_hit = False
        self._followed = True
        self._leave_at: np.ndarray | None = None
        self.left_line = False
        self._prev_side: float | None = None
        self._loop = DrivenPath()  # the boundary followed since the hit point
        self._looped_once = False

    def _turn_room(self) -> float:
        """Footprint clearance at which the robot can turn in place whichever way, m: the
        followed boundary is kept this far where possible, so that the robot can leave it
        towards the goal where it meets the m-line."""
        fp = self.catalogue[self.home]
        inner = min(fp.half_extent_m[0] - abs(fp.offset_m[0]),
                    fp.half_extent_m[1] - abs(fp.offset_m[1]))
        return fp.bounding_radius_m - inner + self.params.turn_clearance_m + \
            self.params.sweep_tolerance_m

    def _side(self, q) -> float:
        a, b = self.start, self.goal
        return float((b[0] - a[0]) * (q[1] - a[1]) - (b[1] - a[1]) * (q[0] - a[0]))

    def _on_m_line(self, q) -> bool:
        """On the m-line, or crossed it since the previous decision."""
        n = float(np.hypot(*(self.goal - self.start)))
        side = self._side(q)
        crossed = self._prev_side is not None and side * self._prev_side < 0
        return crossed or abs(side) / max(n, 1e-9) < 0.05

    def decide(self, obs: Observation) -> Decision:
        q = obs.position
        dist = math.dist(q, self.goal)
        if dist <= self.params.goal_tolerance_m:
            return self._stay(obs, Reason.GOAL_REACHED.value)
        step = min(self.step_m, dist)
        bearing = math.atan2(self.goal[1] - q[1], self.goal[0] - q[0])
        if self.state == BF:
            gone = math.dist(q, self.hit_point)
            self._left_hit = self._left_hit or gone > HIT_LEAVE_M
            on_line = self._on_m_line(q)
            if self._left_hit and on_line and gone < HIT_RETURN_M and self._followed:
                self._record(BF, Reason.UNREACHABLE.value, q)
                return self._stay(obs, Reason.UNREACHABLE.value,
                                  "bug2: the followed boundary closed on itself (back at the "
                                  "hit point without a leave point)")
            self._prev_side = self._side(q)
            self.left_line = self.left_line or not on_line
            if self.left_line and on_line and dist < self.hit_distance - 1e-6:
                self._leave_at = q.copy()
            if self._leave_at is not None and math.dist(q, self._leave_at) > LEAVE_WINDOW_M:
                self._leave_at = None
            if self._leave_at is not None:
                pos, body, d, ok = self._evaluate(obs, bearing + TOWARDS_OFFSETS, step)
                if ok.any():
                    i = int(np.argmax(ok))
                    self._record(RG, Reason.ESCAPED.value, q)
                    self._last = float(bearing + TOWARDS_OFFSETS[i])
                    return self._decision(obs, pos[i], body[i], d[i], Reason.ESCAPED.value)
            self._loop.append(q, obs.pose[2], self.home)
            stall = self.params.stall_decisions
            looped = self._loop.closes_loop(0)
            if looped and not self._looped_once:  # once may be a spiral: watch for another
                self._looped_once, looped = True, False
                self._loop = DrivenPath()
                self._loop.append(q, obs.pose[2], self.home)
            why = ("the followed boundary closed on itself (twice round a loop of its own "
                   "path)" if looped else
                   f"the follower went back and forth within {LOOP_LEAVE_M:g} m for {stall} "
                   "decisions" if self._loop.dithers(0, stall) else None)
            if why is not None:
                # back on its own followed path the same way round, or going back and forth
                # on the spot, with no leave point: the follower would do so for ever
                self._record(BF, Reason.UNREACHABLE.value, q)
                return self._stay(obs, Reason.UNREACHABLE.value,
                                  f"bug2: {why} without a leave point")
            # keep the boundary on the right: sweep from "right of the last motion" leftwards
            # and take the first heading whose longer probe step is free (hugs the boundary)
            motion = obs.pose[2] if self._last is None else self._last
            heads = motion - math.pi / 2 + self.offsets
            pos, body, d, ok = self._evaluate(obs, heads, step)
            _, _, _, probe_ok = self._evaluate(obs, heads, step + self.follow_m)
            ok = ok & probe_ok
            room = self._turn_room()
            if not ok.any():
                return self._stay(obs, "no_admissible_candidate")
            i = int(np.argmax(ok))  # the hugging choice
            for keep in (ok & (d >= room) & (d <= room + FOLLOW_BAND_M), ok & (d >= room)):
                # a heading a little left of it that keeps turning room wins; one far left of
                # it does not (the hugging one turns into a passage)
                if keep.any() and self.offsets[int(np.argmax(keep))] - self.offsets[i] <= \
                        ROOM_DETOUR_RAD + 1e-9:
                    i = int(np.argmax(keep))
                    break
            if d[i] > room + FOLLOW_BAND_M:
                self._followed = False  # no boundary within reach: not a boundary loop
            self._last = float(heads[i])
            return self._decision(obs, pos[i], body[i], d[i])
        pos, body, d, ok = self._evaluate(obs, bearing + TOWARDS_OFFSETS, step)
        if ok.any():
            i = int(np.argmax(ok))
            self._last = float(bearing + TOWARDS_OFFSETS[i])
            return self._decision(obs, pos[i], body[i], d[i])
        self.hit_distance = dist
        self.hit_point = q.copy()
        self._left_hit = False
        self._followed = True
        self._leave_at = None
        self.left_line = False
        self._prev_side = self._side(q)
        self._loop = DrivenPath()
        self._looped_once = False
        self._record(BF, Reason.DEADLOCK.value, q)
        self._last = bearing + math.pi / 2  # the sweep then starts at the blocked bearing
        return self.decide(obs)

    _last: float | None = None


class APFPlanner(_SingleShape):
    """Artificial potential field: an attractive pull to the goal plus a repulsion from every
    scan point within ``influence_m`` of the footprint, measured with the footprint's
    clearance d: F = unit(G - q) + k_rep * sum (1/d - 1/d0) / d^2 * unit(q - p). The robot
    steps ``step_m`` along F (or the nearest admissible heading to it); it can stop in a
    local minimum, as the method does."""

    name = "apf"
    _best = math.inf
    _best_at = 0

    def __init__(self, catalogue, params=None, seed: int = 0, configuration: str | None = None,
                 step_m: float = 0.3, heading_resolution_deg: float = 10.0,
                 influence_m: float = 1.0, repulsion: float = 0.05,
                 progress_window: int = 40) -> None:
        super().__init__(catalogue, params, seed, configuration, step_m, heading_resolution_deg)
        _positive("influence_m", influence_m)
        if not is_int(progress_window) \
                or progress_window < 1:
            raise ValueError(f"progress_window must be an integer >= 1, got {progress_window!r}")
        self.progress_window = int(progress_window)
        if not is_number(repulsion) or repulsion < 0:
            raise ValueError(f"repulsion must be a finite number >= 0, got {repulsion!r}")
        self.influence_m = float(influence_m)
        self.repulsion = float(repulsion)

    def decide(self, obs: Observation) -> Decision:
        q = obs.position
        dist = math.dist(q, self.goal)
        if dist <= self.params.goal_tolerance_m:
            return self._stay(obs, Reason.GOAL_REACHED.value)
        if self.decision_count == 0 or dist < self._best - APF_PROGRESS_M:
            self._best, self._best_at = dist, self.decision_count
        elif self.decision_count - self._best_at >= self.progress_window:
            return self._stay(obs, Reason.UNREACHABLE.value,
                              f"apf: local minimum (no progress to the goal in "
                              f"{self.progress_window} decisions)")
        force = (self.goal - q) / max(dist, 1e-9)
        pts = obs.obstacle_points
        if len(pts):
            fp = self.catalogue[self.home]
            d = rectangle_signed_distance(pts, q[None, :], np.array([obs.pose[2]]), fp)[0]
            near = d < self.influence_m
            if near.any():
                dn = np.maximum(d[near], 1e-3)
                away = q[None, :] - pts[near]
                away /= np.maximum(np.hypot(*away.T), 1e-9)[:, None]
                mag = self.repulsion * (1.0 / dn - 1.0 / self.influence_m) / dn ** 2
                force = force + (mag[:, None] * away).sum(axis=0)
        direction = math.atan2(force[1], force[0])
        heads = direction + wrap_angle(self.offsets)
        order = np.argsort(np.abs(wrap_angle(self.offsets)), kind="stable")
        heads = heads[order]
        pos, body, d, ok = self._evaluate(obs, heads, min(self.step_m, dist))
        if not ok.any():
            return self._stay(obs, "no_admissible_candidate")
        i = int(np.argmax(ok))
        return self._decision(obs, pos[i], body[i], d[i])
