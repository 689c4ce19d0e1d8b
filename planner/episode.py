"""One sense-plan-act loop for every engine, with one set of stop rules and one result type.

An *engine* is the world the robot lives in: the planner's kinematic planar world
(:class:`planner.planar_world.PlanarEngine`) or PyBullet physics
(``amoeba_bullet.engines.BulletEngine``). Both offer the planner the same
:class:`~planner.observation.Observation` and execute its
:class:`~planner.observation.Decision`; :class:`Episode` runs the loop between them::

    pose, points = engine.pose(), engine.sense(rng)          # sense
    decision = planner.decide(Observation(...))             # plan
    outcome = engine.act(decision, configuration, ...)      # act
    -> StepRecord; stop rules; trajectory rows -> EpisodeResult

The result's :meth:`EpisodeResult.to_dict` is what ``result.json`` holds.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from planner.observation import Decision, Observation, PlannerState, Reason

STATUSES = ("reached", "timeout", "stuck", "tipped_over", "unreachable", "physics_error")
"""How an episode ends: the goal within the tolerance; a budget spent; no progress over
``stuck_decisions``; the robot tipped over (physics only); the planner said no route exists;
the physics broke (a non-finite pose; the run stops at once, physics only)."""

ARRIVAL_SLACK_M = 0.05
"""Added to the planner's ``goal_tolerance_m`` when the loop tests arrival, m: the drive
controller in physics stops within a few centimetres of each q_i, so a goal exactly at the
tolerance would otherwise be missed by that much. The same rule holds in both engines."""

STUCK_MOVE_M = 0.01
"""A decision that moves the robot less than this makes no progress, m."""

STUCK_DECISIONS = 40
"""Decisions in a row without progress after which a run ends ``stuck``."""


class Engine(Protocol):
    """What the loop needs of a world (see the module docstring).

    ``contacts_with_scene`` counts contacts with obstacles (physics) or stopped collisions
    (planar). ``on_tick`` holds callables the engine calls while it executes a decision
    (physics: at every control update), so the loop can record the trajectory in between.
    ``physics_error`` is None, or why the physics cannot go on (the loop then stops);
    ``sanity()`` gives the physics figures of ``result.json`` (None where not measured).
    An engine whose scanner's beams are tilted may also have ``scan_heights()``: (the
    heights of the last ``sense()``'s points (N,) m, the sensor's height m), or None; the
    loop passes them on in the :class:`~planner.observation.Observation`.
    """

    name: str
    contacts_with_scene: int
    on_tick: list
    physics_error: str | None

    def reset(self) -> None: ...
    def pose(self) -> tuple[float, float, float]: ...
    def time_s(self) -> float: ...
    def sense(self, rng: np.random.Generator | None) -> np.ndarray: ...
    def act(self, decision: Decision, configuration: str) -> Outcome: ...
    def joint_angles(self, configuration: str) -> np.ndarray: ...
    def tipped_over(self) -> bool: ...
    def true_clearance(self, decision: Decision) -> float | None: ...
    def sanity(self) -> dict: ...
    def close(self) -> None: ...


@dataclass
class Outcome:
    """What executing one decision did: the configuration the robot is in afterwards, and
    the reconfiguration attempted (None when none was), as ``result.json`` records it
    (without the decision index and position, which the loop adds)."""

    configuration: str
    reconfiguration: dict | None = None
    """from, to, reached, duration_s, max_joint_error_rad, reason, ok."""

    @property
    def reconfiguration_ok(self) -> bool | None:
        return None if self.reconfiguration is None else bool(self.reconfiguration["ok"])


@dataclass(frozen=True)
class StopRules:
    """When an episode ends (besides the planner's ``unreachable``).

    Attributes:
        goal_tolerance_m: reached when the reference point is this near the goal plus
            :data:`ARRIVAL_SLACK_M`, m.
        max_decisions: decision budget. max_time_s: simulated time budget, s.
        stuck_decisions: decisions in a row that move the robot less than
            :data:`STUCK_MOVE_M` before the run ends ``stuck``.
    """

    goal_tolerance_m: float
    max_decisions: int = 600
    max_time_s: float = math.inf
    stuck_decisions: int = STUCK_DECISIONS


@dataclass
class StepRecord:
    """One sense-plan-act cycle."""

    index: int
    time_s: float
    pose: tuple[float, float, float]
    configuration: str
    state: str
    target_xy: tuple[float, float]
    reason: str | None
    n_points: int
    reconfiguration: dict | None = None
    moved_m: float = 0.0
    clearance_m: float = math.inf
    distance_to_goal_m: float = math.nan
    candidates: np.ndarray | None = None
    decided_configuration: str | None = None
    decision: Decision | None = None


@dataclass
class EpisodeResult:
    """What happened in one episode. :meth:`to_dict` gives the fields of ``result.json``;
    the arrays after them (one entry per trajectory row or per decision) are for analysis
    and figures and are not written there.

    ``reconfigurations`` and ``deadlocks`` are lists of dicts (where, from, to, ...);
    :attr:`reconfiguration_count` counts the changes of shape that happened.
    ``min_clearance_m`` is the smallest clearance the planner measured at the positions it
    drove to (rounded to 0.1 mm; ``min_planner_clearance_m`` unrounded, inf when the robot
    never moved); ``min_true_clearance_m`` the engine's own measure there (planar engine), or
    None where the engine has none.
    """

    status: str
    planner: str
    engine: str
    seed: int
    scene: str
    params: dict
    start: list
    goal: list
    path_length_m: float
    straight_line_m: float
    oracle_length_m: float | None
    decisions: int
    sim_time_s: float
    wall_time_s: float
    reconfigurations: list
    deadlocks: list
    boundary_following_decisions: int
    memory_returns: int
    min_clearance_m: float | None
    contacts_with_scene: int
    final_distance_m: float
    state_counts: dict
    final_configuration: str
    unreachable_reason: str | None = None
    oracle_length_in_start_shape_m: float | None = None
    physics_error: str | None = None
    max_penetration_m: float | None = None
    max_tilt_deg: float | None = None
    nan_pose: bool = False
    # -- not in result.json --------------------------------------------------------------
    path: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)), repr=False)
    headings: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    configurations: list = field(default_factory=list, repr=False)
    states: list = field(default_factory=list, repr=False)
    targets: list = field(default_factory=list, repr=False)
    transitions: list = field(default_factory=list, repr=False)
    memory: list = field(default_factory=list, repr=False)
    goal_distance: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    min_true_clearance_m: float | None = None
    min_planner_clearance_m: float = math.inf
    decision_list: list = field(default_factory=list, repr=False)

    JSON_FIELDS = (
        "status", "planner", "engine", "seed", "scene", "params", "start", "goal",
        "path_length_m", "straight_line_m", "oracle_length_m", "decisions", "sim_time_s",
        "wall_time_s", "reconfigurations", "deadlocks", "boundary_following_decisions",
        "memory_returns", "min_clearance_m", "contacts_with_scene", "final_distance_m",
        "state_counts", "final_configuration", "unreachable_reason",
        "oracle_length_in_start_shape_m", "physics_error",
        "max_penetration_m", "max_tilt_deg", "nan_pose",
    )

    def to_dict(self) -> dict:
        """The fields of ``result.json``, in their order."""
        return {k: getattr(self, k) for k in self.JSON_FIELDS}

    @property
    def reconfiguration_count(self) -> int:
        """Changes of shape that happened (attempts that failed are not counted)."""
        return sum(1 for r in self.reconfigurations if r.get("ok"))

    @property
    def deadlock_count(self) -> int:
        return len(self.deadlocks)



def _round_or_none(value: float, digits: int = 4) -> float | None:
    return None if not math.isfinite(value) else round(value, digits)


class Episode:
    """The loop of one planner in one engine (see the module docstring).

    Args:
        engine: the world (:class:`Engine`), already reset to the start.
        planner: any object with ``reset(start_pose, goal_xy, configuration)`` and
            ``decide(observation) -> Decision``; :meth:`__init__` calls ``reset``.
        start: start pose (x, y, yaw). goal: (x, y). configuration: the start shape.
        rules: the stop rules. noise_rng: the Generator for scanner noise (None: no noise).
        labels: planner, engine, seed, scene and params as the result names them.
        trajectory_every: in physics, a trajectory row every this many engine ticks.
    """

    def __init__(self, engine, planner, start, goal, configuration: str, rules: StopRules,
                 noise_rng: np.random.Generator | None = None, labels: dict | None = None,
                 trajectory_every: int = 6) -> None:
        self.engine, self.planner, self.rules = engine, planner, rules
        self.start = tuple(float(v) for v in start)
        self.goal = (float(goal[0]), float(goal[1]))
        self.configuration = configuration
        self.noise_rng = noise_rng
        self.labels = dict(labels or {})
        self.decisions: list[StepRecord] = []
        self.reconfigurations: list[dict] = []
        self.trajectory: list[dict] = []
        self.status: str | None = None
        self.unreachable_reason: str | None = None
        self.min_clearance_m = math.inf
        self.min_true_clearance_m = math.inf
        self._last_ok: bool | None = None
        self._still = 0
        self._ticks = 0
        self._every = int(trajectory_every)
        self._wall0 = time.perf_counter()
        planner.reset(self.start, self.goal, configuration)
        engine.on_tick.append(self._on_tick)
        self._record_row()
        self._check_arrival()

    # -- the loop --------------------------------------------------------------------------
    def done(self) -> bool:
        return self.status is not None

    def step(self) -> StepRecord:
        """One sense-plan-act cycle; sets :attr:`status` when the run ends."""
        if self.status is not None:
            raise RuntimeError(f"the run has ended ({self.status})")
        engine = self.engine
        pose = engine.pose()
        pts = engine.sense(self.noise_rng)
        heights = getattr(engine, "scan_heights", None)
        heights = heights() if heights is not None else None
        obs = Observation(pose, self.configuration, pts, self.goal, engine.time_s(),
                          self._last_ok, *(heights or (None, None)))
        dec = self.planner.decide(obs)
        rec = StepRecord(len(self.decisions), engine.time_s(), pose, self.configuration,
                         getattr(dec.state, "value", str(dec.state)),
                         tuple(map(float, dec.target_xy)), dec.reason, len(pts),
                         clearance_m=float(dec.clearance_m), candidates=dec.candidates,
                         decided_configuration=dec.configuration, decision=dec)
        self.decisions.append(rec)
        if dec.unreachable:
            self.status, self.unreachable_reason = "unreachable", str(dec.unreachable)
            rec.distance_to_goal_m = math.dist(pose[:2], self.goal)
            self._record_row()
            return rec
        if math.dist(dec.target_xy, pose[:2]) > 1e-6:
            if math.isfinite(dec.clearance_m):
                self.min_clearance_m = min(self.min_clearance_m, float(dec.clearance_m))
            true = engine.true_clearance(dec)
            if true is not None:
                self.min_true_clearance_m = min(self.min_true_clearance_m, true)
        out = engine.act(dec, self.configuration)
        if out.reconfiguration is not None:
            entry = {"decision": rec.index, "xy": [round(pose[0], 4), round(pose[1], 4)],
                     **out.reconfiguration}
            entry["from"] = self.configuration  # the loop's record, whatever the engine says
            self.reconfigurations.append(entry)
            rec.reconfiguration = entry
        self._last_ok = out.reconfiguration_ok
        self.configuration = out.configuration
        if engine.physics_error:
            self.status = "physics_error"  # the pose is not finite: nothing more to record
            return rec
        new_pose = engine.pose()
        rec.moved_m = math.dist(new_pose[:2], pose[:2])
        rec.distance_to_goal_m = math.dist(new_pose[:2], self.goal)
        self._record_row()
        self._still = self._still + 1 if rec.moved_m < STUCK_MOVE_M else 0
        self._check_end(rec)
        return rec

    def run(self, on_step=None) -> EpisodeResult:
        """Step until the run ends (``on_step(record)`` after each step); the result."""
        while not self.done():
            rec = self.step()
            if on_step is not None:
                on_step(rec)
        return self.result()

    def _arrived(self, distance_m: float) -> bool:
        return distance_m <= self.rules.goal_tolerance_m + ARRIVAL_SLACK_M

    def _check_arrival(self) -> None:
        if self._arrived(math.dist(self.engine.pose()[:2], self.goal)):
            self.status = "reached"

    def _check_end(self, rec: StepRecord) -> None:
        rules = self.rules
        if self._arrived(rec.distance_to_goal_m):
            self.status = "reached"
        elif self.engine.tipped_over():
            self.status = "tipped_over"
        elif self.engine.time_s() >= rules.max_time_s or len(self.decisions) >= \
                rules.max_decisions:
            self.status = "timeout"
        elif self._still >= rules.stuck_decisions:
            self.status = "stuck"

    # -- the record ------------------------------------------------------------------------
    def _on_tick(self, _engine=None) -> None:
        self._ticks += 1
        if self._ticks % self._every == 0:
            self._record_row()

    def _record_row(self) -> None:
        x, y, yaw = self.engine.pose()
        q = self.engine.joint_angles(self.configuration)
        state = self.decisions[-1].state if self.decisions else \
            PlannerState.REACHING_GOAL.value
        self.trajectory.append({
            "time_s": round(self.engine.time_s(), 4), "x": round(x, 5), "y": round(y, 5),
            "yaw": round(yaw, 5), "configuration": self.configuration, "state": state,
            **{f"q_{i}": round(float(v), 5) for i, v in enumerate(q)},
        })

    def path_xy(self) -> np.ndarray:
        """The trajectory's positions, (M, 2) m."""
        return np.array([[r["x"], r["y"]] for r in self.trajectory]).reshape(-1, 2)

    def result(self, oracle_length_m: float | None = None) -> EpisodeResult:
        """The record so far (status ``running`` before the end)."""
        xy = self.path_xy()
        length = float(np.hypot(*np.diff(xy, axis=0).T).sum()) if len(xy) > 1 else 0.0
        transitions = list(getattr(self.planner, "transitions", []))
        deadlocks = [
            {"decision": t.decision_index, "xy": [round(t.position[0], 4),
                                                  round(t.position[1], 4)],
             "D_block": round(math.dist(t.position, self.goal), 4)}
            for t in transitions if t.reason == Reason.DEADLOCK.value
        ]
        states = [r.state for r in self.decisions]
        counts: dict[str, int] = {}
        for s in states:
            counts[s] = counts.get(s, 0) + 1
        x, y = xy[-1]  # the last recorded pose (finite even after a physics error)
        memory = getattr(self.planner, "memory", None)
        lab = self.labels
        return EpisodeResult(
            status=self.status or "running",
            planner=lab.get("planner", getattr(self.planner, "name", "planner")),
            engine=lab.get("engine", getattr(self.engine, "name", "engine")),
            seed=lab.get("seed", 0),
            scene=lab.get("scene", ""),
            params=lab.get("params", {}),
            start=[round(v, 4) for v in self.start],
            goal=[round(v, 4) for v in self.goal],
            path_length_m=round(length, 4),
            straight_line_m=round(math.dist(self.start[:2], self.goal), 4),
            oracle_length_m=oracle_length_m,
            decisions=len(self.decisions),
            sim_time_s=round(self.engine.time_s(), 3),
            wall_time_s=round(time.perf_counter() - self._wall0, 3),
            reconfigurations=self.reconfigurations,
            deadlocks=deadlocks,
            boundary_following_decisions=counts.get(
                PlannerState.BOUNDARY_FOLLOWING.value, 0),
            memory_returns=sum(1 for t in transitions
                               if t.reason == Reason.MEMORY_RETURN.value),
            min_clearance_m=_round_or_none(self.min_clearance_m),
            contacts_with_scene=int(self.engine.contacts_with_scene),
            final_distance_m=round(math.dist((x, y), self.goal), 4),
            state_counts=counts,
            final_configuration=self.configuration,
            unreachable_reason=self.unreachable_reason,
            physics_error=self.engine.physics_error,
            **self.engine.sanity(),
            path=xy,
            headings=np.array([r["yaw"] for r in self.trajectory]),
            configurations=[r["configuration"] for r in self.trajectory],
            states=states,
            targets=[r.decision.target_goal for r in self.decisions],
            transitions=transitions,
            memory=memory.as_rows() if memory is not None else [],
            goal_distance=np.hypot(xy[:, 0] - self.goal[0], xy[:, 1] - self.goal[1]),
            min_true_clearance_m=None if not math.isfinite(self.min_true_clearance_m)
            else self.min_true_clearance_m,
            min_planner_clearance_m=self.min_clearance_m,
            decision_list=[r.decision for r in self.decisions],
        )
