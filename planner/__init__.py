"""Path planning for a shape-shifting robot (pure numpy, never imports pybullet).

The paper's method (Reaching The Goal, Accessibility to Narrow Space, Boundary Following,
Reconfiguration Memory), baselines, a grid oracle and a kinematic planar world to run them.
Build planners by name with :func:`make_planner`.
"""

from __future__ import annotations

from planner.base import Planner
from planner.baselines import APFPlanner, Bug2Planner
from planner.footprint import Footprint, FootprintCatalogue
from planner.observation import Decision, Observation, PlannerState, Transition
from planner.oracle import Oracle, OraclePlanner
from planner.params import PlannerParams
from planner.shape_shifting import FixedShapePlanner, ShapeShiftingPlanner

PLANNER_NAMES = ("shape-shifting", "shape-shifting-no-memory", "fixed", "bug2", "apf", "oracle")


def make_planner(name: str, catalogue, params=None, seed: int = 0, **kw) -> Planner:
    """Build a planner by name.

    Args:
        name: one of :data:`PLANNER_NAMES`.
        catalogue: footprints (:class:`FootprintCatalogue` or dict name -> Footprint).
        params: :class:`PlannerParams`, a dict (field names or paper symbols) or None.
        seed: seed of the planner's generator.
        **kw: ``configuration=`` for "fixed", "bug2" and "apf"; ``grid=``, ``origin_xy=``,
            ``resolution_m=`` or ``world=`` for "oracle"; other planner options.
    """
    if name == "shape-shifting":
        return ShapeShiftingPlanner(catalogue, params, seed, use_memory=True, **kw)
    if name == "shape-shifting-no-memory":
        return ShapeShiftingPlanner(catalogue, params, seed, use_memory=False, **kw)
    if name == "fixed":
        return FixedShapePlanner(catalogue, params, seed, **kw)
    if name == "bug2":
        return Bug2Planner(catalogue, params, seed, **kw)
    if name == "apf":
        return APFPlanner(catalogue, params, seed, **kw)
    if name == "oracle":
        return OraclePlanner(catalogue, params, seed, **kw)
    raise ValueError(f"unknown planner {name!r}; valid names: {', '.join(PLANNER_NAMES)}")


__all__ = [
    "APFPlanner", "Bug2Planner", "Decision", "FixedShapePlanner", "Footprint",
    "FootprintCatalogue", "Observation", "Oracle", "OraclePlanner", "PLANNER_NAMES", "Planner",
    "PlannerParams", "PlannerState", "ShapeShiftingPlanner", "Transition", "make_planner",
]
