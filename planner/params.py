"""The planner's parameters: every symbol of the paper plus the choices it leaves open.

One frozen dataclass, :class:`PlannerParams`. Field names are readable and carry their unit;
the paper's symbols are accepted as aliases by :meth:`PlannerParams.from_mapping`.
``planner/README.md`` has the table (symbol, field, default, unit, meaning, paper section).
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any

from planner.checks import is_int

CLEARANCE_METRICS = ("euclidean", "ray")
FOLLOW_SIDES = ("auto", "left", "right")


@dataclass(frozen=True)
class PlannerParams:
    """Parameters of the shape-shifting planner (units in the names; angles in degrees).

    The paper's symbols (section III) map to fields as follows: c1 ``step_gain`` (eq. 2),
    c2 ``step_disturbance`` (eq. 2), c3 ``candidate_count`` (eqs. 1-2), c4
    ``heading_disturbance_divisor`` (eq. 2), K ``distance_factor_m`` (eq. 5), d_s
    ``safe_distance_m`` (eq. 4), phi ``deadlock_angle_deg`` (III.C), D_fo
    ``tracking_distance_m`` (III.C), xi ``tracking_tolerance_m`` (III.C), l
    ``memory_radius_m`` (III.D), delta ``memory_arrival_m`` (III.D).

    Types: every ``float`` field takes a real number (int or float; not a bool, not a
    string) and every ``int`` field (the counts: ``candidate_count``,
    ``perturbation_retries``, ``failed_block_decisions``, ``deadlock_reversals``,
    ``deadlock_window``, ``stall_decisions``) an integer; a float with an integral value
    such as ``2.0`` (what a JSON or YAML file may give) is accepted for a count and stored as
    the int ``2``, while ``2.5`` is refused. The flags take True or False, the names a
    string. Anything else raises a one-line ``ValueError``.
    """

    # --- Reaching The Goal, eqs. (1)-(7) -------------------------------------------------
    step_gain: float = 0.5
    """c1: basic step length as a fraction of the nearest obstacle distance (eq. 2), 1."""
    step_disturbance: float = 0.1
    """c2: relative disturbance of the step length (eq. 2), 1."""
    candidate_count: int = 16
    """c3: number of candidate positions per decision (eqs. 1-2)."""
    heading_disturbance_divisor: float = 16.0
    """c4: candidate headings are disturbed by up to pi / c4 rad (eq. 2), 1."""
    distance_factor_m: float = 1.0
    """K: weight of the obstacle term K / (1 + D_k^2) in the cost (eq. 5), m."""
    safe_distance_m: float = 0.10
    """d_s: a candidate whose clearance D_k = d_Xk(1) is <= d_s is abolished (eq. 4), m."""
    perturbation_m: float = 0.10
    """Scale of the eq. (7) offset (rand - 1/2) per axis, m; 0 disables it."""
    perturbation_retries: int = 3
    """Times the eq. (7) offset is halved when it would break d_s before it is dropped."""
    max_step_m: float = 1.5
    """Step length used when no obstacle point is in range, and upper bound of lambda, m."""
    min_step_m: float = 0.05
    """Lower bound of lambda (keeps the robot moving when an obstacle touches d_s), m."""
    clearance_metric: str = "euclidean"
    """How d_Xk(j) is measured: "euclidean" (point to rectangle) or "ray" (eq. 4 literally)."""
    sweep_tolerance_m: float = 0.02
    """Largest footprint displacement between two checked poses of an in-place turn, m."""
    goal_tolerance_m: float = 0.20
    """The goal counts as reached within this distance of the reference point, m."""
    turn_clearance_m: float = 0.06
    """Clearance every in-place turn keeps from every point (turning in place drifts by a
    few cm in physics, and the long shapes pivot about their wheel centroid), m."""
    turn_weight_m_per_rad: float = 0.05
    """Added to the eq. (5) cost per radian of in-place turn: of candidates with close costs
    the one needing less turning wins, m/rad (0 = the paper's cost)."""
    backoff_step_m: float = 0.25
    """With no admissible candidate, the robot tries a step of this length backwards (then
    forwards) along its axis instead of standing still, m (0 disables it)."""

    # --- Accessibility to Narrow Space, eq. (8) -------------------------------------------
    narrow_side_margin_m: float = 0.10
    """A side counts as blocked when d_XLk(1) (or d_XRk(1)) < d_s + this, m (0 = the paper's
    literal d_s; a margin lets a slightly skewed approach to a gap count as narrow)."""
    change_back_margin_m: float = 0.05
    """Change back to the travelling shape once it has clearance >= d_s + this, m."""
    travelling_configuration: str | None = None
    """Name of the travelling configuration (preferred whenever it fits); None keeps the
    catalogue's own (``T`` for the robot's and the example catalogue)."""
    reconfiguration_search_m: float = 2.5
    """When a shape Y fits a gap ahead but the reconfiguration's sweep envelope has no room
    at the current pose, a reconfiguration position up to this far back along the line to
    the gap is looked for (the sweep there clear by d_s); 0 disables it, m."""
    scan_link_m: float = 0.3
    """Scan completion (``planner.scan``): angularly adjacent scan points closer than this are
    one surface, joined by a segment; a point whose neighbour is not on its surface is an
    occluding edge, extended up to the next beam. Must stay below the narrowest passage
    (narrowest width + 2 d_s); 0 disables the completion, m."""
    scan_fill_m: float = 0.04
    """Spacing of the points filling those segments and extensions (the distance error it
    leaves is at most scan_fill_m^2 / (8 d), 2 mm at d = d_s), m."""
    gap_probes: bool = True
    """Besides the c3 candidates, probe just inside gaps ahead that only the narrow shape
    fits (found on a 2-degree fan of corridors around the target bearing), so a gap lying
    between two sampled headings is not missed."""
    passage_probes: bool = True
    """Besides the c3 candidates, one candidate a step along the middle of each opening round
    the robot that its current shape's corridor (width + 2 d_s) passes, such as a doorway a
    few centimetres wider than the robot (``narrow_space.passage_probes``)."""
    failed_block_radius_m: float = 0.5
    """After a reconfiguration reported failed by the executor, the same change is not
    requested again within this distance of where it failed, m."""
    failed_block_decisions: int = 15
    """... for this many decisions."""

    # --- Boundary Following, III.C ---------------------------------------------------------
    deadlock_angle_deg: float = 100.0
    """phi: a heading change >= phi between successive steps counts as a reversal, deg."""
    deadlock_reversals: int = 1
    """Reversals within ``deadlock_window`` decisions that declare a deadlock (DL)."""
    deadlock_window: int = 6
    """Window, in decisions, over which reversals are counted."""
    deadlock_goal_radius_m: float = 1.0
    """Within this of the current target (G or P_mi) a reversal is no deadlock: close to the
    target the bearing to it swings round legitimately, m (0 = the paper's literal test)."""
    tracking_distance_m: float = 0.40
    """D_fo: normal tracking distance to the followed boundary, m."""
    tracking_tolerance_m: float = 0.10
    """xi: the tracking distance is kept while it stays within D_fo +- xi, m."""
    tracking_tie_m: float = 0.02
    """Candidates whose |d_ro - d_fo| differ by less than this are ties (smaller turn wins), m."""
    follow_side: str = "auto"
    """Which side the boundary is kept on: "auto" (side of the free direction nearest the
    goal at the deadlock), "left" or "right"."""
    exit_margin_m: float = 0.3
    """Boundary following ends when D_rG < D_block - this (D_block: the smallest of the run
    towards this target), so every leave is progress and following cannot cycle, m."""
    leave_lookahead_m: float = 1.0
    """... and a straight step of this length towards the target (or the whole way when it
    is nearer) is admissible in the scan: the robot leaves only where it can go on, m."""
    follow_one_boundary: bool = True
    """Boundary Following tracks one boundary where it is: d_ro is measured only against the
    scan points on the followed side of the robot's motion line (or straight ahead and
    behind within the body's half width), so the robot keeps D_fo from the wall it follows,
    not from another obstacle or the other side of the room."""
    visible_leave: bool = True
    """Boundary Following is also left for a point the scan shows below the leave threshold,
    reached by a straight drive of up to 4 m with a free step towards the target from it
    (TangentBug's leave); False: only the robot's own position below it counts (the
    paper)."""
    stall_decisions: int = 60
    """A deadlock is also declared when the robot has come no closer to its target (by 0.1
    m) for this many decisions outside Boundary Following (it circles without reversing)."""

    # --- Reconfiguration Memory, III.D -----------------------------------------------------
    memory_radius_m: float = 5.0
    """l: a deadlock within l of a stored reconfiguration position P_mi returns there, m."""
    memory_arrival_m: float = 0.5
    """delta: the memory target counts as reached within delta, m."""
    memory_ban_radius_m: float = 2.0
    """After a return (eta = 1) no reconfiguration is made within this of P_mi (a route
    through the scan changes shape there unless it drives back into the passage the return
    came out of), m."""

    # --- aliases --------------------------------------------------------------------------
    ALIASES = {
        "c1": "step_gain",
        "c2": "step_disturbance",
        "c3": "candidate_count",
        "c4": "heading_disturbance_divisor",
        "K": "distance_factor_m",
        "d_s": "safe_distance_m",
        "phi_deg": "deadlock_angle_deg",
        "phi": "deadlock_angle_deg",
        "D_fo": "tracking_distance_m",
        "xi": "tracking_tolerance_m",
        "l": "memory_radius_m",
        "delta": "memory_arrival_m",
    }

    def __post_init__(self) -> None:
        for name in _INT_FIELDS:  # an integral float (2.0) counts as that int
            value = getattr(self, name)
            if isinstance(value, numbers.Real) and not isinstance(value, numbers.Integral) \
                    and math.isfinite(value) and float(value).is_integer():
                object.__setattr__(self, name, int(value))
        self.validate()

    # ------------------------------------------------------------------------------------
    @property
    def deadlock_angle_rad(self) -> float:
        """phi in radians."""
        return math.radians(self.deadlock_angle_deg)

    @classmethod
    def field_names(cls) -> list[str]:
        """All field names, in declaration order."""
        return [f.name for f in fields(cls)]

    @classmethod
    def from_mapping(cls, mapping: Mapping[str, Any] | None) -> PlannerParams:
        """Build from a dict whose keys are field names or paper symbols (``c1``, ``K``...).

        Raises ``ValueError`` for something other than a mapping, an unknown key, a key given
        twice (field and alias), a value of the wrong type (see the class docstring) or a
        value breaking a paper constraint.
        """
        if mapping is None:
            return cls()
        if isinstance(mapping, PlannerParams):
            return mapping
        if not isinstance(mapping, Mapping):
            raise ValueError(f"planner parameters must be a mapping name -> value (e.g. a dict "
                             f"{{'c1': 0.5}}), got {type(mapping).__name__} {_short(mapping)}")
        names = cls.field_names()
        values: dict[str, Any] = {}
        for key, value in mapping.items():
            name = cls.ALIASES.get(key, key)
            if name not in names:
                valid = ", ".join(names + sorted(cls.ALIASES))
                raise ValueError(f"unknown planner parameter {key!r}; valid keys: {valid}")
            if name in values:
                raise ValueError(f"planner parameter {name!r} given twice (as {key!r})")
            values[name] = value
        return cls(**values)

    def replace(self, **changes: Any) -> PlannerParams:
        """A copy with some fields changed (paper symbols accepted), validated."""
        merged = self.to_dict()
        for key, value in changes.items():
            merged[self.ALIASES.get(key, key)] = value
        return PlannerParams.from_mapping(merged)

    def to_dict(self) -> dict[str, Any]:
        """Every value in use, keyed by field name."""
        return dataclasses.asdict(self)

    def validate(self) -> None:
        """Raise ``ValueError`` (one line) when a value breaks a paper constraint."""
        # Longer than 80 lines on purpose: one flat list of independent checks, one per
        # field or relation, read top to bottom beside the field table.

        def fail(message: str) -> None:
            raise ValueError(message)

        for name in ("gap_probes", "passage_probes", "follow_one_boundary", "visible_leave"):
            if not isinstance(getattr(self, name), bool):
                fail(f"{name} must be True or False, got {getattr(self, name)!r}")
        for name in _REAL_FIELDS:  # before any comparison: "0.5" < 1 would be a TypeError
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, numbers.Real):
                fail(f"{_LABELS.get(name, name)} must be a real number, got {_short(value)} "
                     f"({type(value).__name__})")
        for name in _INT_FIELDS:
            value = getattr(self, name)
            if not is_int(value):
                fail(f"{_LABELS.get(name, name)} must be an integer, got {_short(value)} "
                     f"({type(value).__name__})")
        if self.candidate_count < 1:
            fail(f"c3 (candidate_count) must be an integer >= 1, got {self.candidate_count!r}")
        positive = {
            "c1 (step_gain)": self.step_gain,
            "c4 (heading_disturbance_divisor)": self.heading_disturbance_divisor,
            "max_step_m": self.max_step_m,
            "min_step_m": self.min_step_m,
            "sweep_tolerance_m": self.sweep_tolerance_m,
            "scan_fill_m": self.scan_fill_m,
            "goal_tolerance_m": self.goal_tolerance_m,
            "D_fo (tracking_distance_m)": self.tracking_distance_m,
            "l (memory_radius_m)": self.memory_radius_m,
            "delta (memory_arrival_m)": self.memory_arrival_m,
            "deadlock_window": self.deadlock_window,
            "deadlock_reversals": self.deadlock_reversals,
            "stall_decisions": self.stall_decisions,
            "failed_block_decisions": self.failed_block_decisions,
        }
        for name, value in positive.items():
            if not math.isfinite(float(value)) or value <= 0:
                fail(f"{name} must be a finite number > 0, got {value!r}")
        non_negative = {
            "c2 (step_disturbance)": self.step_disturbance,
            "K (distance_factor_m)": self.distance_factor_m,
            "d_s (safe_distance_m)": self.safe_distance_m,
            "perturbation_m": self.perturbation_m,
            "perturbation_retries": self.perturbation_retries,
            "xi (tracking_tolerance_m)": self.tracking_tolerance_m,
            "tracking_tie_m": self.tracking_tie_m,
            "change_back_margin_m": self.change_back_margin_m,
            "narrow_side_margin_m": self.narrow_side_margin_m,
            "exit_margin_m": self.exit_margin_m,
            "leave_lookahead_m": self.leave_lookahead_m,
            "memory_ban_radius_m": self.memory_ban_radius_m,
            "turn_clearance_m": self.turn_clearance_m,
            "turn_weight_m_per_rad": self.turn_weight_m_per_rad,
            "backoff_step_m": self.backoff_step_m,
            "reconfiguration_search_m": self.reconfiguration_search_m,
            "scan_link_m": self.scan_link_m,
            "failed_block_radius_m": self.failed_block_radius_m,
            "deadlock_goal_radius_m": self.deadlock_goal_radius_m,
        }
        for name, value in non_negative.items():
            if not math.isfinite(float(value)) or value < 0:
                fail(f"{name} must be a finite number >= 0, got {value!r}")
        if self.step_disturbance >= 1:
            fail(f"c2 (step_disturbance) must be < 1 so lambda stays positive, "
                 f"got {self.step_disturbance!r}")
        if self.min_step_m > self.max_step_m:
            fail(f"min_step_m ({self.min_step_m}) must not exceed max_step_m ({self.max_step_m})")
        if not 0 < self.deadlock_angle_deg <= 180:
            fail(f"phi (deadlock_angle_deg) must be in (0, 180], got {self.deadlock_angle_deg!r}")
        if self.tracking_distance_m - self.tracking_tolerance_m < self.safe_distance_m:
            fail(
                f"D_fo - xi must be >= d_s (paper III.C), got D_fo={self.tracking_distance_m}, "
                f"xi={self.tracking_tolerance_m}, d_s={self.safe_distance_m}"
            )
        if self.deadlock_reversals > self.deadlock_window:
            fail(f"deadlock_reversals ({self.deadlock_reversals}) must not exceed "
                 f"deadlock_window ({self.deadlock_window})")
        if self.clearance_metric not in CLEARANCE_METRICS:
            fail(f"clearance_metric must be one of {CLEARANCE_METRICS}, "
                 f"got {self.clearance_metric!r}")
        if self.follow_side not in FOLLOW_SIDES:
            fail(f"follow_side must be one of {FOLLOW_SIDES}, got {self.follow_side!r}")
        if self.travelling_configuration is not None and (
                not isinstance(self.travelling_configuration, str)
                or not self.travelling_configuration):
            fail(f"travelling_configuration must be a non-empty name, "
                 f"got {self.travelling_configuration!r}")


_INT_FIELDS = tuple(f.name for f in fields(PlannerParams) if f.type in ("int", int))
"""The counts: an integral float is stored as an int, anything else non-integral refused."""
_REAL_FIELDS = tuple(f.name for f in fields(PlannerParams) if f.type in ("float", float))
_LABELS = {name: f"{symbol} ({name})" for symbol, name in PlannerParams.ALIASES.items()}
"""How a field is named in an error: the paper's symbol first when it has one."""


def _short(value: Any, limit: int = 60) -> str:
    """``repr(value)``, cut to ``limit`` characters so the message stays one short line."""
    text = repr(value).replace("\n", " ")
    return text if len(text) <= limit else text[:limit - 3] + "..."
