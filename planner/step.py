"""What one decision of the shape-shifting planner shares between its steps.

A :class:`Step` is made at the start of ``decide()`` from the observation at q_{i-1} and
passed to each state's code (Reaching The Goal, Accessibility to Narrow Space, Boundary
Following, Reconfiguration Memory), which reads it and fills in what it computes: the
candidates, their clearances and shapes. Nothing in it outlives the decision.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from planner.geometry import PointView
from planner.observation import Observation
from planner.reaching_goal import Candidates


@dataclass
class Step:
    """One decision's shared data.

    Attributes:
        obs: the observation at q_{i-1}.
        q: q_{i-1}, (2,) m. heading: the body heading there, rad. config: its shape.
        raw: the scan points that can matter this decision (within the planner's reach), m.
        points: the completed scan (``planner.scan``) as a view sorted from q_{i-1}.
        target: the current target (G), (2,) m.
        row: this decision's row in the planner's driven path.
        reasons: why states changed at this decision (joined into ``Decision.reason``).
        n_before: the number of transitions recorded before this decision.
        cand: the candidates x_i(k) (eqs. 1-3), once generated.
        clearance: D_k per candidate, m. ok: admissible per candidate.
        configs: the shape each candidate is reached in. wanted: per candidate, a shape that
            fits the gap but has no room to reconfigure at q_{i-1} ("" if none).
        banned: rule 2 forbids reconfiguring here.
        passage: per candidate, whether it is a passage probe (an opening the shape fits).
    """

    obs: Observation
    q: np.ndarray
    heading: float
    config: str
    raw: np.ndarray
    points: PointView
    target: np.ndarray
    row: int
    reasons: list[str] = field(default_factory=list)
    n_before: int = 0
    cand: Candidates | None = None
    clearance: np.ndarray | None = None
    ok: np.ndarray | None = None
    configs: np.ndarray | None = None
    wanted: np.ndarray | None = None
    banned: bool = False
    passage: np.ndarray | None = None
