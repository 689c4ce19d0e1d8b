"""The shape-shifting planner: the state machine of the paper's Fig. 3 over the four states.

``ShapeShiftingPlanner`` is the full method; with ``use_memory=False`` it is the no-memory
variant; with ``allowed_configurations=[X]`` it is the paper's fixed-shape robot (Fig. 9(a)).
Each state's code lives in its own module, a mixin of the planner:
``state_reaching_goal`` (eqs. 1-7, the deadlock test), ``state_narrow_space`` (eq. 8, EV and
RE), ``state_boundary_following`` (III.C) and ``state_memory`` (III.D). One decision's shared
data is a :class:`planner.step.Step`; the planner's own record of the run (the driven path
with the shape at each point, the Boundary Following episode) is in ``planner.record``.

One decision, from the observation at q_{i-1}:
1. the executor's feedback; the path row; a memory return goes on along the path;
2. Boundary Following: loop closed on itself? leave (D_rG below D_block, way free)?
   goal reached? leave for a point the scan shows below D_block (TangentBug)?
3. a planned reconfiguration position reached: reconfigure there;
4. candidates x_i(k), eqs. (1)-(3), their shape (RE), D_k (eq. 4), narrow space (eq. 8, EV);
5. the choice: eq. (5) with the deadlock test (DL: rule 1 or Boundary Following; near the
   target, circling round it: a route through the scan), or the tracking rule (a dead
   end: rule 1 or the other side);
6. eq. (7) perturbation, safety kept; the reconfiguration is stored in the memory.
"""

from __future__ import annotations

import math

import numpy as np

from planner.base import Planner
from planner.boundary_following import DeadlockDetector
from planner.geometry import PointView, rectangle_signed_distance, wrap_angle
from planner.memory import MemoryEntry, MemoryTable
from planner.observation import Decision, Observation, PlannerState, Reason
from planner.reaching_goal import perturb
from planner.record import DrivenPath, FollowEpisode
from planner.scan import complete_scan
from planner.state_boundary_following import FOLLOW_TURN_RAD, BoundaryFollowingState
from planner.state_memory import MemoryState
from planner.state_narrow_space import NarrowSpaceState, ReconfigurationPlan
from planner.state_reaching_goal import ReachingGoalState
from planner.state_scan_route import DETOUR, ScanRouteState
from planner.step import Step

RG = PlannerState.REACHING_GOAL
NS = PlannerState.NARROW_SPACE
BF = PlannerState.BOUNDARY_FOLLOWING
RM = PlannerState.RECONFIGURATION_MEMORY

REACH_MARGIN_M = 0.5
"""Scan points farther than the planner's reach (the farthest a candidate, its shape, A_d or a
planned reconfiguration position can extend) plus this cannot change a decision, m."""

UNDER_BODY_M = 0.0
"""A scan point deeper than this inside the robot's current footprint lies under the body
(see :meth:`ShapeShiftingPlanner._not_under`), m. Zero: a chunk may lie under the body's
edge by a centimetre; a wall the body was pushed into by a centimetre or two (physics
allows up to 0.017 m) keeps its points beside those dropped, at clearance about 0, so
nothing moves into it."""


class ShapeShiftingPlanner(ReachingGoalState, NarrowSpaceState, BoundaryFollowingState,
                           ScanRouteState, MemoryState, Planner):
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
        self.path = DrivenPath()
        self.episode: FollowEpisode | None = None
        self.d_block: float | None = None
        self.follow_side: str | None = None
        self.memory_target: MemoryEntry | None = None
        self.reconfigurations: list[dict] = []
        self.state_counts = {s: 0 for s in PlannerState}
        self._last_motion: float | None = None
        self._goal_announced = False
        self._return_cursor = -1
        self._return_exact = False
        self._return_shortcut: tuple | None = None
        self._best_block = math.inf
        self._best_leave = math.inf  # the target distance of the last visible leave
        self._best_target_m = math.inf
        self._best_at = 0
        self._best_row = 0
        self._pending: dict | None = None
        self._failed: list[dict] = []
        self._plan: ReconfigurationPlan | None = None
        self._plan_cooldown = 0
        self._route: list | None = None
        self._route_plans = 0
        self._route_to_end = False
        self._route_replans = True
        self._retrace_row: int | None = None
        self._side_plans = 0
        self._side_route_m = math.inf
        self._gap_route = None
        self._route_hits = np.zeros((0, 2))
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
        self._reach_m = REACH_MARGIN_M + max(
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
        if self.mode in (RM, BF):
            return self.mode
        return NS if configuration != self.home else RG

    def _switch(self, mode: PlannerState, reason: Reason, q, configuration: str) -> None:
        self.mode = mode
        self.detector.clear()
        new = self._reported(configuration)
        if new != self.state or reason in (Reason.DEADLOCK, Reason.MEMORY_RETURN):
            self._record(new, reason.value, q)

    def _restart_progress(self, s: Step) -> None:
        """The stall test starts again from here (a new target or a new way to it)."""
        self._best_target_m = math.dist(s.q, s.target)
        self._best_at = self.decision_count
        self._best_row = s.row

    def _stay(self, s: Step, reason: str | None, unreachable: str | None = None) -> Decision:
        decision = Decision(
            target_xy=(float(s.q[0]), float(s.q[1])), configuration=s.config,
            state=self.state, heading_rad=s.heading, reason=reason,
            target_goal=(float(s.target[0]), float(s.target[1])), index=self.decision_count,
            unreachable=unreachable,
        )
        if s.cand is not None:
            decision.candidates, decision.admissible = s.cand.positions, s.ok
        self.state_counts[self.state] += 1
        self.decision_count += 1
        return decision

    def _unreachable(self, s: Step, why: str) -> Decision:
        """End the run: no route to the target exists as far as the method can tell."""
        self._record(self.state, Reason.UNREACHABLE.value, s.q)
        s.reasons.append(Reason.UNREACHABLE.value)
        return self._stay(s, ";".join(dict.fromkeys(s.reasons)), unreachable=why)

    # ------------------------------------------------------------------------------------
    def _begin(self, obs: Observation) -> Step:
        """The decision's :class:`Step`: the points that can matter, completed and sorted."""
        p = self.params
        if obs.configuration not in self.catalogue:
            raise ValueError(f"observation configuration {obs.configuration!r} is not in the "
                             f"catalogue ({', '.join(self.catalogue)})")
        q = obs.position
        raw = obs.obstacle_points
        if len(raw) and self._reach_m > 0:  # only points that can matter this decision
            d2 = np.square(raw[:, 0] - q[0]) + np.square(raw[:, 1] - q[1])
            raw = raw[d2 <= self._reach_m ** 2]
        raw = self._not_under(raw, q, obs.pose[2], obs.configuration)
        points = raw
        if len(points) > 1 and p.scan_link_m > 0:  # the surfaces between the beams
            points = complete_scan(points, q, p.scan_link_m, p.scan_fill_m)
        row = self.path.append(q, obs.pose[2], obs.configuration)
        return Step(obs, q, obs.pose[2], obs.configuration, raw, PointView(points, q),
                    np.asarray(self.goal, dtype=float), row, n_before=len(self.transitions))

    def _not_under(self, points: np.ndarray, q, heading: float, config: str) -> np.ndarray:
        """The points less those deeper than ``UNDER_BODY_M`` inside the robot's own
        footprint: where the body is, nothing solid is (physics keeps solids out to within
        a centimetre or two), so such a point lies under the body, lower than its ground
        clearance (a chunk between the tracks, seen once the steep beams reach it); kept,
        it made every motion, the way out included, inadmissible, and the robot stayed
        until the run ended "stuck". A planar world never puts a point there."""
        if not len(points):
            return points
        d = rectangle_signed_distance(points, np.asarray(q, dtype=float)[None, :2],
                                      np.array([heading]), self.catalogue[config])[0]
        return points[d >= -UNDER_BODY_M]

    def decide(self, obs: Observation) -> Decision:
        """One decision q_i from the observation at q_{i-1} (see the module docstring)."""
        s = self._begin(obs)
        self._feedback(s)
        if self._route is not None:
            decision = self._route_step(s)
            if decision is not None:
                return decision
        if self.mode == RM:
            decision = self._return_step(s)
            if decision is not None:
                return decision
        if self.mode == BF:
            closed = "loop_closed" if self.path.closes_loop(self.episode.first_row) else \
                "dithering" if self.path.dithers(self.episode.first_row,
                                                 self.params.stall_decisions) else \
                DETOUR if self._detour() else None
            if closed is not None:
                decision = self._side_done(s, closed)
                if decision is not None:
                    return decision
            elif self._may_leave(s):
                self.episode = None
                self._last_motion = None  # a new heading to G: its first move is no reversal
                self._restart_progress(s)
                self._switch(RG, Reason.ESCAPED, s.q, s.config)
        if math.dist(s.q, s.target) <= self.params.goal_tolerance_m:
            reason = None if self._goal_announced else Reason.GOAL_REACHED.value
            self._goal_announced = True
            return self._stay(s, reason)
        if self.mode == BF:
            left = self._visible_leave(s)
            if left is not None:
                return left
        planned = self._execute_plan(s)
        if planned is not None:
            return planned
        self._candidates(s)
        planned = self._plan_reconfiguration(s)
        if planned is not None:
            return planned
        choice, decision = self._choose(s)
        if decision is not None:
            return decision
        if choice is None:
            backed = self._back_off(s)
            if backed is not None:
                return backed
            route = self._start_route(s)  # hemmed in: a way out through the scan
            if route is not None:
                return route
            retraced = self._retrace(s)
            if retraced is not None:
                return retraced
            return self._stay(s, "no_admissible_candidate")
        new_config = str(s.configs[choice])
        change = new_config != s.config
        q_new, heading, d_new = perturb(s.points, s.q, s.heading, s.cand.positions[choice],
                                        self.catalogue[new_config], self.params, self.rng,
                                        self.catalogue[s.config] if change else None,
                                        self.catalogue.sweep(s.config, new_config)
                                        if change else None)  # eq. (7)
        return self._emit(s, q_new, heading, d_new, new_config)

    def _choose(self, s: Step) -> tuple[int | None, Decision | None]:
        """Step 5: the candidate, or a decision made on the way (a memory return). A deadlock
        (DL) applies rule 1 or starts Boundary Following; so does a robot hemmed in (no
        admissible candidate) that stalls or keeps coming back to the same pose. During
        Boundary Following a candidate is needed beyond +-phi (a dead end of the contour,
        the paper's deadlock test): rule 1, else the robot turns round, keeping its side."""
        if self.mode != BF:
            if self._near_target_stalled(s):
                route = self._start_route(s, to_end=True)  # the last metre, through the scan
                if route is not None:
                    return None, route
            choice = self._goal_choice(s)
            if choice is None and not self._hemmed_stalled(s):
                return None, None  # hemmed in: the step back, a route, the retrace
            if choice is not None and not self._is_deadlock(s, choice):
                return choice, None
            entry = self._rule1(s)
            if entry is not None:
                return None, self._start_return(s, entry)
            self._start_following(s, Reason.DEADLOCK)
            route = self._start_gap_route(s)
            if route is not None:
                return None, route
        choice = self._following_choice(s)
        if choice is not None:
            return choice, None
        if not s.ok.any():
            return None, None
        entry = self._rule1(s)
        if entry is not None:
            return None, self._start_return(s, entry)
        s.reasons.append("dead_end")
        choice = self._following_choice(s, limit_rad=math.pi)
        ep = self.episode
        if choice is not None and \
                abs(wrap_angle(s.cand.headings[choice] - ep.direction)) > FOLLOW_TURN_RAD:
            # turned round at the end of the contour: the following goes on back the way it
            # came, on the same side (see planner/README.md, "A dead end of the contour")
            ep.direction = float(wrap_angle(ep.direction + math.pi))
        return choice, None

    # ------------------------------------------------------------------------------------
    def _emit(self, s: Step, q_new, heading, d_new, new_config, motion=None,
              extra=None) -> Decision:
        """The decision moving to ``q_new`` in ``new_config`` (with the bookkeeping of a
        reconfiguration and of the state change)."""
        q, config = s.q, s.config
        self._retrace_row = None
        if new_config != config:
            self._on_reconfiguration(s, new_config)
            self._pending = {"from": config, "to": new_config, "position": (float(q[0]),
                             float(q[1])), "decision": self.decision_count, "mode": self.mode}
        else:
            self._pending = None
        new_state = self._reported(new_config)
        if new_state != self.state:
            why = Reason.ENVIRONMENTAL_VARIATION if new_state == NS else \
                Reason.RECONFIGURATION_END
            self._record(new_state, why.value, q)
        reasons = s.reasons + [t.reason for t in self.transitions[s.n_before:]]
        self._last_motion = math.atan2(q_new[1] - q[1], q_new[0] - q[0]) if motion is None \
            else motion
        if self.mode == BF and math.dist(q, q_new) > 1e-9:
            self._followed(self._last_motion)
        cand = s.cand
        info = {"step_m": cand.step_m if cand is not None else float(math.dist(q, q_new)),
                "mode": self.mode.value}
        info.update(extra or {})
        decision = Decision(
            target_xy=(float(q_new[0]), float(q_new[1])), configuration=new_config,
            state=self.state, heading_rad=float(heading),
            reason=";".join(dict.fromkeys(reasons)) if reasons else None,
            candidates=cand.positions if cand is not None else None,
            admissible=s.ok, clearance_m=float(d_new),
            target_goal=(float(s.target[0]), float(s.target[1])), index=self.decision_count,
            info=info,
        )
        if new_config != config:
            decision.info["reconfigured_from"] = config
        self.state_counts[self.state] += 1
        self.decision_count += 1
        return decision

    # -- executor feedback -----------------------------------------------------------------
    def _feedback(self, s: Step) -> None:
        """A reconfiguration the executor reports failed: block the same change near where it
        failed for a while, drop the memory row it stored and restore the state before it."""
        pend = self._pending
        self._pending = None
        if pend is None or s.obs.last_reconfiguration_ok is not False or \
                s.config == pend["to"]:
            return
        p = self.params
        self._failed.append({"to": pend["to"], "position": pend["position"],
                             "until": self.decision_count + int(p.failed_block_decisions)})
        self.memory_table.forget(pend["decision"])
        self._plan = None
        self.mode = pend["mode"]
        if self.mode == BF and self.episode is None:
            self.mode = RG
        if self.mode == RM:  # the way back did not work out: give the return up
            self.memory_table.mark_abandoned(self.memory_target)
            self.memory_target = None
            self.mode = RG
        new = self._reported(s.config)
        if new != self.state:
            self._record(new, Reason.RECONFIGURATION_FAILED.value, s.q)
        s.reasons.append(Reason.RECONFIGURATION_FAILED.value)

    def _blocked(self, q, new: str) -> bool:
        """Whether a change into ``new`` failed recently near ``q``."""
        if not self._failed:
            return False
        r = self.params.failed_block_radius_m
        self._failed = [f for f in self._failed if f["until"] > self.decision_count]
        return any(f["to"] == new and math.dist(q, f["position"]) < r for f in self._failed)

    def _on_reconfiguration(self, s: Step, new: str) -> None:
        old, q = s.config, s.q
        self.reconfigurations.append({"from": old, "to": new, "position": (float(q[0]),
                                      float(q[1])), "decision": self.decision_count})
        if new != self.home and old == self.home:
            if self.mode == BF:  # EV from Boundary Following
                self.mode = RG
                self.episode = None
                self.detector.clear()
            if self.use_memory and self.mode != RM:
                self.memory_table.store(MemoryEntry(
                    position=(float(q[0]), float(q[1])), code=self.catalogue[new].code,
                    configuration=new, from_configuration=old,
                    decision_index=self.decision_count, path_row=s.row))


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
