"""The shape-shifting planner: the state machine of the paper's Fig. 3 over the four states.

``ShapeShiftingPlanner`` is the full method; with ``use_memory=False`` it is the no-memory
variant; with ``allowed_configurations=[X]`` it is the paper's fixed-shape robot (Fig. 9(a)).

One decision, from the observation at q_{i-1}:
1. memory target reached? (rule 1: eta = 1, back to G); escaped? (D_rG < D_block: back to
   Reaching The Goal); goal reached?
2. candidates x_i(k), eqs. (1)-(3), towards the current target (G or P_mi);
3. the shape X for them: the current one, or the travelling one when it fits again (RE);
4. admissibility and D_k in X (eq. 4); for candidates blocked on both sides, the narrow-space
   constraint with the other shapes (eq. 8; EV) unless rule 2 forbids reconfiguring here;
5. the choice: eq. (5) (Reaching The Goal, memory return) or the tracking rule (Boundary
   Following); a choice that is a deadlock (DL) switches state and is made again;
6. eq. (7) perturbation, safety kept; the reconfiguration is stored in the memory.
"""

from __future__ import annotations

import math

import numpy as np

from planner.base import Planner
from planner.boundary_following import (
    DeadlockDetector,
    choose_side,
    heading_change,
    nearest_point_side,
    select_following,
    side_filter,
    tracked_boundary,
    tracking_distance,
)
from planner.geometry import (
    Placement,
    PointView,
    body_heading,
    footprint_clearance,
    local_distance,
    rectangle_signed_distance,
    wrap_angle,
)
from planner.memory import MemoryEntry, MemoryTable
from planner.narrow_space import can_change_back, gap_probes, narrow_space_options
from planner.observation import Decision, Observation, PlannerState, Reason
from planner.reaching_goal import (
    append_candidates,
    generate_candidates,
    goal_cost,
    motion_admissible,
    perturb,
)
from planner.scan import complete_scan

RG = PlannerState.REACHING_GOAL
NS = PlannerState.NARROW_SPACE
BF = PlannerState.BOUNDARY_FOLLOWING
RM = PlannerState.RECONFIGURATION_MEMORY


BOUNDARY_MATCH_M = 0.3
"""A scan point within this of a point tracked at the previous decision belongs to the
followed boundary (the robot moves at most max_step between scans, but sees the same
surfaces), m."""

PROBE_MARGIN_M = 0.03
"""Clearance a gap probe keeps on top of d_s (its gap edges are farther and more sparsely
sampled by the scan than a step's surroundings), m."""


class ShapeShiftingPlanner(Planner):
    """The paper's method (section III) for any footprint catalogue.

    Args:
        catalogue: footprints of the configurations.
        params: :class:`~planner.params.PlannerParams` or a dict (paper symbols accepted).
        seed: seed of the planner's generator.
        use_memory: apply the Reconfiguration Memory rules 1 and 2.
        allowed_configurations: the shapes the robot may take (default all); one name makes a
            fixed-shape robot.
    """

    name = "shape-shifting"

    def __init__(self, catalogue, params=None, seed: int = 0, use_memory: bool = True,
                 allowed_configurations=None) -> None:
        super().__init__(catalogue, params, seed)
        self.use_memory = bool(use_memory)
        if isinstance(allowed_configurations, str):
            raise ValueError(f"allowed_configurations must be a list of names, got "
                             f"{allowed_configurations!r} (use [{allowed_configurations!r}])")
        allowed = list(self.catalogue) if allowed_configurations is None else list(
            allowed_configurations)
        if not allowed:
            raise ValueError("allowed_configurations is empty; expected at least one name")
        for name in allowed:
            if name not in self.catalogue:
                raise ValueError(f"unknown configuration {name!r}; catalogue has "
                                 f"{', '.join(self.catalogue)}")
        self.allowed = allowed
        self.home = self.catalogue.travelling if self.catalogue.travelling in allowed \
            else allowed[0]
        # initialise the run state (memory, detector...) so it can be inspected before a
        # run; the planner is not started: decide() asks for reset(start_pose, goal_xy) first
        self.reset((0.0, 0.0, 0.0), (0.0, 0.0), self.home)
        self._started = False

    # ------------------------------------------------------------------------------------
    def reset(self, start_pose, goal_xy, configuration: str | None = None) -> None:
        """Start a run at ``start_pose`` (x, y, yaw) towards ``goal_xy`` in ``configuration``."""
        super().reset(start_pose, goal_xy, configuration)
        self.mode = RG
        self.memory_table = MemoryTable()
        self.detector = DeadlockDetector(self.params)
        self.d_block: float | None = None
        self.follow_side: str | None = None
        self.memory_target: MemoryEntry | None = None
        self.reconfigurations: list[dict] = []
        self.state_counts = {s: 0 for s in PlannerState}
        self._last_motion: float | None = None
        self._goal_announced = False
        self._return_deadlocks = 0
        self._arrival_wait = 0
        self._force_home = False
        self._pending: dict | None = None
        self._failed: list[dict] = []
        self._plan: dict | None = None
        self._plan_cooldown = 0
        self._tracked: np.ndarray | None = None
        self._raw_points = np.zeros((0, 2))
        narrow = [n for n in self.allowed if n != self.home]
        self._narrow = None
        if narrow:
            self._narrow = self.catalogue.narrow if self.catalogue.narrow in narrow else \
                min(narrow, key=lambda n: (self.catalogue[n].width_m, n))
        # points farther than this cannot change a decision: a candidate is at most
        # max_step away, its shape's radius and the region A_d (l_Y + d_s) reach on from it;
        # a planned reconfiguration position is at most reconfiguration_search_m back, its
        # envelope around it; lambda = c1 min|q - p_j| is capped beyond max_step / c1
        p = self.params
        fps = [self.catalogue[n] for n in self.allowed]
        sweeps = [self.catalogue.sweep(a, b) for a in self.allowed for b in self.allowed
                  if a != b] or fps
        self._reach_m = 0.5 + max(
            p.max_step_m + max(f.bounding_radius_m for f in fps)
            + max(f.length_m + abs(f.offset_m[0]) for f in fps) + p.safe_distance_m,
            p.reconfiguration_search_m + max(f.bounding_radius_m for f in sweeps),
            p.max_step_m / p.step_gain)

    @property
    def memory(self) -> MemoryTable:
        """The Reconfiguration Memory table (rows P_mi, C_mi, eta_mi)."""
        return self.memory_table

    # ------------------------------------------------------------------------------------
    def _reported(self, configuration: str) -> PlannerState:
        if self.mode == RM:
            return RM
        if self.mode == BF:
            return BF
        return NS if configuration != self.home else RG

    def _switch(self, mode: PlannerState, reason: Reason, q, configuration: str) -> None:
        self.mode = mode
        self.detector.clear()
        new = self._reported(configuration)
        self.transitions_append(new, reason.value, q)

    def transitions_append(self, new: PlannerState, reason: str, q) -> None:
        if new != self.state or reason in (Reason.DEADLOCK.value, Reason.MEMORY_RETURN.value):
            self._record(new, reason, q)

    def _stay(self, obs: Observation, reason: str | None, target) -> Decision:
        decision = Decision(
            target_xy=(obs.pose[0], obs.pose[1]), configuration=obs.configuration,
            state=self.state, heading_rad=obs.pose[2], reason=reason,
            target_goal=(float(target[0]), float(target[1])), index=self.decision_count,
        )
        self.state_counts[self.state] += 1
        self.decision_count += 1
        return decision

    # ------------------------------------------------------------------------------------
    def decide(self, obs: Observation) -> Decision:
        """One decision q_i from the observation at q_{i-1} (see the module docstring)."""
        p = self.params
        if obs.configuration not in self.catalogue:
            raise ValueError(f"observation configuration {obs.configuration!r} is not in the "
                             f"catalogue ({', '.join(self.catalogue)})")
        q = obs.position
        h = obs.pose[2]
        config = obs.configuration
        points = obs.obstacle_points
        if len(points) and self._reach_m > 0:  # only points that can matter this decision
            d2 = np.square(points[:, 0] - q[0]) + np.square(points[:, 1] - q[1])
            points = points[d2 <= self._reach_m ** 2]
        self._raw_points = points
        if len(points) > 1 and p.scan_link_m > 0:  # the surfaces between the beams
            points = complete_scan(points, q, p.scan_link_m, p.scan_fill_m)
        points = PointView(points, q)  # nearest first: every check prunes to a prefix
        goal = self.goal
        reasons: list[str] = []
        n_before = len(self.transitions)

        # 0. the executor's feedback on the last requested reconfiguration
        self._feedback(obs, q, config, reasons)

        # 1. memory arrival (within delta, whatever the shape), escape, goal
        if self.mode == RM and self.memory_target is not None:
            entry = self.memory_target
            near = math.dist(q, entry.position) < p.memory_arrival_m
            if near:
                self._arrival_wait += 1
            back_in_shape = config in (entry.from_configuration, self.home)
            if near and (back_in_shape or self._arrival_wait > 3
                         or self.home not in self.allowed):
                entry.eta = 1  # rule 1
                self.memory_target = None
                self._switch(RG, Reason.MEMORY_TARGET_REACHED, q, config)
                self._force_home = config != self.home
        if self.mode == BF and math.dist(q, goal) < self.d_block - p.exit_margin_m:
            self._switch(RG, Reason.ESCAPED, q, config)
        if self.mode != RM and math.dist(q, goal) <= p.goal_tolerance_m:
            reason = None if self._goal_announced else Reason.GOAL_REACHED.value
            self._goal_announced = True
            return self._stay(obs, reason, goal)

        target = np.asarray(self.memory_target.position) if self.mode == RM else goal

        # 1b. a planned reconfiguration position reached: reconfigure there and go on
        planned = self._execute_plan(obs, q, h, config, points, target, reasons, n_before)
        if planned is not None:
            return planned

        # 2. candidates, eqs. (1)-(3); plus probes just inside gaps ahead that only a narrow
        # shape fits (so a gap between two sampled headings is not missed)
        cand = generate_candidates(points, q, h, target, p, self.rng)
        n_sampled = len(cand.positions)
        banned = self.use_memory and self.memory_table.banned(q, p.memory_ban_radius_m)
        if self._narrow is not None and config == self.home and not banned and \
                not self._blocked(q, config, self._narrow) and p.gap_probes:
            probes = gap_probes(self._raw_points, q, target, self.catalogue[config],
                                self.catalogue[self._narrow], p,
                                range_m=p.max_step_m + 1.0)
            if len(probes):
                cand = append_candidates(cand, probes, h)
        if config != self.home:
            # in a narrow-space shape, also straight on along the axis both ways: in a gap
            # the c4 disturbance alone rarely lines a candidate up with it
            axis = np.array([math.cos(h), math.sin(h)])
            cand = append_candidates(cand, q[None, :] + np.array([[1.0], [-1.0]])
                                      * cand.step_m * axis[None, :], h)

        # 3. shape for the candidates: change back to the travelling one when it fits
        shape = config
        changing_back = False
        if config != self.home and self.home in self.allowed and \
                not self._blocked(q, config, self.home):
            margin = p.change_back_margin_m
            if (self.mode == RM and math.dist(q, target) < p.memory_arrival_m) or \
                    self._force_home:
                margin = 0.0
            if can_change_back(points, q, h, self.catalogue[self.home], p, margin,
                               self.catalogue.sweep(config, self.home)):
                shape, changing_back = self.home, True
        fp = self.catalogue[shape]

        # 4. admissibility (eq. 4) and the narrow-space constraint (eq. 8), sharing the
        # points' frames at the candidates
        frames = Placement(points, cand.positions, cand.body_headings)
        clearance, ok = motion_admissible(points, q, h, cand.positions, cand.body_headings,
                                          cand.turns, fp, p,
                                          self.catalogue[config] if changing_back else None,
                                          self.catalogue.sweep(config, shape)
                                          if changing_back else None, frames=frames)
        if changing_back and not ok.any():  # no room to turn away in the new shape: stay
            shape, changing_back, fp = config, False, self.catalogue[config]
            clearance, ok = motion_admissible(points, q, h, cand.positions,
                                              cand.body_headings, cand.turns, fp, p,
                                              frames=frames)
        configs = np.full(len(cand.positions), shape, dtype=object)
        n_probe = len(cand.positions) - n_sampled
        wanted = np.full(len(cand.positions), "", dtype=object)
        if len(self.allowed) > 1 and not banned:
            order = [n for n in self.catalogue.preference_order(exclude=shape)
                     if n in self.allowed and not self._blocked(q, config, n)]
            names, d_y, wanted = narrow_space_options(points, q, h, cand, fp, ok,
                                                      self.catalogue, order, p, actual=config,
                                                      report_blocked=True, frames=frames)
            if n_probe:
                # probes reach farther than a step, where 1-degree beams sample a gap's edges
                # more sparsely: keep a scan-sampling allowance on top of d_s
                far = np.zeros(len(names), dtype=bool)
                far[n_sampled:] = True
                weak = far & (names != "") & (d_y <= p.safe_distance_m + PROBE_MARGIN_M)
                names[weak] = ""
            narrow = names != ""
            if narrow.any():
                configs[narrow] = names[narrow]
                clearance = clearance.copy()
                clearance[narrow] = d_y[narrow]
                ok = ok | narrow

        # 4b. a gap ahead fits a shape but there is no room to reconfigure here: look for a
        # reconfiguration position back along the line to it
        if (wanted != "").any() and p.reconfiguration_search_m > 0 and \
                self.decision_count >= self._plan_cooldown:
            planned = self._plan_reconfiguration(obs, q, h, config, points, cand, ok,
                                                 clearance, wanted, target, reasons,
                                                 n_before)
            if planned is not None:
                return planned

        # 5. the choice, with deadlock detection
        choice = self._choose(cand, clearance, ok, configs, target, points, q, h, config)
        if choice is not None and self.mode != BF and self._last_motion is not None and \
                math.dist(q, target) > p.deadlock_goal_radius_m:
            d_alpha = heading_change(cand.headings[choice], self._last_motion)
            if self.detector.would_deadlock(d_alpha):
                reasons.append(self._on_deadlock(q, cand, ok, config))
                target = np.asarray(self.memory_target.position) if self.mode == RM else goal
                choice = self._choose(cand, clearance, ok, configs, target, points, q, h,
                                      config)
            else:
                self.detector.push(d_alpha)
        if choice is None:
            backed = self._back_off(obs, q, h, config, points, target, cand, ok)
            if backed is not None:
                return backed
            decision = self._stay(obs, "no_admissible_candidate", target)
            decision.candidates = cand.positions
            decision.admissible = ok
            return decision

        # 6. eq. (7) and the reconfiguration bookkeeping
        new_config = str(configs[choice])
        q_new, heading, d_new = perturb(points, q, h, cand.positions[choice],
                                        self.catalogue[new_config], p, self.rng,
                                        self.catalogue[config] if new_config != config
                                        else None,
                                        self.catalogue.sweep(config, new_config)
                                        if new_config != config else None)
        return self._emit(q, q_new, heading, d_new, config, new_config, target, reasons,
                          n_before, cand, ok, motion=None)

    # ------------------------------------------------------------------------------------
    def _emit(self, q, q_new, heading, d_new, config, new_config, target, reasons, n_before,
              cand=None, ok=None, motion=None, extra=None) -> Decision:
        """Build the decision moving to ``q_new`` in ``new_config`` (with the bookkeeping of a
        reconfiguration and of the state change)."""
        if new_config != config:
            self._on_reconfiguration(config, new_config, q)
            self._pending = {"from": config, "to": new_config, "position": (float(q[0]),
                             float(q[1])), "decision": self.decision_count,
                             "mode": self.mode, "state": self.state}
        else:
            self._pending = None
        new_state = self._reported(new_config)
        if new_state != self.state:
            why = Reason.ENVIRONMENTAL_VARIATION if new_state == NS else \
                Reason.RECONFIGURATION_END
            self._record(new_state, why.value, q)
        reasons.extend(t.reason for t in self.transitions[n_before:])
        self._last_motion = math.atan2(q_new[1] - q[1], q_new[0] - q[0]) if motion is None \
            else motion
        if new_config == self.home:
            self._force_home = False
        info = {"step_m": cand.step_m if cand is not None else float(math.dist(q, q_new)),
                "mode": self.mode.value}
        info.update(extra or {})
        decision = Decision(
            target_xy=(float(q_new[0]), float(q_new[1])), configuration=new_config,
            state=self.state, heading_rad=float(heading),
            reason=";".join(dict.fromkeys(reasons)) if reasons else None,
            candidates=cand.positions if cand is not None else None,
            admissible=ok, clearance_m=float(d_new),
            target_goal=(float(target[0]), float(target[1])), index=self.decision_count,
            info=info,
        )
        if new_config != config:
            decision.info["reconfigured_from"] = config
        self.state_counts[self.state] += 1
        self.decision_count += 1
        return decision

    # -- executor feedback -----------------------------------------------------------------
    def _feedback(self, obs: Observation, q, config: str, reasons: list) -> None:
        """A reconfiguration the executor reports failed: block the same change near where it
        failed for a while, drop the memory row it stored and restore the state before it."""
        pend = self._pending
        self._pending = None
        if pend is None or obs.last_reconfiguration_ok is not False or config == pend["to"]:
            return
        p = self.params
        self._failed.append({"from": pend["from"], "to": pend["to"],
                             "position": pend["position"],
                             "until": self.decision_count + int(p.failed_block_decisions)})
        self.memory_table.entries = [e for e in self.memory_table.entries
                                     if e.decision_index != pend["decision"]]
        self._plan = None
        self.mode = pend["mode"]
        if self.mode == BF and self.d_block is None:
            self.mode = RG
        new = self._reported(config)
        if new != self.state:
            self._record(new, Reason.RECONFIGURATION_FAILED.value, q)
        reasons.append(Reason.RECONFIGURATION_FAILED.value)

    def _blocked(self, q, old: str, new: str) -> bool:
        """Whether the change ``old`` -> ``new`` failed recently near ``q``."""
        if not self._failed:
            return False
        r = self.params.failed_block_radius_m
        self._failed = [f for f in self._failed if f["until"] > self.decision_count]
        return any(f["to"] == new and math.dist(q, f["position"]) < r for f in self._failed)

    # -- the planned reconfiguration position ------------------------------------------------
    def _plan_reconfiguration(self, obs, q, h, config, points, cand, ok, clearance, wanted,
                              target, reasons, n_before):
        """A shape Y fits the gap at some candidates but its sweep envelope has no room at
        q_{i-1}. When such a candidate is better for the goal than every admissible one, look
        back along the line through it for a position where the envelope keeps >= d_s and
        the whole manoeuvre (drive there in X, turn, reconfigure, drive on in Y) is
        admissible; then drive there (this decision) and reconfigure (the next)."""
        p = self.params
        idx = np.flatnonzero(wanted != "")
        d_goal = np.hypot(*(cand.positions - target[None, :]).T)
        here = math.dist(q, target)
        if ok.any():
            cost = goal_cost(clearance, cand.positions, target, p, cand.turns)
            best = float(np.min(np.where(ok, cost, np.inf)))
            best_goal = float(np.min(np.where(ok, d_goal, np.inf)))
        else:
            best, best_goal = math.inf, math.inf
        idx = idx[(d_goal[idx] < here) & (d_goal[idx] < best_goal)]
        if len(idx) == 0:
            return None
        del best
        idx = idx[np.argsort(d_goal[idx])]
        fx = self.catalogue[config]
        steps = np.arange(1, int(round(p.reconfiguration_search_m / 0.1)) + 1) * 0.1
        for k in idx[:3]:
            name = str(wanted[k])
            fy = self.catalogue[name]
            sweep = self.catalogue.sweep(config, name)
            theta = float(cand.headings[k])
            u = np.array([math.cos(theta), math.sin(theta)])
            spots = q[None, :] - steps[:, None] * u[None, :]
            # heading on arrival: drive straight back along the line (the smaller turn)
            h_at, _, _ = body_heading(theta + math.pi, h)
            y_head, _, _ = body_heading(theta, h_at)
            env = footprint_clearance(points, spots, np.full(len(spots), y_head), sweep)
            for j in np.flatnonzero(env >= p.safe_distance_m + 0.02)[:4]:
                spot = spots[j]
                _, ok_x = motion_admissible(points, q, h, spot[None, :], np.array([h_at]),
                                            np.array([wrap_angle(h_at - h)]), fx, p)
                if not ok_x[0]:
                    continue
                y_turn = wrap_angle(y_head - h_at)
                _, ok_y = motion_admissible(points, spot, h_at, cand.positions[k][None, :],
                                            np.array([y_head]), np.array([y_turn]), fy, p,
                                            fx, sweep)
                if not ok_y[0]:
                    continue
                self._plan = {"at": (float(spot[0]), float(spot[1])), "config": name,
                              "from": config, "through": tuple(map(float, cand.positions[k])),
                              "motion": theta, "expires": self.decision_count + 4}
                d_at = float(footprint_clearance(points, spot, np.array([h_at]), fx,
                                                 p.clearance_metric)[0])
                return self._emit(q, spot, h_at, d_at, config, config, target, reasons,
                                  n_before, cand, ok, motion=theta,
                                  extra={"plan": "to_reconfiguration_position"})
        self._plan_cooldown = self.decision_count + 3
        return None

    def _execute_plan(self, obs, q, h, config, points, target, reasons, n_before):
        plan = self._plan
        if plan is None:
            return None
        p = self.params
        if config != plan["from"] or self.decision_count > plan["expires"] or \
                math.dist(q, plan["at"]) > 0.15 or self._blocked(q, config, plan["config"]):
            self._plan = None
            return None
        through = np.asarray(plan["through"])
        theta = math.atan2(through[1] - q[1], through[0] - q[0])
        fy = self.catalogue[plan["config"]]
        sweep = self.catalogue.sweep(config, plan["config"])
        y_head, y_turn, _ = body_heading(theta, h)
        d_y, ok_y = motion_admissible(points, q, h, through[None, :], np.array([y_head]),
                                      np.array([y_turn]), fy, p, self.catalogue[config], sweep)
        self._plan = None
        if not ok_y[0]:
            self._plan_cooldown = self.decision_count + 3
            return None
        return self._emit(q, through, y_head, float(d_y[0]), config, plan["config"], target,
                          reasons, n_before, motion=theta,
                          extra={"plan": "reconfigure_at_planned_position"})

    # -- no admissible candidate: a short step back along the axis -------------------------
    def _back_off(self, obs, q, h, config, points, target, cand, ok):
        p = self.params
        if p.backoff_step_m <= 0:
            return None
        fp = self.catalogue[config]
        axis = np.array([math.cos(h), math.sin(h)])
        steps = np.array([-1.0, -0.5, 1.0, 0.5]) * p.backoff_step_m
        ends = q[None, :] + steps[:, None] * axis[None, :]
        d, good = motion_admissible(points, q, h, ends, np.full(4, h), np.zeros(4), fp, p)
        if not good.any() and len(points):
            # already closer than d_s (scan sampling, drift): a step that opens the
            # clearance and touches nothing on the way is the way out
            here = float(footprint_clearance(points, q, np.array([h]), fp)[0])
            swept = rectangle_signed_distance(points, ends, np.full(4, h), fp,
                                              extend_back_m=steps).min(axis=1)
            good = (here <= p.safe_distance_m) & (d > here + 0.01) & (swept > 0) & \
                (swept >= here - 1e-9)
        if not good.any():
            return None
        j = int(np.flatnonzero(good)[0])
        return self._emit(q, ends[j], h, float(d[j]), config, config, target,
                          ["back_off"], len(self.transitions), cand, ok,
                          motion=self._last_motion)

    # ------------------------------------------------------------------------------------
    def _choose(self, cand, clearance, ok, configs, target, points, q, h, config):
        if not ok.any():
            return None
        if self.mode != BF:
            cost = goal_cost(clearance, cand.positions, target, self.params,
                             cand.turns)  # eq. (5) + turn weight
            cost = np.where(ok, cost, np.inf)
            return int(np.argmin(cost))
        p = self.params
        # EV pre-empts the tracking rule: a narrow-space candidate that brings the robot
        # closer to the goal than it is now is taken (best eq. (5) cost among them)
        reshaped = ok & (configs != config) & (configs != self.home)
        if reshaped.any():
            d_goal = np.hypot(*(cand.positions - target[None, :]).T)
            closer = reshaped & (d_goal < math.dist(q, target))
            if closer.any():
                cost = goal_cost(clearance, cand.positions, target, p, cand.turns)
                return int(np.argmin(np.where(closer, cost, np.inf)))
        track = points
        d_ro = clearance
        lateral_of: dict[str, np.ndarray] = {}
        if p.follow_one_boundary:
            fp_x = self.catalogue[config]
            radius = p.max_step_m + fp_x.bounding_radius_m + p.tracking_distance_m + \
                p.tracking_tolerance_m + 0.5
            tracked = tracked_boundary(self._raw_points, self._tracked, q,
                                       fp_x.width_m + 2 * p.safe_distance_m,
                                       BOUNDARY_MATCH_M, radius)
            if len(tracked):
                self._tracked = tracked
                track = tracked
                d_ro = np.full(len(ok), np.inf)
                for name in set(configs[ok]):
                    sel = ok & (configs == name)
                    fp = self.catalogue[name]
                    if self.follow_side is not None and p.clearance_metric == "euclidean":
                        # d_ro and the side of the nearest point from one table
                        table, yl = local_distance(track, cand.positions[sel],
                                                   cand.body_headings[sel], fp)
                        d_ro[sel] = table.min(axis=1)
                        nearest = table.argmin(axis=1)
                        lateral_of[name] = yl[np.arange(len(nearest)), nearest] - fp.offset_m[1]
                    else:
                        d_ro[sel] = footprint_clearance(track, cand.positions[sel],
                                                        cand.body_headings[sel], fp,
                                                        p.clearance_metric)
        here = footprint_clearance(track, q, np.array([h]), self.catalogue[config],
                                   p.clearance_metric)[0]
        d_fo = tracking_distance(here, p)
        side_ok = None
        if self.follow_side is not None:
            side_ok = np.zeros(len(ok), dtype=bool)
            for name in set(configs[ok]):
                fp = self.catalogue[name]
                sel = ok & (configs == name)
                lateral = lateral_of.get(name)
                if lateral is None:
                    lateral = nearest_point_side(track, cand.positions[sel],
                                                 cand.body_headings[sel], fp)
                lateral = lateral * cand.directions[sel]  # relative to the motion direction
                side_ok[sel] = side_filter(self.follow_side, lateral, fp)
        return select_following(d_ro, cand.turns, ok, d_fo, p.deadlock_angle_rad,
                                p.tracking_tie_m, side_ok)

    def _on_deadlock(self, q, cand, ok, config) -> str:
        """DL: rule 1 (return to a memory position) or Boundary Following."""
        p = self.params
        if self.mode == RM and self._return_deadlocks + 1 < p.memory_patience:
            self._return_deadlocks += 1
            self.detector.clear()
            return "DL_on_return"
        if self.mode == RM:
            if self.memory_target is not None:
                self.memory_target.abandoned = True
            self.memory_target = None
            self._start_following(q, cand, ok, config, Reason.MEMORY_ABANDONED)
            return Reason.MEMORY_ABANDONED.value
        # rule 1 applies once the gap is behind: back in the travelling shape (a reversal
        # while still squeezing through in the narrow shape is no dead end)
        entry = self.memory_table.return_target(q, p.memory_radius_m) if self.use_memory \
            and config == self.home else None
        if entry is not None:
            self.memory_target = entry
            self._return_deadlocks = 0
            self._arrival_wait = 0
            self._switch(RM, Reason.MEMORY_RETURN, q, config)
            return Reason.MEMORY_RETURN.value
        self._start_following(q, cand, ok, config, Reason.DEADLOCK)
        return Reason.DEADLOCK.value

    def _start_following(self, q, cand, ok, config, reason: Reason) -> None:
        p = self.params
        self._tracked = None  # seeded again from the point nearest q_{i-1}
        self.d_block = math.dist(q, self.goal)  # D_block at the deadlock position q_{i-1}
        if p.follow_side == "auto":
            bearing = math.atan2(self.goal[1] - q[1], self.goal[0] - q[0])
            self.follow_side = choose_side(wrap_angle(cand.headings - bearing), ok)
        else:
            self.follow_side = p.follow_side
        self._switch(BF, reason, q, config)

    def _on_reconfiguration(self, old: str, new: str, q) -> None:
        self.reconfigurations.append({"from": old, "to": new, "position": (float(q[0]),
                                      float(q[1])), "decision": self.decision_count})
        if new != self.home and old == self.home:
            if self.mode == BF:  # EV from Boundary Following
                self.mode = RG
                self.detector.clear()
            if self.use_memory and self.mode != RM:
                self.memory_table.store(MemoryEntry(
                    position=(float(q[0]), float(q[1])), code=self.catalogue[new].code,
                    configuration=new, from_configuration=old,
                    decision_index=self.decision_count))


class FixedShapePlanner(ShapeShiftingPlanner):
    """The same method locked to one configuration (the paper's Fig. 9(a) robot)."""

    name = "fixed"

    def __init__(self, catalogue, params=None, seed: int = 0, configuration: str | None = None):
        from planner.footprint import as_catalogue
        from planner.params import PlannerParams

        cat = as_catalogue(catalogue,
                           travelling=PlannerParams.from_mapping(params).travelling_configuration)
        configuration = cat.travelling if configuration is None else configuration
        super().__init__(cat, params, seed, use_memory=False,
                         allowed_configurations=[configuration])
        self.configuration_locked = configuration
