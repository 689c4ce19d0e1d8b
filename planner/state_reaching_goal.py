"""Reaching The Goal (paper III.A) as a state of the shape-shifting planner: the candidates
(eqs. 1-3), their clearance (eq. 4), the eq. (5) choice with deadlock detection (III.C step
1), and the step back when nothing is admissible.

A mixin of :class:`planner.shape_shifting.ShapeShiftingPlanner`; every method takes the
decision's :class:`planner.step.Step`.
"""

from __future__ import annotations

import math

import numpy as np

from planner.boundary_following import heading_change
from planner.geometry import (
    Placement,
    footprint_clearance,
    rectangle_signed_distance,
    turn_is_clear,
)
from planner.narrow_space import passage_probes
from planner.observation import Decision, PlannerState
from planner.reaching_goal import (
    append_candidates,
    generate_candidates,
    goal_cost,
    motion_admissible,
)
from planner.step import Step

BF = PlannerState.BOUNDARY_FOLLOWING

BACKOFF_FRACTIONS = (-1.0, -0.5, 1.0, 0.5)
"""The step back with no admissible candidate: these multiples of ``backoff_step_m`` along
the axis, tried in this order (backwards first: forwards is where it got stuck)."""

BACKOFF_GAIN_M = 0.01
"""A step out of a pose already closer than d_s must open the clearance by at least this, m."""

RECOVERY_TURNS_RAD = tuple(math.radians(a) for a in (0.0, 2.5, -2.5, 5.0, -5.0, 10.0, -10.0,
                                                      20.0, -20.0, 30.0, -30.0))
"""Turns in place tried, with a step, to get out of a pose already closer than d_s (the
small ones are steering corrections, checked as every turn up to 5 deg is), rad."""

PASSAGE_BEYOND_M = 0.3
"""A passage candidate (``narrow_space.passage_probes``) needs the shape's corridor free for a
step plus its length plus this: room to drive in and on, m. They are added in every state:
a doorway a few centimetres wider than the robot lies between two of the c3 headings."""

STALL_PROGRESS_M = 0.1
"""Progress towards the target counts when the best distance so far drops by this, m."""

RETRACE_MIN_M = 0.05
"""Recorded poses closer than this to the robot are passed over by the retrace (turns in
place, stays): it drives back to the first one farther away, m."""

RETRACE = "retrace"
"""Decision reason: hemmed in, the robot drives back along its recorded path."""

REVISITS = 2
"""In a narrow-space shape, a pose held this many times before since the last progress
towards the target (``DrivenPath.revisits``) is a deadlock: back and forth along the axis
is how the shape manoeuvres in a gap, but coming back to the same pose again and again
means the manoeuvre leads nowhere (a shuttle at a wall, up to ``stall_decisions`` moves
before)."""


class ReachingGoalState:
    """Eqs. (1)-(7) and the deadlock test (see the module docstring)."""

    def _candidates(self, s: Step) -> None:
        """Steps 2-4: candidates (eqs. 1-3, gap probes, axis candidates in a narrow shape),
        the shape they are reached in (change back when the travelling one fits), D_k and
        admissibility (eq. 4) and the narrow-space constraint (eq. 8). Fills ``s``."""
        p = self.params
        s.cand = generate_candidates(s.points, s.q, s.heading, s.target, p, self.rng)
        n_sampled = len(s.cand.positions)
        s.banned = self.use_memory and self.memory_table.banned(s.q, p.memory_ban_radius_m)
        self._add_gap_probes(s)
        if self.mode == BF:
            self._add_contour_candidates(s)
        n_before_passages = len(s.cand.positions)
        fp_now = self.catalogue[s.config]
        openings = np.zeros((0, 2))
        if p.passage_probes:
            openings = passage_probes(s.points.points, s.q, fp_now, p, s.cand.step_m,
                                      s.cand.step_m + fp_now.length_m + PASSAGE_BEYOND_M)
        if len(openings):
            s.cand = append_candidates(s.cand, openings, s.heading)
        if s.config != self.home:
            # in a narrow-space shape, also straight on along the axis both ways: in a gap
            # the c4 disturbance alone rarely lines a candidate up with it
            axis = np.array([math.cos(s.heading), math.sin(s.heading)])
            s.cand = append_candidates(s.cand, s.q[None, :] + np.array([[1.0], [-1.0]])
                                       * s.cand.step_m * axis[None, :], s.heading)
        shape = self._shape_for_candidates(s)
        changing_back = shape != s.config
        fp = self.catalogue[shape]
        frames = Placement(s.points, s.cand.positions, s.cand.body_headings)
        s.clearance, s.ok = motion_admissible(
            s.points, s.q, s.heading, s.cand.positions, s.cand.body_headings, s.cand.turns, fp,
            p, self.catalogue[s.config] if changing_back else None,
            self.catalogue.sweep(s.config, shape) if changing_back else None, frames=frames)
        if changing_back and not s.ok.any():  # no room to turn away in the new shape: stay
            shape, fp = s.config, self.catalogue[s.config]
            s.clearance, s.ok = motion_admissible(s.points, s.q, s.heading, s.cand.positions,
                                                  s.cand.body_headings, s.cand.turns, fp, p,
                                                  frames=frames)
        s.passage = np.zeros(len(s.cand.positions), dtype=bool)
        s.passage[n_before_passages:n_before_passages + len(openings)] = True
        s.configs = np.full(len(s.cand.positions), shape, dtype=object)
        s.wanted = np.full(len(s.cand.positions), "", dtype=object)
        if len(self.allowed) > 1 and not s.banned:
            self._narrow_candidates(s, fp, shape, frames, n_sampled)

    def _goal_choice(self, s: Step) -> int | None:
        """Eq. (5) (plus the turn weight) among the admissible candidates, or None."""
        if not s.ok.any():
            return None
        cost = goal_cost(s.clearance, s.cand.positions, s.target, self.params,
                         s.cand.turns)  # eq. (5)
        return int(np.argmin(np.where(s.ok, cost, np.inf)))

    def _is_deadlock(self, s: Step, choice: int) -> bool:
        """III.C step 1: the choice reverses the motion (|delta alpha_i| >= phi, counted over
        the window; in the travelling shape only), or the robot has made no progress
        towards the target for ``stall_decisions`` decisions (it circles without reversing,
        or a narrow shape shuttles in a pocket), or, in a narrow-space shape (which makes no
        reversal test), it is back at a pose held ``REVISITS`` times since its last progress.
        Near the target (``deadlock_goal_radius_m``) none counts."""
        p = self.params
        d = self._track_progress(s)
        if d <= p.deadlock_goal_radius_m:
            return False
        if self.decision_count - self._best_at >= p.stall_decisions:
            return True
        if s.config != self.home:
            # a long narrow shape cannot turn in place: driving back along its axis is how it
            # manoeuvres in a gap, no dead end, unless it keeps coming back to the same pose
            return self.path.revisits(self._best_row) >= REVISITS
        if self._last_motion is None:
            return False
        d_alpha = heading_change(s.cand.headings[choice], self._last_motion)
        if self.detector.would_deadlock(d_alpha):
            return True
        self.detector.push(d_alpha)
        return False

    def _hemmed_stalled(self, s: Step) -> bool:
        """With no admissible candidate, whether the robot is in a deadlock all the same:
        no progress for ``stall_decisions`` decisions, or back at a pose held ``REVISITS``
        times since the last progress, in any shape (the step back and the retrace then
        shuttle between the same poses). Near the target none counts."""
        p = self.params
        if self._track_progress(s) <= p.deadlock_goal_radius_m:
            return False
        return self.decision_count - self._best_at >= p.stall_decisions or \
            self.path.revisits(self._best_row) >= REVISITS

    def _track_progress(self, s: Step) -> float:
        """The distance to the target; a new best by ``STALL_PROGRESS_M`` restarts the stall
        and revisit tests from this decision and path row."""
        d = math.dist(s.q, s.target)
        if d < self._best_target_m - STALL_PROGRESS_M:
            self._best_target_m, self._best_at = d, self.decision_count
            self._best_row = s.row
        return d

    def _near_target_stalled(self, s: Step) -> bool:
        """Within ``deadlock_goal_radius_m`` of the target, where no reversal is a deadlock,
        the robot is back at a pose it held ``REVISITS`` times since its last progress: the
        eq. (5) steps circle round a target they cannot quite reach (beside a wall, where
        only one heading, or only another shape, gets the centre within the tolerance)."""
        return self._track_progress(s) <= self.params.deadlock_goal_radius_m and \
            self.path.revisits(self._best_row) >= REVISITS

    def _back_off(self, s: Step) -> Decision | None:
        """No admissible candidate: a short step back (then forward) along the axis."""
        p = self.params
        if p.backoff_step_m <= 0:
            return None
        fp = self.catalogue[s.config]
        h = s.heading
        axis = np.array([math.cos(h), math.sin(h)])
        steps = np.array(BACKOFF_FRACTIONS) * p.backoff_step_m
        ends = s.q[None, :] + steps[:, None] * axis[None, :]
        n = len(steps)
        d, good = motion_admissible(s.points, s.q, h, ends, np.full(n, h), np.zeros(n), fp, p)
        if not good.any() and len(s.points):
            # already closer than d_s (scan sampling, drift): a step that opens the
            # clearance and touches nothing on the way is the way out
            here = float(footprint_clearance(s.points, s.q, np.array([h]), fp)[0])
            swept = rectangle_signed_distance(s.points, ends, np.full(n, h), fp,
                                              extend_back_m=steps).min(axis=1)
            good = (here <= p.safe_distance_m) & (d > here + BACKOFF_GAIN_M) & \
                (swept > 0) & (swept >= here - 1e-9)
        if not good.any():
            return self._recover(s)
        j = int(np.flatnonzero(good)[0])
        s.reasons.append("back_off")
        return self._emit(s, ends[j], h, float(d[j]), s.config, motion=self._last_motion)

    def _recover(self, s: Step) -> Decision | None:
        """Closer than d_s with no step along the axis that opens the clearance (the
        executor drifted in beside a wall): the turn in place (up to 30 deg) and straight
        step (up to a body length) that opens the clearance most, the turn and the drive
        checked as every motion is (turn clearance, sweep tolerance; wedged closer than
        those, the turn keeps half the clearance the robot has and the drive all of it);
        only the end pose is allowed below d_s, as long as it is farther out than the
        robot is now."""
        p = self.params
        if not len(s.points):
            return None
        fp = self.catalogue[s.config]
        h = s.heading
        here = float(footprint_clearance(s.points, s.q, np.array([h]), fp)[0])
        if here > p.safe_distance_m or here <= 0:
            return None
        best = None
        # up to a body length: beside a post the clearance opens only once it is passed
        steps = np.array(BACKOFF_FRACTIONS) * max(p.backoff_step_m, fp.length_m)
        turns = np.array(RECOVERY_TURNS_RAD)
        # wedged closer than the tolerances themselves (physics pushed the body against a
        # wall): the turn keeps at least half the clearance the robot has, the drive all
        # of it, as the step back does; with the full tolerances nothing could move
        tol = min(p.sweep_tolerance_m, 0.5 * here)
        clear = turn_is_clear(s.points, s.q, h, turns, fp, tol,
                              min(p.turn_clearance_m, 0.5 * here))
        floor = min(p.sweep_tolerance_m, here)
        for turn in turns[clear]:
            head = h + float(turn)
            axis = np.array([math.cos(head), math.sin(head)])
            ends = s.q[None, :] + steps[:, None] * axis[None, :]
            n = len(steps)
            d = footprint_clearance(s.points, ends, np.full(n, head), fp)
            swept = rectangle_signed_distance(s.points, ends, np.full(n, head), fp,
                                              extend_back_m=steps).min(axis=1)
            ok = (d > here + BACKOFF_GAIN_M) & (swept > 0) & (swept >= floor - 1e-9)
            for j in np.flatnonzero(ok):
                if best is None or d[j] > best[2]:
                    best = (ends[j], head, float(d[j]))
        if best is None:
            return None
        s.reasons.append("back_off")
        return self._emit(s, best[0], best[1], best[2], s.config, motion=self._last_motion)

    def _retrace(self, s: Step) -> Decision | None:
        """Hemmed in (nothing admissible in the scan, no step back, no route through it):
        the robot drives back along its own record to the pose it came from, the straight
        drive that brought it reversed, its body heading kept. That drive swept the same
        ground moments before, so in a static scene it is free although the scan now says
        otherwise: a low obstacle under a body that tilted onto it, or a drift closer than
        the checks allow. The retraced pose (the drive's start, in the heading the robot
        turned to there, a pose the robot held on its way) must keep, in this scan, the
        sweep tolerance, the least clearance any checked motion keeps on its way (a
        steering correction; d_s holds at the ends of the planned motions). Each further
        retrace in a row goes one recorded pose further back; none crosses a change of
        shape (None: the robot stays)."""
        start = (s.row if self._retrace_row is None else self._retrace_row) - 1
        cfg = self.path.configuration
        j = start
        while j >= 0 and cfg(j) == s.config and \
                math.dist(self.path.xy(j), s.q) <= RETRACE_MIN_M:
            j -= 1
        if j < 0 or cfg(j) != s.config:
            return None
        xy, head, config = self.path.reverse_of(j)
        if config != s.config:
            return None
        fp = self.catalogue[s.config]
        d = float(footprint_clearance(s.points, xy, np.array([head]), fp,
                                      self.params.clearance_metric)[0]) \
            if len(s.points) else math.inf
        if d <= self.params.sweep_tolerance_m:
            return None  # closer than any checked motion passes: the scan says no
        s.reasons.append(RETRACE)
        decision = self._emit(s, xy, head, d, s.config, motion=self._last_motion)
        self._retrace_row = j
        return decision
