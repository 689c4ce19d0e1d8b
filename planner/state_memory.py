"""Reconfiguration Memory (paper III.D) as a state of the shape-shifting planner.

Rule 1 acts on every deadlock, in any shape and also during Boundary Following: within l of
the newest unused P_mi the robot goes back there. The way back is the planner's own driven
path in reverse, row by row, each change of shape undone where it was made: every motion is
the exact reverse of one the robot already made, so in a static scene the return always
succeeds. At P_mi (back in the shape it had there) eta_mi = 1 and the target is G again;
rule 2 then keeps the robot from reconfiguring there until a new row is stored.

A mixin of :class:`planner.shape_shifting.ShapeShiftingPlanner`; every method takes the
decision's :class:`planner.step.Step`.
"""

from __future__ import annotations

import math

import numpy as np

from planner.geometry import body_heading, footprint_clearance, wrap_angle
from planner.memory import MemoryEntry
from planner.observation import Decision, PlannerState, Reason
from planner.reaching_goal import motion_admissible
from planner.step import Step

RG = PlannerState.REACHING_GOAL
RM = PlannerState.RECONFIGURATION_MEMORY

SAME_POSE_M = 1e-6
"""Two path rows closer than this (with the same heading and shape) are one pose: a stay."""

SAME_HEADING_RAD = 1e-9
"""Headings closer than this are the same (no turn to undo), rad."""

SHORTCUT_ROWS = 12
"""How many path rows back a straight shortcut of the return is looked for."""


class MemoryState:
    """Rule 1 and the return along the driven path (see the module docstring)."""

    def _rule1(self, s: Step) -> MemoryEntry | None:
        """The memory row a deadlock at q_{i-1} sends the robot back to, or None."""
        if not self.use_memory:
            return None
        return self.memory_table.return_target(s.q, self.params.memory_radius_m)

    def _start_return(self, s: Step, entry: MemoryEntry) -> Decision:
        """Rule 1: P_mi becomes the target; the return starts at this decision."""
        self.memory_target = entry
        self.episode = None
        self._return_cursor = s.row - 1
        self._switch(RM, Reason.MEMORY_RETURN, s.q, s.config)
        s.reasons.append(Reason.MEMORY_RETURN.value)
        decision = self._return_step(s)
        if decision is None:  # already there (the deadlock was at P_mi itself)
            return self._stay(s, ";".join(dict.fromkeys(s.reasons)))
        return decision

    def _return_step(self, s: Step) -> Decision | None:
        """The next reverse motion along the path to P_mi, or None on arrival (then eta = 1,
        the target is G again and the path beyond P_mi is dropped from the record)."""
        entry = self.memory_target
        path = self.path
        goal_row = entry.path_row
        while self._return_cursor >= goal_row - 1:
            w = self._return_cursor
            self._return_cursor -= 1
            if w >= goal_row:  # drive back to row w in the shape that drove w -> w + 1
                xy, head, config = path.reverse_of(w)
            else:  # at P_mi: the shape and heading it had there
                xy, head, config = path.xy(goal_row), path.heading(goal_row), \
                    path.configuration(goal_row)
            if math.dist(xy, s.q) < SAME_POSE_M and config == s.config and \
                    abs(wrap_angle(head - s.heading)) < SAME_HEADING_RAD:
                continue
            short = self._shortcut(s, w) if w >= goal_row else None
            if short is not None:
                row, xy, head, d = short
                self._return_cursor = row - 1
                return self._emit(s, xy, head, d, s.config, extra={"memory_return_row": row})
            d = float(footprint_clearance(s.points, xy, np.array([head]),
                                          self.catalogue[config],
                                          self.params.clearance_metric)[0])
            if d <= self.params.safe_distance_m:
                # measured against this scan the retraced pose breaks d_s (eq. 4): the
                # invariant wins, the return is given up (eta stays 0)
                self._abandon_return(s)
                return None
            return self._emit(s, xy, head, d, config, motion=self._last_motion
                              if math.dist(xy, s.q) < SAME_POSE_M else None,
                              extra={"memory_return_row": w})
        self._arrive(s)
        return None

    def _shortcut(self, s: Step, w: int):
        """The earliest path row up to ``SHORTCUT_ROWS`` back from ``w`` (not before P_mi's
        row, with no change of shape between) that a straight motion in the current shape
        reaches admissibly (eq. 4, turn and drive checked against the scan), as (row, xy,
        body heading, D_k); None when there is none (then the exact reverse step is
        taken). It drops the detours of the way out and keeps D_k > d_s, which a reverse step
        measured against a later scan may not."""
        path, goal_row = self.path, self.memory_target.path_row
        rows = []
        for r in range(w, max(goal_row, w - SHORTCUT_ROWS) - 1, -1):
            if path.configuration(r + 1) != s.config:
                break
            if math.dist(path.xy(r), s.q) > self.params.max_step_m:
                break
            rows.append(r)
        if not rows:
            return None
        ends = np.array([path.xy(r) for r in rows])
        motion = np.arctan2(ends[:, 1] - s.q[1], ends[:, 0] - s.q[0])
        heads, turns, _ = body_heading(motion, s.heading)
        d, ok = motion_admissible(s.points, s.q, s.heading, ends, heads, turns,
                                  self.catalogue[s.config], self.params)
        good = np.flatnonzero(ok)
        if len(good) == 0:
            return None
        k = int(good[-1])  # the earliest row
        return rows[k], ends[k], float(heads[k]), float(d[k])

    def _abandon_return(self, s: Step) -> None:
        """Give the return up where it would break the safety invariant; target G again."""
        self.memory_table.mark_abandoned(self.memory_target)
        self.memory_target = None
        self._last_motion = None
        self._restart_progress(s)
        self._switch(RG, Reason.MEMORY_ABANDONED, s.q, s.config)

    def _arrive(self, s: Step) -> None:
        """Back at P_mi: eta_mi = 1 (rule 1), target G; the path after P_mi is undone."""
        entry = self.memory_target
        self.memory_table.mark_reached(entry)
        self.memory_table.forget_after(entry)
        self.memory_target = None
        self.path.truncate(entry.path_row)
        s.row = self.path.append(s.q, s.heading, s.config)
        self._best_block = math.inf
        self._last_motion = None  # heading to G again: its first move is no reversal
        self._restart_progress(s)
        self._switch(RG, Reason.MEMORY_TARGET_REACHED, s.q, s.config)
