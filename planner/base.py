"""The common interface of every planner: reset, decide, the transition record."""

from __future__ import annotations

import functools
import math

import numpy as np

from planner.checks import finite_numbers, is_int
from planner.footprint import FootprintCatalogue, as_catalogue
from planner.observation import Decision, Observation, PlannerState, Transition
from planner.params import PlannerParams

GOAL_MATCH_M = 1e-9
"""An observation's goal farther than this from the goal given to reset() is another goal, m."""


class Planner:
    """Base class: an Observation in, a Decision out.

    Every subclass's ``decide`` is wrapped (once, when the subclass is defined) so that it
    first checks that :meth:`reset` was called, that it was given an :class:`Observation`
    and that the observation's goal is the goal given to :meth:`reset` (a planner steers to
    that one; call :meth:`reset` to change the goal). The check is a few scalar comparisons.

    Args:
        catalogue: the configurations' footprints (a :class:`FootprintCatalogue` or a dict);
            its travelling shape is the parameters' ``travelling_configuration`` (see
            :func:`~planner.footprint.as_catalogue`).
        params: a :class:`PlannerParams`, a dict of field names / paper symbols, or None.
        seed: seed (an integer >= 0) of the planner's own ``numpy.random.Generator``;
            :meth:`reset` re-seeds, so the same seed reproduces every decision.
    """

    name = "planner"

    def __init_subclass__(cls, **kwargs) -> None:
        super().__init_subclass__(**kwargs)
        decide = cls.__dict__.get("decide")
        if decide is None or getattr(decide, "_checks_observation", False):
            return

        @functools.wraps(decide)
        def checked_decide(self, obs):
            self._check_observation(obs)
            return decide(self, obs)

        checked_decide._checks_observation = True
        cls.decide = checked_decide

    def __init__(self, catalogue, params=None, seed: int = 0) -> None:
        if not is_int(seed) or seed < 0:
            raise ValueError(f"seed must be an integer >= 0, got {seed!r}")
        self.params = PlannerParams.from_mapping(params)
        self.catalogue: FootprintCatalogue = as_catalogue(
            catalogue, travelling=self.params.travelling_configuration
        )
        self.seed = int(seed)
        self.rng = np.random.default_rng(self.seed)
        self.transitions: list[Transition] = []
        self.decision_count = 0
        self.goal = np.zeros(2)
        self._goal_xy = (0.0, 0.0)
        self._started = False
        self.state = PlannerState.REACHING_GOAL

    def reset(self, start_pose, goal_xy, configuration: str | None = None) -> None:
        """Start a new run: re-seed the generator, clear the record, set the goal G.

        ``start_pose`` is three finite numbers (x m, y m, yaw rad), ``goal_xy`` two (x, y) m,
        ``configuration`` None or a name in the catalogue; anything else raises ValueError.
        """
        pose = finite_numbers(start_pose, 3, "start_pose", "(x, y, yaw)")
        goal = finite_numbers(goal_xy, 2, "goal_xy", "(x, y)")
        if configuration is not None and (not isinstance(configuration, str)
                                          or configuration not in self.catalogue):
            raise ValueError(
                f"unknown configuration {configuration!r}; catalogue has "
                f"{', '.join(self.catalogue)}"
            )
        self.rng = np.random.default_rng(self.seed)
        self.transitions = []
        self.decision_count = 0
        self.goal = np.array(goal)
        self._goal_xy = goal
        self.start_pose = pose
        self.state = PlannerState.REACHING_GOAL
        self._started = True

    def decide(self, obs: Observation) -> Decision:  # pragma: no cover - interface
        raise NotImplementedError

    def _check_observation(self, obs) -> None:
        """The checks every ``decide`` makes first (see the class docstring)."""
        if not self._started:
            raise ValueError(f"call reset(start_pose, goal_xy) before decide() "
                             f"({self.name} planner)")
        if not isinstance(obs, Observation):
            raise ValueError(f"decide() expects a planner.observation.Observation, got "
                             f"{type(obs).__name__}")
        if math.dist(obs.goal, self._goal_xy) > GOAL_MATCH_M:
            raise ValueError(f"observation goal {obs.goal} differs from the goal "
                             f"{self._goal_xy} given to reset(); call reset(start_pose, "
                             f"goal_xy) to change the goal")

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
