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

RETRACE_SHIFT_M = 0.06
"""How far across its recorded heading a retraced pose may be moved when, measured against
the current scan, it breaks d_s, m. The beams sample an edge differently from each place
(1 deg beams are 2-3 cm apart at 1.5 m), so a pose the robot held in a gap with D_k a few
millimetres above d_s can measure just below it on the way back; before, the return was
then given up in the gap it had to pass (Fig. 11 with a 0.6 m gap), and the robot stayed
in the pocket the memory was meant to take it out of."""

RETRACE_SHIFTS = 6
"""Shifted poses tried on each side, evenly up to ``RETRACE_SHIFT_M``."""

SHORTCUT_MISS_M = 0.1
"""A shortcut of the return whose motion ends farther than this (and than half its length)
from the row it was sent to did not happen, m: the robot met something the scan does not
show (the steep beams of the physics scanner leave rings of floor where a 5 cm lumber is
below every beam). The return then takes only exact reverse steps, which the robot has
driven already, from the row it was at before the shortcut. Measured on generated building
1002 in the bullet engine: a "d" returning by shortcuts turned in place against a 5 cm
lumber ten times, each turn blocked and undone, and the run ended ``stuck``; with the exact
reverse it reached the goal."""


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
        self._return_exact = False  # shortcuts allowed until one of them fails
        self._return_shortcut = None  # (row it left, target xy, start q) of the last one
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
        self._shortcut_missed(s)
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
            short = self._shortcut(s, w) if w >= goal_row and not self._return_exact else None
            if short is not None:
                row, xy, head, d = short
                self._return_cursor = row - 1
                self._return_shortcut = (w + 1, xy, s.q.copy())
                return self._emit(s, xy, head, d, s.config, extra={"memory_return_row": row})
            d, ok = self._retrace_admissible(s, xy, head, config)
            if not ok and w < goal_row:
                # at P_mi itself only the turn and shape it had there are left: the robot is
                # there; where they do not fit this scan it arrives as it stands
                continue
            if not ok:
                # measured against this scan the retraced motion breaks d_s (eq. 4) or its
                # sweep touches: the invariant wins; a pose just beside it reached by an
                # admissible motion goes on, else the return is given up (eta stays 0)
                shifted = self._shifted_retrace(s, xy, head, config)
                if shifted is None:
                    self._abandon_return(s)
                    return None
                xy, head, d = shifted
            return self._emit(s, xy, head, d, config, motion=self._last_motion
                              if math.dist(xy, s.q) < SAME_POSE_M else None,
                              extra={"memory_return_row": w})
        self._arrive(s)
        return None

    def _shortcut_missed(self, s: Step) -> None:
        """When the last return step was a shortcut and the robot did not get there (its
        motion ended ``SHORTCUT_MISS_M`` and half its length or more short), the rest of the
        return takes exact reverse steps only, from the row the robot was at before it."""
        last, self._return_shortcut = self._return_shortcut, None
        if last is None:
            return
        before, xy, start = last
        miss = math.dist(s.q, xy)
        if miss > SHORTCUT_MISS_M and miss > 0.5 * math.dist(start, xy):
            self._return_exact = True
            self._return_cursor = before - 1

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

    def _shifted_retrace(self, s: Step, xy, head: float, config: str):
        """The retraced pose ``xy`` (body heading ``head``, shape ``config``) moved across
        ``head`` by the least of ``RETRACE_SHIFTS`` steps each side up to
        ``RETRACE_SHIFT_M`` such that the motion there from q_{i-1} (turn and straight
        drive in ``config``, as every move is checked) is admissible, as (xy, body heading,
        D_k); None when no shift is, or when the retraced step does not drive."""
        xy = np.asarray(xy, dtype=float)
        if math.dist(xy, s.q) < SAME_POSE_M:
            return None
        k = np.arange(1, RETRACE_SHIFTS + 1) * (RETRACE_SHIFT_M / RETRACE_SHIFTS)
        shifts = np.stack([k, -k], axis=1).ravel()  # nearest first, both sides
        across = np.array([-math.sin(head), math.cos(head)])
        ends = xy[None, :] + shifts[:, None] * across[None, :]
        motion = np.arctan2(ends[:, 1] - s.q[1], ends[:, 0] - s.q[0])
        heads, turns, _ = body_heading(motion, s.heading)
        change = config != s.config  # undone here first, checked as every change is
        d, ok = motion_admissible(s.points, s.q, s.heading, ends, heads, turns,
                                  self.catalogue[config], self.params,
                                  self.catalogue[s.config] if change else None,
                                  self.catalogue.sweep(s.config, config) if change else None)
        good = np.flatnonzero(ok)
        if not len(good):
            return None
        j = int(good[0])
        return ends[j], float(heads[j]), float(d[j])

    def _retrace_admissible(self, s: Step, xy, head: float, config: str) -> tuple[float, bool]:
        """(D_k, admissible) of the retraced step to ``xy`` (body heading ``head``) in
        ``config``: D_k > d_s there against this scan (eq. 4), and, when ``config`` is not
        the current shape, the turn to ``head`` and the change undone in place here pass the
        check every change passes (its envelope keeps d_s, the new shape here too). A change
        is undone where
        the robot stands, which drift and the shortcuts move, at the heading it has: not
        where and how it was made (measured on generated building 1048: a d -> T change
        undone during a return, unchecked, touched the scene)."""
        p = self.params
        d = float(footprint_clearance(s.points, np.asarray(xy, dtype=float), np.array([head]),
                                      self.catalogue[config], p.clearance_metric)[0])
        if d <= p.safe_distance_m:
            return d, False
        if config == s.config:
            return d, True
        # the turn to the step's heading and the change, in place (in the order the
        # executor makes them: the turn in the more compact shape)
        _, ok = motion_admissible(s.points, s.q, s.heading, s.q[None, :], np.array([head]),
                                  np.array([wrap_angle(head - s.heading)]),
                                  self.catalogue[config], p, self.catalogue[s.config],
                                  self.catalogue.sweep(s.config, config))
        return d, bool(ok[0])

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
        entry.passage = self.path.positions(entry.path_row)  # for rule 2's planned ways
        self.path.truncate(entry.path_row)
        s.row = self.path.append(s.q, s.heading, s.config)
        self._best_block = math.inf
        self._last_motion = None  # heading to G again: its first move is no reversal
        self._restart_progress(s)
        self._switch(RG, Reason.MEMORY_TARGET_REACHED, s.q, s.config)
