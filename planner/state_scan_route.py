"""The route through the current scan (:mod:`planner.scan_route`) where a followed boundary
closes on itself.

When the side it follows has closed on itself (the robot is back on its own path, going the
same way), the boundary did not lead closer to the target; instead of following the other
side blind, the robot plans its own motion through what its scan shows, as TangentBug does
in the visible region, and drives that route move by move, each move checked against the
scan of the decision that makes it. It leaves the route where Boundary Following may be left
(closer to the target than the best D_block of the run by ``exit_margin_m``, with a free
step towards it) or at the end of the route; a move the new scan forbids makes it record the
points that blocked it and plan again from there. When the scan holds no route, the paper's
order goes on (the other side, the memory, "unreachable"); after :data:`ROUTE_PLANS` plans
in a run, so does a blocked route.

A mixin of :class:`planner.shape_shifting.ShapeShiftingPlanner`; every method takes the
decision's :class:`planner.step.Step`.
"""

from __future__ import annotations

import math

import numpy as np

from planner.geometry import body_heading, footprint_clearance, wrap_angle
from planner.observation import Decision, PlannerState
from planner.oracle import plan_moves
from planner.reaching_goal import motion_admissible
from planner.record import LOOP_CLOSE_M
from planner.scan_route import plan_scan_route
from planner.step import Step

RG = PlannerState.REACHING_GOAL
BF = PlannerState.BOUNDARY_FOLLOWING

ROUTE_PLANS = 30
"""Routes planned in one run before the goal is called unreachable: every route
either makes progress below the best D_block (so this bounds the runs of following and
routes) or is planned again because a new scan blocked it."""

SIDE_PLANS = 30
"""Routes planned in one run to choose the side of a boundary (:meth:`ScanRouteState.
_route_side`); later deadlocks choose it as before."""

SIDE_LOOK_M = 3.0
"""The first metres of that route read for the side it passes the boundary on, m."""

SIDE_OFFSET_M = 0.2
"""... and how far at least it must depart from the line to the target there, m (a route
straight on, e.g. through a gap in another shape, names no side)."""

DETOUR_FACTOR = 2.0
"""A side followed this many times the length of the route the scan showed at the hit
point (plus ``DETOUR_SLACK_M``) without leaving is given up for a route from where the robot
is: the boundary is not the way the scan showed (a way through a gap only another shape
fits, which following in the travelling shape never takes, or round the far side)."""

DETOUR_SLACK_M = 2.0
"""... metres added to that bound (a short route's follow may wind round a corner), m."""

DETOUR = "detour"
"""Transition reason: the side was followed past that bound."""

ROUTE_STARTED = "scan_route"
"""Transition reason: a route through the scan replaces the closed boundary."""

ROUTE_LEFT = "scan_route_left"
"""Transition reason: the route brought the robot closer than the best D_block."""

ROUTE_BLOCKED = "scan_route_blocked"
"""Transition reason: a scan blocked the route and no new one was planned."""

ROUTE_END = "scan_route_end"
"""Transition reason: the route's last move was made (a route driven to its end, or the
stops of a visible leave)."""

ROUTE_HITS_KEPT = 4000
"""The newest blocking points kept in the record for the routes (a few scans' worth)."""

HIT_SAME_M = 0.01
"""Blocking points this close to a recorded one are the same point, m."""

ADJUST_M = (0.0, 0.025, -0.025, 0.05, -0.05)
"""Offsets of a route drive's end (along x and y) tried, smallest first, m: half a cell
and a cell of the scan grid."""

ADJUST_RAD = tuple(math.radians(a) for a in (0.0, 1.5, -1.5, 3.0, -3.0))
"""Offsets of a route turn's end heading tried, smallest first, rad."""

_OFFSETS = np.array(sorted(((dx, dy) for dx in ADJUST_M for dy in ADJUST_M),
                           key=lambda o: (math.hypot(*o), o)))

IN_PLACE_M = math.hypot(max(ADJUST_M), max(ADJUST_M))
"""A route move ending this close to the robot (the largest end offset a drive may take, m)
is made in place where the robot is: a turn, or a change of shape, checked at its actual
pose. An executor that stops within a few centimetres of a lattice point (PyBullet's does)
was otherwise asked for a drive of a few centimetres, which it makes as a turn, and then
refused the change of shape planned at that point, again and again."""

PASSAGE_NEAR_M = LOOP_CLOSE_M
"""A route in a new shape passing this close to the passage a memory return came out of
(beyond ``memory_ban_radius_m`` of its P_mi) goes back into it (rule 2), m."""

SAME_POSE_M = 1e-6
"""A move ending where the robot is (within this, m) and in its heading is skipped."""


class ScanRouteState:
    """The route through the scan (see the module docstring)."""

    def _route_shapes(self, config: str) -> list[str]:
        """The shapes a route may use: the current one, the travelling one and the narrow
        one, as far as the robot may take them."""
        want = [config, self.home] + ([self._narrow] if self._narrow else [])
        return [n for n in dict.fromkeys(want) if n in self.allowed or n == config]

    def _plan_route(self, s: Step) -> bool:
        """Plan a route from q_{i-1} to the target through the whole current scan; True
        when there is one (then ``self._route`` holds its moves)."""
        p = self.params
        if self._route_plans >= ROUTE_PLANS:
            self._route = None
            return False
        self._route_plans += 1
        path = self._scan_path(s)
        self._route = None if path is None else plan_moves(path, p.max_step_m)
        return self._route is not None

    def _scan_path(self, s: Step):
        """The route through the current scan (and the recorded blocking points) from
        q_{i-1} to the target, an :class:`planner.oracle.OraclePath`, or None."""
        p = self.params
        # the raw points: the surfaces the scan completion joins between beams (0.3 m
        # apart at most) are narrower than any shape plus 2 d_s, and its occluding-edge
        # extensions, seen from many places, would close openings that are there
        pts = self._not_under(s.obs.obstacle_points, s.q, s.heading, s.config)
        if len(self._route_hits):
            pts = np.vstack([pts, self._route_hits])
        pose = (s.q[0], s.q[1], s.heading)

        def plan(shapes):
            args = (pts, pose, s.config, s.target, self.catalogue, shapes,
                    p.safe_distance_m, p.goal_tolerance_m)
            # without a strict route, one that may pass closer to the squares (never closer
            # to the points than its moves' checks allow): a doorway the cells' squares close
            return plan_scan_route(*args) or plan_scan_route(*args, relaxed=True)

        shapes = self._route_shapes(s.config)
        path = plan(shapes)
        every = [n for n in self.allowed if n not in shapes]
        if path is None and every:
            # without one, the robot's other shapes too: a change of shape whose sweep has
            # no room where the robot stands may have it in steps through a shape between
            path = plan([*shapes, *every])
        if path is not None and self._route_banned(path):
            # rule 2: "the robot does not reconfigure but chooses the other path"
            path = plan(list(dict.fromkeys([s.config, self.home])))
        return path

    def _route_banned(self, path) -> bool:
        """Whether a route changes into another shape than the travelling one where rule 2
        of the memory bans a reconfiguration (the change is made at the point before) and
        drives in that shape back into the passage the return came out of
        (:meth:`planner.memory.MemoryTable.reenters`)."""
        cfg = path.configurations
        return any(cfg[i] != cfg[i - 1] and cfg[i] != self.home and
                   self._reenters(path, i) for i in range(1, len(cfg)))

    def _reenters(self, path, change: int) -> bool:
        """Rule 2 for the route's change of shape into ``path.configurations[change]``,
        made at ``path.points[change - 1]``: banned where it leads back into the passage
        of the newest row returned to (the way in that shape, up to its next change)."""
        if not self.use_memory:
            return False
        cfg = path.configurations
        end = change
        while end < len(cfg) and cfg[end] == cfg[change]:
            end += 1
        pts = np.asarray(path.points, dtype=float)
        return self.memory_table.reenters(pts[change - 1], pts[change - 1:end],
                                          self.params.memory_ban_radius_m, PASSAGE_NEAR_M)

    def _detour(self) -> bool:
        """Whether the side followed since the hit point has driven past ``DETOUR_FACTOR``
        x the route the scan showed there plus ``DETOUR_SLACK_M`` (only the first side:
        the other one is followed after a route was tried)."""
        ep = self.episode
        if ep is None or ep.sides_done or not math.isfinite(ep.route_m):
            return False
        driven = self.path.travel(len(self.path) - 1) - self.path.travel(ep.first_row)
        return driven > DETOUR_FACTOR * ep.route_m + DETOUR_SLACK_M

    def _route_side(self, s: Step) -> str | None:
        """At a deadlock, the side of the boundary to follow ("left" or "right": where the
        wall is) from the route through the current scan: the way round it that the scan
        shows to lead to the target, as TangentBug heads for the visible end of the
        obstacle that leads there (the paper leaves the side open). A route departing
        to the left of the line to the target (by ``SIDE_OFFSET_M`` within its first
        ``SIDE_LOOK_M``) passes with the wall on the right. None without a route, or one
        that goes straight on, or after ``SIDE_PLANS`` plans.

        A route that changes shape within its first ``SIDE_LOOK_M`` names no side either
        when its next ``SIDE_LOOK_M`` in the new shape keep off the path the robot drove in
        any shape but its current one (:meth:`planner.record.DrivenPath.drove_near`): the
        way on is a gap here that another shape fits and the robot has not been through
        (the paper's Accessibility to Narrow Space, which the local rule could not line up
        with), not a way round. It is kept in ``self._gap_route``, with the index of its
        first state in the new shape, and driven (:meth:`_start_gap_route`); read as a
        side, the back-out to the reconfiguration position sent the robot round the room
        it stood in (building 1042: 80.8 m, 16.4 m for the oracle). A gap it came through
        is the way back (the memory's rule 1, and without the memory the paper's Boundary
        Following), not a way on: in Fig. 11's dead end the robot without the memory went
        back out through the gap at once."""
        self._side_route_m = math.inf
        self._gap_route = None
        if self._side_plans >= SIDE_PLANS:
            return None
        self._side_plans += 1
        path = self._scan_path(s)
        if path is None or len(path.points) < 2:
            return None
        self._side_route_m = float(path.length_m)
        pts = np.asarray(path.points, dtype=float)
        run = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(pts, axis=0).T))])
        near = np.flatnonzero(run <= SIDE_LOOK_M)
        cfgs = path.configurations
        change = next((k for k in near if cfgs[k] != cfgs[0]), None)
        if change is not None:
            passage = (run >= run[change]) & (run <= run[change] + SIDE_LOOK_M)
            passage &= np.array([c == cfgs[change] for c in cfgs])
            if not self.path.drove_near(pts[passage], set(self.allowed) - {s.config}):
                self._gap_route = (path, int(change))
                return None
        pts = pts[near]
        g = np.asarray(s.target, dtype=float) - s.q
        norm = float(np.hypot(*g))
        if norm < 1e-9 or len(pts) < 2:
            return None
        offset = (g[0] * (pts[:, 1] - s.q[1]) - g[1] * (pts[:, 0] - s.q[0])) / norm
        k = int(np.argmax(np.abs(offset)))
        if abs(offset[k]) < SIDE_OFFSET_M:
            return None
        return "right" if offset[k] > 0 else "left"

    def _remember_block(self, s: Step, xy, config: str) -> bool:
        """The scan points that blocked a route move (those within the shape's bounding
        radius plus d_s of its drive) join the robot's record, as a bug algorithm records
        its hit points: the next route avoids them although a later scan may not show
        them (without it two routes blocked behind each other's occluders alternated).
        Returns whether a point was new to the record (else a new route would be the same
        one)."""
        pts = s.raw
        if not len(pts):
            return False
        a, b = np.asarray(s.q, dtype=float), np.asarray(xy, dtype=float)
        ab = b - a
        t = np.clip(((pts - a) @ ab) / max(float(ab @ ab), 1e-12), 0.0, 1.0)
        near = np.hypot(*(pts - (a + t[:, None] * ab)).T)
        reach = self.catalogue[config].bounding_radius_m + self.params.safe_distance_m
        hits = pts[near <= reach]
        if len(self._route_hits) and len(hits):  # only points not recorded yet (1 cm)
            known = {tuple(k) for k in np.round(self._route_hits / HIT_SAME_M).astype(int)}
            hits = hits[[tuple(k) not in known for k in
                         np.round(hits / HIT_SAME_M).astype(int)]]
        if len(hits):
            self._route_hits = np.vstack([self._route_hits, hits])[-ROUTE_HITS_KEPT:]
        return bool(len(hits))

    def _start_gap_route(self, s: Step) -> Decision | None:
        """After the deadlock at this decision: the route that :meth:`_route_side` found
        through a gap here in another shape, and its first move (None without one). It is
        left, as every route, below the best D_block or where a scan blocks it; it counts
        among the ``SIDE_PLANS`` plans, not the ``ROUTE_PLANS``. Rule 2 of the memory holds
        for it: a route changing shape within ``memory_ban_radius_m`` of the newest P_mi
        while its ban stands is not taken (it led back into the Fig. 11 dead end). A route
        whose first move this scan forbids ends at once; the robot then follows the
        boundary of its deadlock after all."""
        gap, self._gap_route = self._gap_route, None
        if gap is None:
            return None
        path, change = gap  # the change of shape is made in place, at points[change - 1]
        if self._reenters(path, change):
            return None
        follow = self.episode, self.d_block, self.follow_side
        decision = self._start_route(s, path=path)
        if decision is None:  # it ended at its first move, and left the episode
            self.episode, self.d_block, self.follow_side = follow
            self.mode = BF
            self._record(self._reported(s.config), ROUTE_BLOCKED, s.q)
        return decision

    def _start_route(self, s: Step, to_end: bool = False, path=None) -> Decision | None:
        """A side closed: a route through the scan and its first move; None when the scan
        holds none (the caller goes on as the paper does). ``to_end``: the route is driven
        to its end (the last metre to a target eq. (5) circles round), not left below the
        best D_block. ``path``: a route already planned from here (then no new plan)."""
        if path is not None:
            self._route = plan_moves(path, self.params.max_step_m)
        elif not self._plan_route(s):
            return None
        self._route_to_end, self._route_replans = bool(to_end), True
        self.episode = None
        self.mode = RG  # the route steers to the target: reported as Reaching The Goal
        self.detector.clear()                    # (or Narrow Space in another shape)
        self._record(self._reported(s.config), ROUTE_STARTED, s.q)
        s.reasons.append(ROUTE_STARTED)
        return self._route_step(s, replan=False)

    def _route_done(self, s: Step, reason: str) -> None:
        self._route = None
        self.episode = None
        self._last_motion = None
        self.detector.clear()
        self._restart_progress(s)
        self.mode = RG
        state = self._reported(s.config)
        # a route that ends where its state goes on is no state change to record
        self._record(state, None if reason == ROUTE_END and state == self.state else reason,
                     s.q)

    def _route_step(self, s: Step, replan: bool = True) -> Decision | None:
        """The route's next move, or None when the route ends here: at the target, below
        the best D_block, or blocked with no new route (the planner then decides as in
        Reaching The Goal)."""
        p = self.params
        if math.dist(s.q, s.target) <= p.goal_tolerance_m:
            self._route = None
            self.mode = RG
            return None
        if not self._route_to_end and \
                math.dist(s.q, s.target) < self._best_block - p.exit_margin_m and \
                self._free_towards(s):
            self._route_done(s, ROUTE_LEFT)
            return None
        while self._route:
            move = self._route[0]
            head = float(move.heading)
            xy = np.asarray(move.target, dtype=float)
            if move.configuration == s.config and math.dist(xy, s.q) <= IN_PLACE_M and \
                    abs(wrap_angle(head - s.heading)) <= max(ADJUST_RAD):
                self._route.pop(0)
                continue
            end, end_head, d, ok = self._route_move(s, xy, head, move.configuration)
            if ok:
                self._route.pop(0)
                motion = None if math.dist(end, s.q) > SAME_POSE_M else self._last_motion
                return self._emit(s, end, end_head, d, move.configuration, motion=motion,
                                  extra={"scan_route": True})
            if not self._remember_block(s, xy, move.configuration) or not replan or \
                    not self._route_replans or not self._plan_route(s):
                break
            replan = False
        # the paper's method decides from here
        self._route_done(s, ROUTE_BLOCKED if self._route else ROUTE_END)
        return None

    def _route_note(self) -> str:
        """What the routes said, for an "unreachable" reason."""
        if self._route_plans >= ROUTE_PLANS:
            return f"after {self._route_plans} routes through the scan"
        return "and the scan holds no route"

    def _route_move(self, s: Step, xy, head: float, config: str):
        """The route move as it is made: (end xy, body heading, D_k, admissible) against
        this decision's scan. A move ending within :data:`IN_PLACE_M` is made in place: a
        change of shape where the robot stands (its envelope keeps d_s), or a turn there;
        a drive or a turn may end up to :data:`ADJUST_M` (or :data:`ADJUST_RAD`) off the
        lattice pose, the smallest offset that keeps every check (the lattice keeps d_s
        to cell squares less half a cell, the planner d_s to the points themselves)."""
        p = self.params
        in_place = math.dist(xy, s.q) <= IN_PLACE_M
        if config != s.config:
            if not in_place:  # a change and a drive: not a route move
                return xy, head, 0.0, False
            fp = self.catalogue[config]
            sweep = self.catalogue.sweep(s.config, config)
            d = float(footprint_clearance(s.points, s.q, np.array([s.heading]), fp,
                                          p.clearance_metric)[0])
            room = float(footprint_clearance(s.points, s.q, np.array([s.heading]), sweep,
                                             p.clearance_metric)[0])
            return np.asarray(s.q, dtype=float), s.heading, d, \
                bool(d > p.safe_distance_m and room >= p.safe_distance_m)
        if not in_place:  # a drive: its end moved, the axis along it
            ends = np.asarray(xy, dtype=float)[None, :] + _OFFSETS
            motion = np.arctan2(ends[:, 1] - s.q[1], ends[:, 0] - s.q[0])
            heads = body_heading(motion, head)[0]
        else:  # a turn in place
            ends = np.repeat(np.asarray(s.q, dtype=float)[None, :], len(ADJUST_RAD), axis=0)
            heads = head + np.asarray(ADJUST_RAD)
        turns = wrap_angle(heads - s.heading)
        d, ok = motion_admissible(s.points, s.q, s.heading, ends, heads, turns,
                                  self.catalogue[config], p)
        k = int(np.flatnonzero(ok)[0]) if ok.any() else 0  # offsets are smallest first
        return ends[k], float(heads[k]), float(d[k]), bool(ok[k])
