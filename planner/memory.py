"""Reconfiguration Memory (paper III.D, Table I): where the robot reconfigured, into which
shape (binary code), and whether returning there helped (eta)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class MemoryEntry:
    """One row m_ei of the memory table.

    Attributes:
        position: P_mi, where the reconfiguration was made, (x, y) m.
        code: C_mi, binary code of the configuration used to pass the narrow space.
        configuration: name of that configuration.
        from_configuration: the configuration the robot had before it.
        eta: eta_mi, 1 once the robot has returned to P_mi (rule 1), else 0.
        abandoned: True when a return to P_mi was given up.
        decision_index: decision at which it was stored (the row of the planner's driven
            path where the robot stood at P_mi).
        ban_lifted: True once rule 2's ban at P_mi was lifted because every other path had
            closed on itself (see :meth:`MemoryTable.lift_ban`).
        path_row: the row of the planner's driven path at P_mi (where a return ends).
        passage: where the robot drove from P_mi until it returned there, (K, 2) m (set on
            arrival, see :meth:`MemoryTable.reenters`).
    """

    position: tuple[float, float]
    code: str
    configuration: str
    from_configuration: str
    eta: int = 0
    abandoned: bool = False
    decision_index: int = 0
    ban_lifted: bool = False
    path_row: int = -1
    passage: np.ndarray | None = field(default=None, compare=False, repr=False)


class MemoryTable:
    """The table of :class:`MemoryEntry` rows, in the order they were stored."""

    def __init__(self) -> None:
        self.entries: list[MemoryEntry] = []

    def __len__(self) -> int:
        return len(self.entries)

    def __iter__(self):
        return iter(self.entries)

    def store(self, entry: MemoryEntry) -> MemoryEntry:
        """Add a row (each reconfiguration into a narrow-space shape stores one)."""
        self.entries.append(entry)
        return entry

    def return_target(self, deadlock_xy, radius_m: float) -> MemoryEntry | None:
        """Rule 1: on a local deadlock at ``deadlock_xy``, the newest entry not yet used
        (eta = 0, not abandoned) whose P_mi is closer than l = ``radius_m``, else None."""
        q = np.asarray(deadlock_xy, dtype=float)
        for entry in reversed(self.entries):
            if entry.eta or entry.abandoned:
                continue
            if float(np.hypot(*(np.asarray(entry.position) - q))) < radius_m:
                return entry
        return None

    def forget(self, decision_index: int) -> None:
        """Drop the row stored at ``decision_index`` (its reconfiguration did not happen)."""
        self.entries = [e for e in self.entries if e.decision_index != decision_index]

    def forget_after(self, entry: MemoryEntry) -> None:
        """Drop the rows stored after ``entry`` (the return to it undid their path)."""
        keep = self.entries.index(entry) + 1
        self.entries = self.entries[:keep]

    def mark_reached(self, entry: MemoryEntry) -> None:
        """Rule 1: the robot is back at P_mi; eta_mi = 1."""
        entry.eta = 1

    def mark_abandoned(self, entry: MemoryEntry) -> None:
        """A return to P_mi given up; eta_mi stays 0 and the row is not used again."""
        entry.abandoned = True

    def lift_ban(self) -> bool:
        """Lift rule 2's ban of the newest row once (the "other path" it sent the robot on
        closed on itself, so the reconfiguration there is the only way left). True when a
        ban was lifted."""
        if not self.entries or not self.entries[-1].eta or self.entries[-1].ban_lifted:
            return False
        self.entries[-1].ban_lifted = True
        return True

    def banned(self, xy, radius_m: float) -> bool:
        """Rule 2: while the newest entry has eta = 1 (no newer reconfiguration stored), no
        reconfiguration is made within ``radius_m`` of its P_mi (unless the ban was lifted)."""
        if not self.entries or not self.entries[-1].eta or self.entries[-1].ban_lifted:
            return False
        p = np.asarray(self.entries[-1].position)
        return float(np.hypot(*(p - np.asarray(xy, dtype=float)))) < radius_m

    def reenters(self, change_xy, way, radius_m: float, near_m: float) -> bool:
        """Rule 2 for a planned way that changes shape at ``change_xy`` and then drives
        through the points ``way`` (M, 2) in the new shape: while the ban stands
        (:meth:`banned` at ``change_xy``), whether the way goes back into the passage the
        robot drove from P_mi before it returned: one of its points beyond ``radius_m`` of
        P_mi within ``near_m`` of the passage's part beyond ``radius_m``. A passage that
        never leaves that disc cannot be told from P_mi's surroundings: then every such
        way is banned, as every reconfiguration there is."""
        if not self.banned(change_xy, radius_m):
            return False
        entry = self.entries[-1]
        if entry.passage is None or not len(entry.passage):
            return True
        p = np.asarray(entry.position, dtype=float)
        far = entry.passage[np.hypot(*(entry.passage - p).T) >= radius_m]
        if not len(far):
            return True
        pts = np.asarray(way, dtype=float).reshape(-1, 2)
        pts = pts[np.hypot(*(pts - p).T) >= radius_m]
        if not len(pts):
            return False
        gap = pts[:, None, :] - far[None, :, :]
        return bool((np.einsum("mkd,mkd->mk", gap, gap) < near_m ** 2).any())

    def as_rows(self) -> list[dict]:
        """The table as dicts (P_mi, C_mi, eta_mi, ...) for printing or saving."""
        return [
            {"P_mi": e.position, "C_mi": e.code, "eta_mi": e.eta, "configuration":
             e.configuration, "from": e.from_configuration, "abandoned": e.abandoned,
             "decision": e.decision_index}
            for e in self.entries
        ]
