"""Accessibility to Narrow Space (paper III.B) as a state of the shape-shifting planner: the
gap probes, the change back to the travelling shape (RE), the other shapes for candidates
blocked on both sides (EV, eq. 8), and the reconfiguration position found further back when
the change has no room where the robot stands.

A mixin of :class:`planner.shape_shifting.ShapeShiftingPlanner`; every method takes the
decision's :class:`planner.step.Step`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from planner.geometry import body_heading, footprint_clearance, wrap_angle
from planner.narrow_space import can_change_back, gap_probes, narrow_space_options
from planner.observation import Decision
from planner.reaching_goal import append_candidates, goal_cost, motion_admissible
from planner.step import Step

PROBE_MARGIN_M = 0.03
"""Clearance a gap probe keeps on top of d_s (its gap edges are farther and more sparsely
sampled by the scan than a step's surroundings), m."""

PROBE_REACH_M = 1.0
"""Gap probes look this far beyond the longest step, m (farther, 1-degree beams sample a
gap's edges too sparsely: probes jumped 4 m into a gap and got stuck)."""

PLAN_SPACING_M = 0.1
"""Spacing of the positions tried back along the line to a gap for a reconfiguration, m."""

PLAN_ENVELOPE_MARGIN_M = 0.02
"""The sweep envelope at a planned reconfiguration position keeps d_s plus this, m."""

PLAN_CANDIDATES = 3
"""Gap candidates (nearest the target first) a reconfiguration position is sought for."""

PLAN_SPOTS = 4
"""Positions with room for the envelope tried per gap candidate."""

PLAN_LIFETIME = 4
"""Decisions a planned reconfiguration stays valid."""

PLAN_ARRIVAL_M = 0.15
"""The planned position counts as reached within this, m."""

PLAN_COOLDOWN = 3
"""Decisions without a new plan after a failed search or a plan that did not work out."""


@dataclass
class ReconfigurationPlan:
    """Drive back to ``at`` in ``from_config``, then reconfigure into ``config`` and drive
    on to ``through`` along the motion direction ``motion`` (rad); valid until ``expires``."""

    at: tuple[float, float]
    config: str
    from_config: str
    through: tuple[float, float]
    motion: float
    expires: int


class NarrowSpaceState:
    """Eq. (8) and the reconfiguration constraint (see the module docstring)."""

    def _add_gap_probes(self, s: Step) -> None:
        """Candidates just inside gaps ahead that only the narrow shape fits."""
        p = self.params
        if self._narrow is None or s.config != self.home or s.banned or not p.gap_probes \
                or self._blocked(s.q, self._narrow):
            return
        probes = gap_probes(s.raw, s.q, s.target, self.catalogue[s.config],
                            self.catalogue[self._narrow], p,
                            range_m=p.max_step_m + PROBE_REACH_M)
        if len(probes):
            s.cand = append_candidates(s.cand, probes, s.heading)

    def _shape_for_candidates(self, s: Step) -> str:
        """The current shape, or the travelling one when it fits again (change back, RE)."""
        p = self.params
        if s.config == self.home or self.home not in self.allowed or \
                self._blocked(s.q, self.home):
            return s.config
        if can_change_back(s.points, s.q, s.heading, self.catalogue[self.home], p,
                           p.change_back_margin_m,
                           self.catalogue.sweep(s.config, self.home)):
            return self.home
        return s.config

    def _narrow_candidates(self, s: Step, fp, shape: str, frames, n_sampled: int) -> None:
        """EV: for candidates blocked on both sides, the first other shape that passes."""
        p = self.params
        order = [n for n in self.catalogue.preference_order(exclude=shape)
                 if n in self.allowed and not self._blocked(s.q, n)]
        names, d_y, s.wanted = narrow_space_options(
            s.points, s.q, s.heading, s.cand, fp, s.ok, self.catalogue, order, p,
            actual=s.config, report_blocked=True, frames=frames)
        if len(s.cand.positions) > n_sampled:
            # probes reach farther than a step, where 1-degree beams sample a gap's edges
            # more sparsely: keep a scan-sampling allowance on top of d_s
            far = np.zeros(len(names), dtype=bool)
            far[n_sampled:] = True
            weak = far & (names != "") & (d_y <= p.safe_distance_m + PROBE_MARGIN_M)
            names[weak] = ""
        narrow = names != ""
        if narrow.any():
            s.configs[narrow] = names[narrow]
            s.clearance = s.clearance.copy()
            s.clearance[narrow] = d_y[narrow]
            s.ok = s.ok | narrow

    # -- the planned reconfiguration position ------------------------------------------------
    def _plan_reconfiguration(self, s: Step) -> Decision | None:
        """A shape Y fits the gap at some candidates but its sweep envelope has no room at
        q_{i-1}. When such a candidate is better for the goal than every admissible one, look
        back along the line through it for a position where the envelope keeps >= d_s and
        the whole manoeuvre (drive there in X, turn, reconfigure, drive on in Y) is
        admissible; then drive there (this decision) and reconfigure (the next)."""
        p = self.params
        if not (s.wanted != "").any() or p.reconfiguration_search_m <= 0 or \
                self.decision_count < self._plan_cooldown:
            return None
        cand, q, h = s.cand, s.q, s.heading
        idx = np.flatnonzero(s.wanted != "")
        d_goal = np.hypot(*(cand.positions - s.target[None, :]).T)
        best_goal = float(np.min(np.where(s.ok, d_goal, np.inf))) if s.ok.any() else math.inf
        idx = idx[(d_goal[idx] < math.dist(q, s.target)) & (d_goal[idx] < best_goal)]
        if len(idx) == 0:
            return None
        idx = idx[np.argsort(d_goal[idx])]
        fx = self.catalogue[s.config]
        steps = np.arange(1, int(round(p.reconfiguration_search_m / PLAN_SPACING_M)) + 1) \
            * PLAN_SPACING_M
        for k in idx[:PLAN_CANDIDATES]:
            name = str(s.wanted[k])
            fy = self.catalogue[name]
            sweep = self.catalogue.sweep(s.config, name)
            theta = float(cand.headings[k])
            u = np.array([math.cos(theta), math.sin(theta)])
            spots = q[None, :] - steps[:, None] * u[None, :]
            # heading on arrival: drive straight back along the line (the smaller turn)
            h_at, _, _ = body_heading(theta + math.pi, h)
            y_head, _, _ = body_heading(theta, h_at)
            env = footprint_clearance(s.points, spots, np.full(len(spots), y_head), sweep)
            room = np.flatnonzero(env >= p.safe_distance_m + PLAN_ENVELOPE_MARGIN_M)
            for j in room[:PLAN_SPOTS]:
                spot = spots[j]
                _, ok_x = motion_admissible(s.points, q, h, spot[None, :], np.array([h_at]),
                                            np.array([wrap_angle(h_at - h)]), fx, p)
                if not ok_x[0]:
                    continue
                _, ok_y = motion_admissible(s.points, spot, h_at, cand.positions[k][None, :],
                                            np.array([y_head]),
                                            np.array([wrap_angle(y_head - h_at)]), fy, p,
                                            fx, sweep)
                if not ok_y[0]:
                    continue
                self._plan = ReconfigurationPlan(
                    (float(spot[0]), float(spot[1])), name, s.config,
                    tuple(map(float, cand.positions[k])), theta,
                    self.decision_count + PLAN_LIFETIME)
                d_at = float(footprint_clearance(s.points, spot, np.array([h_at]), fx,
                                                 p.clearance_metric)[0])
                return self._emit(s, spot, h_at, d_at, s.config, motion=theta,
                                  extra={"plan": "to_reconfiguration_position"})
        self._plan_cooldown = self.decision_count + PLAN_COOLDOWN
        return None

    def _execute_plan(self, s: Step) -> Decision | None:
        """At a planned reconfiguration position: reconfigure and drive into the gap."""
        plan = self._plan
        if plan is None:
            return None
        p = self.params
        q, h = s.q, s.heading
        if s.config != plan.from_config or self.decision_count > plan.expires or \
                math.dist(q, plan.at) > PLAN_ARRIVAL_M or self._blocked(q, plan.config):
            self._plan = None
            return None
        through = np.asarray(plan.through)
        theta = math.atan2(through[1] - q[1], through[0] - q[0])
        fy = self.catalogue[plan.config]
        sweep = self.catalogue.sweep(s.config, plan.config)
        y_head, y_turn, _ = body_heading(theta, h)
        d_y, ok_y = motion_admissible(s.points, q, h, through[None, :], np.array([y_head]),
                                      np.array([y_turn]), fy, p, self.catalogue[s.config],
                                      sweep)
        self._plan = None
        if not ok_y[0]:
            self._plan_cooldown = self.decision_count + PLAN_COOLDOWN
            return None
        return self._emit(s, through, y_head, float(d_y[0]), plan.config, motion=theta,
                          extra={"plan": "reconfigure_at_planned_position"})

    def _ev_choice(self, s: Step) -> int | None:
        """EV during Boundary Following: a narrow-space candidate that brings the robot closer
        to the target than it is now pre-empts the tracking rule (best eq. (5) cost)."""
        reshaped = s.ok & (s.configs != s.config) & (s.configs != self.home)
        if not reshaped.any():
            return None
        d_goal = np.hypot(*(s.cand.positions - s.target[None, :]).T)
        closer = reshaped & (d_goal < math.dist(s.q, s.target))
        if not closer.any():
            return None
        cost = goal_cost(s.clearance, s.cand.positions, s.target, self.params, s.cand.turns)
        return int(np.argmin(np.where(closer, cost, np.inf)))
