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
    tracking_distance,
)
from planner.geometry import footprint_clearance, wrap_angle
from planner.memory import MemoryEntry, MemoryTable
from planner.narrow_space import can_change_back, narrow_space_options
from planner.observation import Decision, Observation, PlannerState, Reason
from planner.reaching_goal import generate_candidates, goal_cost, motion_admissible, perturb

RG = PlannerState.REACHING_GOAL
NS = PlannerState.NARROW_SPACE
BF = PlannerState.BOUNDARY_FOLLOWING
RM = PlannerState.RECONFIGURATION_MEMORY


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
        self.reset((0.0, 0.0, 0.0), (0.0, 0.0), self.home)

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
        goal = self.goal
        reasons: list[str] = []
        n_before = len(self.transitions)

        # 1. memory arrival, escape, goal
        if self.mode == RM and self.memory_target is not None:
            entry = self.memory_target
            near = math.dist(q, entry.position) < p.memory_arrival_m
            if near and config == entry.from_configuration:
                entry.eta = 1  # rule 1
                self.memory_target = None
                self._switch(RG, Reason.MEMORY_TARGET_REACHED, q, config)
        if self.mode == BF and math.dist(q, goal) < self.d_block - p.exit_margin_m:
            self._switch(RG, Reason.ESCAPED, q, config)
        if self.mode != RM and math.dist(q, goal) <= p.goal_tolerance_m:
            reason = None if self._goal_announced else Reason.GOAL_REACHED.value
            self._goal_announced = True
            return self._stay(obs, reason, goal)

        target = np.asarray(self.memory_target.position) if self.mode == RM else goal

        # 2. candidates, eqs. (1)-(3)
        cand = generate_candidates(points, q, h, target, p, self.rng)

        # 3. shape for the candidates: change back to the travelling one when it fits
        shape = config
        changing_back = False
        if config != self.home and self.home in self.allowed:
            margin = p.change_back_margin_m
            if self.mode == RM and math.dist(q, target) < p.memory_arrival_m:
                margin = 0.0
            if can_change_back(points, q, h, self.catalogue[self.home], p, margin):
                shape, changing_back = self.home, True
        fp = self.catalogue[shape]

        # 4. admissibility (eq. 4) and the narrow-space constraint (eq. 8)
        clearance, ok = motion_admissible(points, q, h, cand.positions, cand.body_headings,
                                          cand.turns, fp, p,
                                          self.catalogue[config] if changing_back else None)
        configs = np.full(len(cand.positions), shape, dtype=object)
        banned = self.use_memory and self.memory_table.banned(q, p.memory_ban_radius_m)
        if len(self.allowed) > 1 and not banned:
            order = [n for n in self.catalogue.preference_order(exclude=shape)
                     if n in self.allowed]
            names, d_y = narrow_space_options(points, q, h, cand, fp, ok, self.catalogue,
                                              order, p, actual=config)
            narrow = names != ""
            if narrow.any():
                configs[narrow] = names[narrow]
                clearance = clearance.copy()
                clearance[narrow] = d_y[narrow]
                ok = ok | narrow

        # 5. the choice, with deadlock detection
        choice = self._choose(cand, clearance, ok, configs, target, points, q, h, config)
        if choice is not None and self.mode != BF and self._last_motion is not None:
            d_alpha = heading_change(cand.headings[choice], self._last_motion)
            if self.detector.would_deadlock(d_alpha):
                reasons.append(self._on_deadlock(q, cand, ok, config))
                target = np.asarray(self.memory_target.position) if self.mode == RM else goal
                choice = self._choose(cand, clearance, ok, configs, target, points, q, h,
                                      config)
            else:
                self.detector.push(d_alpha)
        if choice is None:
            decision = self._stay(obs, "no_admissible_candidate", target)
            decision.candidates = cand.positions
            decision.admissible = ok
            return decision

        # 6. eq. (7) and the reconfiguration bookkeeping
        new_config = str(configs[choice])
        q_new, heading, d_new = perturb(points, q, h, cand.positions[choice],
                                        self.catalogue[new_config], p, self.rng,
                                        self.catalogue[config] if new_config != config
                                        else None)
        if new_config != config:
            self._on_reconfiguration(config, new_config, q)
        new_state = self._reported(new_config)
        if new_state != self.state:
            why = Reason.ENVIRONMENTAL_VARIATION if new_state == NS else \
                Reason.RECONFIGURATION_END
            self._record(new_state, why.value, q)
        reasons.extend(t.reason for t in self.transitions[n_before:])
        self._last_motion = math.atan2(q_new[1] - q[1], q_new[0] - q[0])
        decision = Decision(
            target_xy=(float(q_new[0]), float(q_new[1])), configuration=new_config,
            state=self.state, heading_rad=float(heading),
            reason=";".join(dict.fromkeys(reasons)) if reasons else None,
            candidates=cand.positions, admissible=ok, clearance_m=d_new,
            target_goal=(float(target[0]), float(target[1])), index=self.decision_count,
            info={"step_m": cand.step_m, "mode": self.mode.value},
        )
        if new_config != config:
            decision.info["reconfigured_from"] = config
        self.state_counts[self.state] += 1
        self.decision_count += 1
        return decision

    # ------------------------------------------------------------------------------------
    def _choose(self, cand, clearance, ok, configs, target, points, q, h, config):
        if not ok.any():
            return None
        if self.mode != BF:
            cost = goal_cost(clearance, cand.positions, target, self.params)  # eq. (5)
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
                cost = goal_cost(clearance, cand.positions, target, p)
                return int(np.argmin(np.where(closer, cost, np.inf)))
        here = footprint_clearance(points, q, np.array([h]), self.catalogue[config],
                                   p.clearance_metric)[0]
        d_fo = tracking_distance(here, p)
        side_ok = None
        if self.follow_side is not None:
            side_ok = np.zeros(len(ok), dtype=bool)
            for name in set(configs[ok]):
                fp = self.catalogue[name]
                sel = ok & (configs == name)
                lateral = nearest_point_side(points, cand.positions[sel],
                                             cand.body_headings[sel], fp)
                lateral = lateral * cand.directions[sel]  # relative to the motion direction
                side_ok[sel] = side_filter(self.follow_side, lateral, fp)
        return select_following(clearance, cand.turns, ok, d_fo, p.deadlock_angle_rad,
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
        entry = self.memory_table.return_target(q, p.memory_radius_m) if self.use_memory \
            else None
        if entry is not None:
            self.memory_target = entry
            self._return_deadlocks = 0
            self._switch(RM, Reason.MEMORY_RETURN, q, config)
            return Reason.MEMORY_RETURN.value
        self._start_following(q, cand, ok, config, Reason.DEADLOCK)
        return Reason.DEADLOCK.value

    def _start_following(self, q, cand, ok, config, reason: Reason) -> None:
        p = self.params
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
