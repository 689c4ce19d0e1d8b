"""Path planning for a shape-shifting robot (pure numpy, never imports pybullet).

The paper's method (Reaching The Goal, Accessibility to Narrow Space, Boundary Following,
Reconfiguration Memory), baselines, a grid oracle and a kinematic planar world to run them.
Build planners by name with :func:`make_planner`.
"""

from __future__ import annotations

import inspect

from planner.base import Planner
from planner.baselines import APFPlanner, Bug2Planner
from planner.footprint import Footprint, FootprintCatalogue
from planner.map_planner import MapPlanner, MapPlannerParams
from planner.observation import Decision, Observation, PlannerState, Transition
from planner.oracle import Oracle, OraclePlanner
from planner.params import PlannerParams
from planner.shape_shifting import FixedShapePlanner, ShapeShiftingPlanner

PLANNER_NAMES = ("shape-shifting", "shape-shifting-no-memory", "fixed", "bug2", "apf", "oracle",
                 "shape-shifting-map")

_FACTORIES = {
    "shape-shifting": (ShapeShiftingPlanner, {"use_memory": True}),
    "shape-shifting-no-memory": (ShapeShiftingPlanner, {"use_memory": False}),
    "fixed": (FixedShapePlanner, {}),
    "bug2": (Bug2Planner, {}),
    "apf": (APFPlanner, {}),
    "oracle": (OraclePlanner, {}),
    "shape-shifting-map": (MapPlanner, {}),
}
"""Name -> (class, the keyword arguments the name itself sets)."""


def planner_options(name: str) -> list[str]:
    """The keyword options :func:`make_planner` passes on to planner ``name``."""
    if not isinstance(name, str) or name not in _FACTORIES:
        raise ValueError(f"unknown planner {name!r}; valid names: {', '.join(PLANNER_NAMES)}")
    cls, fixed = _FACTORIES[name]
    # the constructor's arguments after (self, catalogue, params, seed)
    names = list(inspect.signature(cls.__init__).parameters)[4:]
    return [n for n in names if n not in fixed]


def make_planner(name: str, catalogue, params=None, seed: int = 0, **kw) -> Planner:
    """Build a planner by name.

    Args:
        name: one of :data:`PLANNER_NAMES`.
        catalogue: footprints (:class:`FootprintCatalogue` or dict name -> Footprint).
        params: :class:`PlannerParams`, a dict (field names or paper symbols) or None.
        seed: seed of the planner's generator, an integer >= 0.
        **kw: ``configuration=`` for "fixed", "bug2" and "apf"; ``grid=``, ``origin_xy=``,
            ``resolution_m=`` or ``world=`` for "oracle"; ``bounds=``, ``map_params=`` for
            "shape-shifting-map"; other planner options
            (:func:`planner_options` lists them). An option the planner does not take
            raises ``ValueError`` naming the ones it takes.
    """
    options = planner_options(name)
    unknown = [k for k in kw if k not in options]
    if unknown:
        takes = ", ".join(options) if options else "none"
        raise ValueError(f"planner {name!r} has no option {unknown[0]!r}; its options: {takes}")
    cls, fixed = _FACTORIES[name]
    return cls(catalogue, params, seed, **fixed, **kw)


__all__ = [
    "APFPlanner", "Bug2Planner", "Decision", "FixedShapePlanner", "Footprint",
    "FootprintCatalogue", "MapPlanner", "MapPlannerParams", "Observation", "Oracle",
    "OraclePlanner", "PLANNER_NAMES", "Planner",
    "PlannerParams", "PlannerState", "ShapeShiftingPlanner", "Transition", "make_planner",
    "planner_options",
]
