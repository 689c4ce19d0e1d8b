"""What a planner sees (:class:`Observation`) and what it answers (:class:`Decision`).

Both worlds (the planar one here and the PyBullet one) build the same Observation, so one
planner object runs in either.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field

import numpy as np


class PlannerState(str, enum.Enum):  # noqa: UP042 (StrEnum needs Python 3.11)
    """The four states of the paper's Fig. 3 (string values are stable names)."""

    REACHING_GOAL = "reaching_goal"
    """Reaching The Goal (III.A): entered first; eqs. (1)-(7)."""
    NARROW_SPACE = "narrow_space"
    """Accessibility to Narrow Space (III.B): the robot is in a non-travelling shape."""
    BOUNDARY_FOLLOWING = "boundary_following"
    """Boundary Following (III.C): after a deadlock, until D_rG < D_block."""
    RECONFIGURATION_MEMORY = "reconfiguration_memory"
    """Reconfiguration Memory (III.D): heading back to a stored reconfiguration position."""


class Reason(str, enum.Enum):  # noqa: UP042
    """Why a state changed (the labels of Fig. 3 plus the memory events)."""

    DEADLOCK = "DL"
    ENVIRONMENTAL_VARIATION = "EV"
    RECONFIGURATION_END = "RE"
    ESCAPED = "D_rG<D_block"
    MEMORY_RETURN = "memory_return"
    MEMORY_TARGET_REACHED = "memory_target_reached"
    MEMORY_ABANDONED = "memory_abandoned"
    GOAL_REACHED = "goal_reached"
    RECONFIGURATION_FAILED = "reconfiguration_failed"
    """The executor reported the requested reconfiguration failed (the robot kept its shape)."""
    UNREACHABLE = "unreachable"
    """The planner concluded that no route to the goal exists (see Decision.unreachable)."""


@dataclass(frozen=True)
class Observation:
    """One sense step.

    Attributes:
        pose: robot reference point and heading in the world frame, (x m, y m, yaw rad).
        configuration: name of the configuration the robot is in.
        obstacle_points: detected obstacle points p_j in the world frame, shape (N, 2), m.
            Rows with a non-finite coordinate (NaN or inf, e.g. a beam without a return) are
            dropped silently: the stored array holds only the finite points, so it can be
            shorter than the one given.
        goal: the goal G in the world frame, (x, y) m; it must be the goal given to the
            planner's ``reset()`` (``decide()`` refuses another one).
        time_s: time of the scan, s.
        last_reconfiguration_ok: whether the last requested reconfiguration succeeded (None
            when none was requested).
        point_heights_m: the height above the floor of each obstacle point's hit, shape
            (N,) m, with ``sensor_height_m`` the scanner's: given by a scanner whose beams
            are tilted (their projections to the floor do not sweep the whole body band),
            so that a map knows which cells a beam really saw free. None (a planar
            scanner, whose beams sweep the band) for both, or both given. Rows dropped
            from ``obstacle_points`` are dropped here too.
        sensor_height_m: the scanner's height above the floor, m (see above).
    """

    pose: tuple[float, float, float]
    configuration: str
    obstacle_points: np.ndarray
    goal: tuple[float, float]
    time_s: float = 0.0
    last_reconfiguration_ok: bool | None = None
    point_heights_m: np.ndarray | None = None
    sensor_height_m: float | None = None

    def __post_init__(self) -> None:
        pose = tuple(float(v) for v in self.pose)
        if len(pose) != 3 or not all(math.isfinite(v) for v in pose):
            raise ValueError(f"pose must be three finite numbers (x, y, yaw), got {self.pose!r}")
        goal = tuple(float(v) for v in self.goal)
        if len(goal) != 2 or not all(math.isfinite(v) for v in goal):
            raise ValueError(f"goal must be two finite numbers (x, y), got {self.goal!r}")
        pts = np.asarray(self.obstacle_points, dtype=float)
        if pts.size == 0:
            pts = np.zeros((0, 2))
        if pts.ndim != 2 or pts.shape[1] != 2:
            raise ValueError(f"obstacle_points must have shape (N, 2), got {pts.shape}")
        heights = self.point_heights_m
        if (heights is None) != (self.sensor_height_m is None):
            raise ValueError("point_heights_m and sensor_height_m: give both or neither")
        if heights is not None:
            heights = np.asarray(heights, dtype=float).reshape(-1)
            if len(heights) != len(pts):
                raise ValueError(f"point_heights_m must hold one height per obstacle point "
                                 f"({len(pts)}), got {len(heights)}")
            if not math.isfinite(float(self.sensor_height_m)):
                raise ValueError(f"sensor_height_m must be finite, got "
                                 f"{self.sensor_height_m!r}")
            object.__setattr__(self, "sensor_height_m", float(self.sensor_height_m))
        finite = np.isfinite(pts).all(axis=1)
        if heights is not None:
            finite &= np.isfinite(heights)
        if finite.all():
            pts = pts.copy()
            heights = None if heights is None else heights.copy()
        else:
            pts = pts[finite]
            heights = None if heights is None else heights[finite]
        object.__setattr__(self, "point_heights_m", heights)
        object.__setattr__(self, "pose", pose)
        object.__setattr__(self, "goal", goal)
        object.__setattr__(self, "obstacle_points", pts)

    @property
    def position(self) -> np.ndarray:
        """Reference point (x, y), m, shape (2,)."""
        return np.array(self.pose[:2])


@dataclass
class Decision:
    """One planner answer.

    Attributes:
        target_xy: next position q_i of the reference point, (x, y) m.
        configuration: configuration to be in while moving there (differs from the
            observation's configuration when a reconfiguration is requested; it is made in
            place at the current position, before turning).
        state: planner state after this decision.
        heading_rad: heading while moving, rad (the motion direction; the current heading
            when the robot stays).
        reason: why the state changed at this decision, else None.
        candidates: candidate positions x_i(k) considered, shape (c3, 2), m (for drawing).
        admissible: mask of candidates that survived, shape (c3,).
        clearance_m: clearance D_k of the decided position in the decided configuration, m.
        target_goal: the goal the planner steered to (G, or a memory position P_mi).
        index: decision number since reset, starting at 0.
        unreachable: set (to a one-line reason) when the planner concludes that the goal
            cannot be reached, e.g. the followed boundary closed on itself; the loop then
            ends the run with status ``unreachable`` and this reason, and does not execute
            the decision's motion.
    """

    target_xy: tuple[float, float]
    configuration: str
    state: PlannerState
    heading_rad: float = 0.0
    reason: str | None = None
    candidates: np.ndarray | None = None
    admissible: np.ndarray | None = None
    clearance_m: float = math.inf
    target_goal: tuple[float, float] | None = None
    index: int = 0
    info: dict = field(default_factory=dict)
    unreachable: str | None = None

    @property
    def reconfigures_from(self) -> str | None:
        """Set by the planner to the previous configuration when this decision changes it."""
        return self.info.get("reconfigured_from")


@dataclass(frozen=True)
class Transition:
    """One recorded state change: from, to, reason, where, at which decision."""

    from_state: PlannerState
    to_state: PlannerState
    reason: str
    position: tuple[float, float]
    decision_index: int
