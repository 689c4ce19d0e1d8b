"""The common interface of every planner: reset, decide, the transition record."""

from __future__ import annotations

import numpy as np

from planner.footprint import FootprintCatalogue, as_catalogue
from planner.observation import Decision, Observation, PlannerState, Transition
from planner.params import PlannerParams


class Planner:
    """Base class: an Observation in, a Decision out.

    Args:
        catalogue: the configurations' footprints (a :class:`FootprintCatalogue` or a dict).
        params: a :class:`PlannerParams`, a dict of field names / paper symbols, or None.
        seed: seed of the planner's own ``numpy.random.Generator``; :meth:`reset` re-seeds,
            so the same seed reproduces every decision.
    """

    name = "planner"

    def __init__(self, catalogue, params=None, seed: int = 0) -> None:
        self.params = PlannerParams.from_mapping(params)
        self.catalogue: FootprintCatalogue = as_catalogue(
            catalogue, travelling=self.params.travelling_configuration
        )
        self.seed = seed
        self.rng = np.random.default_rng(seed)
        self.transitions: list[Transition] = []
        self.decision_count = 0
        self.goal = np.zeros(2)
        self.state = PlannerState.REACHING_GOAL

    def reset(self, start_pose, goal_xy, configuration: str | None = None) -> None:
        """Start a new run: re-seed the generator, clear the record, set the goal G."""
        if configuration is not None and configuration not in self.catalogue:
            raise ValueError(
                f"unknown configuration {configuration!r}; catalogue has "
                f"{', '.join(self.catalogue)}"
            )
        self.rng = np.random.default_rng(self.seed)
        self.transitions = []
        self.decision_count = 0
        self.goal = np.asarray(goal_xy, dtype=float).reshape(2)
        self.start_pose = tuple(float(v) for v in start_pose)
        self.state = PlannerState.REACHING_GOAL

    def decide(self, obs: Observation) -> Decision:  # pragma: no cover - interface
        raise NotImplementedError

    def _record(self, to_state: PlannerState, reason: str, position) -> None:
        """Record a state change (from the current state) and switch to it."""
        if to_state == self.state and reason is None:
            return
        self.transitions.append(
            Transition(self.state, to_state, str(reason),
                       (float(position[0]), float(position[1])), self.decision_count)
        )
        self.state = to_state

    @property
    def memory(self):
        """The reconfiguration memory table (None for planners without one)."""
        return None
