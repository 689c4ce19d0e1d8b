"""Boundary Following (paper III.C) as a state of the shape-shifting planner.

The paper fixes the deadlock test, D_block, the turn limit +-phi, the tracking distance d_fo
and the tracking choice, and the end (D_rG < D_block). Where it is silent this follows what
the bug algorithms prove (Lumelsky & Stepanov's Bug1/Bug2, Kamon et al.'s TangentBug): one
boundary, tracked where it is beside the robot, with a fixed side; the side towards the
cheaper wall end the scan shows; leave only where progress is guaranteed (below the best
D_block by a margin, a step towards the target free in the scan), or, as TangentBug does,
for a point the scan shows there (``_visible_leave``); a return to the episode's
own path closes the loop: then a route through what the scan shows
(:mod:`planner.state_scan_route`), else the other side, then the memory, then
"unreachable".

A mixin of :class:`planner.shape_shifting.ShapeShiftingPlanner`; every method takes the
decision's :class:`planner.step.Step`.
"""

from __future__ import annotations

import math

import numpy as np

from planner.boundary_following import (
    choose_side,
    followed_side_points,
    select_contour,
    tracking_distance,
    wall_end_side,
)
from planner.geometry import (
    body_heading,
    footprint_clearance,
    rectangle_signed_distance,
    wrap_angle,
)
from planner.observation import Decision, PlannerState, Reason
from planner.oracle import _Move
from planner.reaching_goal import append_candidates, motion_admissible
from planner.record import FollowEpisode
from planner.step import Step

RG = PlannerState.REACHING_GOAL
BF = PlannerState.BOUNDARY_FOLLOWING

TRACK_REACH_M = 0.2
"""The followed contour is looked for this far beyond where a candidate's footprint at the
tracking distance can reach (step lambda + bounding radius + D_fo + xi): a point farther
cannot be within D_fo +- xi of any candidate, and would only pull the robot off the wall it
follows towards another obstacle, m."""


BAN_LIFTED = "memory_ban_lifted"
"""Transition reason: both sides closed while rule 2 banned the reconfiguration at the
newest P_mi, so the ban is lifted and the robot tries that way again."""


CONTOUR_OFFSETS_RAD = (0.0, math.radians(20.0), -math.radians(20.0))
"""The contour candidates: the wall's tangent direction, corrected towards the tracking
distance, and this much either side of it (the scan's normal is noisy), rad."""

CONTOUR_CORRECTION_RAD = math.radians(45.0)
"""The largest correction of the tangent direction towards or away from the wall, rad."""


OPENING_MIN_TURN_RAD = math.radians(20.0)
"""A passage candidate turning at least this towards the followed side is an opening in the
followed wall (a doorway): the follower turns into it, as a wall follower keeping its hand
on the wall does, m."""


FOLLOW_TURN_RAD = math.pi / 2
"""A move more than this off the direction of following is a manoeuvre backwards, rad."""

VISIBLE_LEAVE_M = 4.0
"""The longest straight drive off the followed boundary to a point the scan shows closer to
the target than the leave threshold (TangentBug's leave towards the visible region), m:
the gap probes' range; it is also capped to where the decision's points reach."""

VISIBLE_LEAVE_STEP_M = 0.25
"""Spacing of the lengths of those drives, m."""

VISIBLE_LEAVE_HEADINGS = 32
"""Directions of those drives round the robot (11.25 deg apart), besides the target's."""

VISIBLE_LEAVE_CHECKED = 64
"""Of the drives ending below the threshold with a free corridor on towards the target, the
cheapest this many (driven metres plus the end's distance to the target) are checked
against the scan."""

LEAVE_LEG_SAMPLE_M = 0.05
"""Spacing of the points where a visible leave's drive longer than ``max_step_m`` may stop
on the way, m."""

VISIBLE_LEAVE = "visible_leave"
"""Transition reason: the robot left the boundary for a point the scan shows closer to the
target than the leave threshold."""


class BoundaryFollowingState:
    """The Boundary Following episode (see the module docstring)."""

    def _add_contour_candidates(self, s: Step) -> None:
        """Candidates along the followed wall: the tangent at the nearest point of the
        followed side's contour, turned towards the wall by the error d - D_fo (at most
        45 deg), at the step lambda. The c3 sampled headings are 22.5 deg apart with +-11 deg
        disturbance, too coarse to run along a wall: without these the robot zigzagged off
        it into the room."""
        p = self.params
        if self.follow_side is None or self.episode is None:
            return
        fp_x = self.catalogue[s.config]
        radius = s.cand.step_m + fp_x.bounding_radius_m + p.tracking_distance_m + \
            p.tracking_tolerance_m + TRACK_REACH_M
        track = followed_side_points(s.points.points, s.q, self.episode.direction,
                                     self.follow_side, fp_x.half_extent_m[1], radius)
        if len(track) == 0:
            return
        d_here = footprint_clearance(track, s.q, np.array([s.heading]), fp_x)[0]
        near = track[np.argmin(np.hypot(track[:, 0] - s.q[0], track[:, 1] - s.q[1]))]
        away = math.atan2(s.q[1] - near[1], s.q[0] - near[0])
        toward = 1.0 if self.follow_side == "left" else -1.0  # the wall's side, ccw = +
        tangent = away + toward * math.pi / 2
        lam = max(s.cand.step_m, p.min_step_m)
        err = float(np.clip((d_here - p.tracking_distance_m) / lam, -1.0, 1.0))
        theta = tangent + toward * err * CONTOUR_CORRECTION_RAD + np.array(CONTOUR_OFFSETS_RAD)
        ends = s.q[None, :] + s.cand.step_m * np.stack([np.cos(theta), np.sin(theta)], axis=1)
        s.cand = append_candidates(s.cand, ends, s.heading)

    def _start_following(self, s: Step, reason: Reason) -> None:
        """DL: record D_block at q_{i-1}, choose the side, switch to Boundary Following."""
        p = self.params
        d_block = math.dist(s.q, s.target)  # D_block at the deadlock position q_{i-1}
        leave = min(d_block, self._best_block) - p.exit_margin_m
        self._best_block = min(self._best_block, d_block)
        side = p.follow_side
        self._side_route_m = math.inf
        if side == "auto":
            link = self.catalogue[self.home].width_m + 2 * p.safe_distance_m
            side = self._route_side(s) or wall_end_side(s.raw, s.q, s.target, link)
            if side is None:
                bearing = math.atan2(s.target[1] - s.q[1], s.target[0] - s.q[0])
                side = choose_side(wrap_angle(s.cand.headings - bearing), s.ok)
        direction = self._last_motion if self._last_motion is not None else s.heading
        self.episode = FollowEpisode((float(s.q[0]), float(s.q[1])), d_block, leave, side,
                                     s.row, direction, route_m=self._side_route_m)
        self.d_block, self.follow_side = d_block, side
        self._switch(BF, reason, s.q, s.config)

    def _followed(self, motion: float) -> None:
        """After a move in direction ``motion`` (rad): the direction of following is updated
        unless the move went backwards (more than 90 deg off it): a robot that backs off
        to manoeuvre keeps the wall on the same side and goes on the same way."""
        ep = self.episode
        if ep is not None and abs(wrap_angle(motion - ep.direction)) <= FOLLOW_TURN_RAD:
            ep.direction = float(motion)

    def _may_leave(self, s: Step) -> bool:
        """D_rG < D_block (the paper), below the best D_block of the run towards this target
        by ``exit_margin_m`` (each leave is progress, so following cannot cycle), and a step
        of ``leave_lookahead_m`` straight towards the target admissible in the scan."""
        ep = self.episode
        d = math.dist(s.q, s.target)
        if d >= ep.leave_below_m:
            return False
        return self._free_towards(s)

    def _free_towards(self, s: Step) -> bool:
        """A straight step of ``leave_lookahead_m`` (at most to the target) towards the
        target is admissible in the scan."""
        return self._free_onwards(s, s.q, s.heading)

    def _visible_leave(self, s: Step) -> Decision | None:
        """TangentBug's leave (Kamon, Rivlin & Rimon 1998): the followed boundary is left
        as soon as the scan shows a point below the leave threshold (the best D_block less
        ``exit_margin_m``) that a straight drive, checked as every move is, reaches and
        from which a step towards the target is free (:meth:`_free_onwards`); the robot
        drives there, the cheapest such point by driven metres plus its distance to
        the target. The paper leaves only once the robot itself is below D_block: it went on
        round a room whose doorway it could see. Each such point must also lie below the
        last one by the margin, so these leaves cannot cycle; the paper's leave keeps its
        own threshold (made the best D_block, the points' distances turned later sides
        "closed" before they got there: false "unreachable" verdicts)."""
        ep = self.episode
        p = self.params
        fp = self.catalogue[s.config]
        # the decision keeps the points within _reach_m: a drive's footprint needs those
        # within its length plus the bounding radius and d_s
        reach = min(VISIBLE_LEAVE_M, self._reach_m - fp.bounding_radius_m - p.safe_distance_m)
        if ep is None or not p.visible_leave or reach < VISIBLE_LEAVE_STEP_M:
            return None
        bearing = math.atan2(s.target[1] - s.q[1], s.target[0] - s.q[0])
        theta = np.append(np.arange(VISIBLE_LEAVE_HEADINGS) * (2 * math.pi /
                                                              VISIBLE_LEAVE_HEADINGS), bearing)
        lengths = np.arange(VISIBLE_LEAVE_STEP_M, reach + 1e-9, VISIBLE_LEAVE_STEP_M)
        th = np.tile(theta, len(lengths))
        run = np.repeat(lengths, len(theta))
        ends = s.q[None, :] + run[:, None] * np.stack([np.cos(th), np.sin(th)], axis=1)
        to_goal = np.hypot(ends[:, 0] - s.target[0], ends[:, 1] - s.target[1])
        below = np.flatnonzero(to_goal < min(ep.leave_below_m,
                                             self._best_leave - p.exit_margin_m))
        if not len(below) or not len(s.points):
            return None
        # the way on from each point: the corridor of the step towards the target keeps
        # d_s (the whole check, turn included, is made for the point chosen)
        look = np.minimum(to_goal[below], p.leave_lookahead_m)
        on = np.arctan2(s.target[1] - ends[below, 1], s.target[0] - ends[below, 0])
        tips = ends[below] + look[:, None] * np.stack([np.cos(on), np.sin(on)], axis=1)
        corridor = rectangle_signed_distance(s.points.points, tips, on, fp,
                                             extend_back_m=look).min(axis=1)
        below = below[corridor > p.safe_distance_m]
        if not len(below):
            return None
        below = below[np.argsort(run[below] + to_goal[below], kind="stable")]
        below = below[:VISIBLE_LEAVE_CHECKED]
        body, turns, _ = body_heading(th[below], s.heading)
        d, ok = motion_admissible(s.points, s.q, s.heading, ends[below], body, turns, fp, p)
        k = next((int(k) for k in np.flatnonzero(ok)
                  if self._free_onwards(s, ends[below[k]], float(body[k]))), None)
        if k is None:
            return None
        self._best_leave = float(to_goal[below[k]])
        self.episode = None
        self._last_motion = None
        self._restart_progress(s)
        self.mode = RG  # the robot is not below D_block itself: this reason, not D_rG<D_block
        self.detector.clear()
        self._record(self._reported(s.config), VISIBLE_LEAVE, s.q)
        s.reasons.append(VISIBLE_LEAVE)
        head = float(body[k])
        (end, d_end), *rest = self._leave_stops(s, ends[below[k]], head, float(d[k]), fp)
        if rest:  # driven as a route of steps of at most max_step_m, each one checked
            # against the scan of its own decision (low rubble shows only near by)
            self._route = [_Move((float(xy[0]), float(xy[1])), head, s.config)
                           for xy, _ in rest]
            self._route_to_end, self._route_replans = True, False
        return self._emit(s, end, head, d_end, s.config)

    def _leave_stops(self, s: Step, end: np.ndarray, head: float, d_end: float,
                     fp) -> list[tuple[np.ndarray, float]]:
        """The stops (xy, D_k) of a visible leave's straight drive to ``end`` (D_k
        ``d_end``): at most ``max_step_m`` apart, each the farthest point within that which
        keeps d_s in the scan; the one drive when it cannot be split so."""
        p = self.params
        length = math.dist(s.q, end)
        if length <= p.max_step_m + 1e-9:
            return [(end, d_end)]
        along = np.arange(LEAVE_LEG_SAMPLE_M, length, LEAVE_LEG_SAMPLE_M)
        pts = s.q[None, :] + (end - s.q)[None, :] * (along / length)[:, None]
        d = footprint_clearance(s.points, pts, np.full(len(pts), head), fp)
        stops, at = [], 0.0
        while length - at > p.max_step_m + 1e-9:
            k = np.flatnonzero((d > p.safe_distance_m) & (along > at + 1e-9) &
                               (along <= at + p.max_step_m + 1e-9))
            if not len(k):
                return [(end, d_end)]
            at = float(along[k[-1]])
            stops.append((pts[k[-1]], float(d[k[-1]])))
        return stops + [(end, d_end)]

    def _free_onwards(self, s: Step, xy: np.ndarray, heading: float) -> bool:
        """From ``xy`` (body heading ``heading``), a straight step of ``leave_lookahead_m``
        (at most to the target) towards the target is admissible in this scan: what the
        leave asks of the robot's own position (``_free_towards``), and of a visible
        leave point, so the robot is not sent into a pocket against the wall nearest the
        target."""
        p = self.params
        d = math.dist(xy, s.target)
        look = min(d, p.leave_lookahead_m)
        if look <= 0:
            return True
        theta = math.atan2(s.target[1] - xy[1], s.target[0] - xy[0])
        end = np.asarray(xy, dtype=float) + look * np.array([math.cos(theta), math.sin(theta)])
        head, turn, _ = body_heading(theta, heading)
        _, ok = motion_admissible(s.points, np.asarray(xy, dtype=float), heading, end[None, :],
                                  np.array([head]), np.array([turn]), self.catalogue[s.config],
                                  p)
        return bool(ok[0])

    def _following_choice(self, s: Step, limit_rad: float | None = None) -> int | None:
        """EV first (a narrow-space candidate closer to the target), else the tracking rule
        against the followed side's contour (:func:`select_contour`), turns within
        ``limit_rad`` (default phi)."""
        ev = self._ev_choice(s)
        if ev is not None:
            return ev
        p = self.params
        cand = s.cand
        motion = self.episode.direction
        change = np.atleast_1d(wrap_angle(cand.headings - motion))  # delta alpha_i
        toward = change if self.follow_side == "left" else -change
        opening = s.ok & s.passage & (toward >= OPENING_MIN_TURN_RAD) & \
            (toward <= p.deadlock_angle_rad)
        if opening.any():  # an opening on the followed side: turn into it
            return int(np.flatnonzero(opening)[np.argmin(toward[opening])])
        fp_x = self.catalogue[s.config]
        radius = cand.step_m + fp_x.bounding_radius_m + p.tracking_distance_m + \
            p.tracking_tolerance_m + TRACK_REACH_M
        track = s.points.points
        if p.follow_one_boundary:
            track = followed_side_points(track, s.q, motion, self.follow_side,
                                         fp_x.half_extent_m[1], radius)
        d_ro = np.full(len(s.ok), np.inf)
        if len(track):
            for name in set(s.configs[s.ok]):
                sel = s.ok & (s.configs == name)
                d_ro[sel] = footprint_clearance(track, cand.positions[sel],
                                                cand.body_headings[sel], self.catalogue[name],
                                                p.clearance_metric)
            here = footprint_clearance(track, s.q, np.array([s.heading]), fp_x,
                                       p.clearance_metric)[0]
        else:
            here = math.inf
        d_fo = tracking_distance(here, p)
        return select_contour(d_ro, cand.turns, change, s.ok, d_fo, p,
                              self.follow_side, limit_rad)

    def _side_done(self, s: Step, why: str) -> Decision | None:
        """The followed side closed on itself (``why``): a route through the current scan
        (:mod:`planner.state_scan_route`) when it holds one, else follow the other side
        from here; when both are done, return to the memory (rule 1), else lift rule 2's
        ban once, else the target is unreachable. Returns a decision when one is made here (a memory
        return or "unreachable"), else None (choose again)."""
        ep = self.episode
        ep.sides_done.append(ep.side)
        other = ep.other_side()
        s.reasons.append(why)
        route = self._start_route(s)  # a route through what the scan shows (TangentBug)
        if route is not None:
            return route
        if other is not None:
            ep.side, ep.first_row = other, s.row
            self.follow_side = other
            self.detector.clear()
            ep.direction = wrap_angle(ep.direction + math.pi)  # back the way it came
            return None
        entry = self._rule1(s)
        if entry is not None:
            return self._start_return(s, entry)
        if self.use_memory and self.memory_table.lift_ban():
            self.episode = None
            self.mode = RG
            self.detector.clear()
            self._record(self._reported(s.config), BAN_LIFTED, s.q)
            return None
        x, y = ep.hit_xy
        return self._unreachable(
            s, f"both sides of the boundary met at ({x:.2f}, {y:.2f}) closed on themselves "
               f"without a way closer to the goal than {ep.d_block:.2f} m, "
               f"{self._route_note()}")
