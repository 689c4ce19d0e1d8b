"""Reconfiguration Memory (paper III.D, Table I): where the robot reconfigured, into which
shape (binary code), and whether returning there helped (eta)."""

from __future__ import annotations

from dataclasses import dataclass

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
        abandoned: True when a return to P_mi was given up (a deadlock on the way).
        decision_index: decision at which it was stored.
    """

    position: tuple[float, float]
    code: str
    configuration: str
    from_configuration: str
    eta: int = 0
    abandoned: bool = False
    decision_index: int = 0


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

    def banned(self, xy, radius_m: float) -> bool:
        """Rule 2: while the newest entry has eta = 1 (no newer reconfiguration stored), no
        reconfiguration is made within ``radius_m`` of its P_mi."""
        if not self.entries or not self.entries[-1].eta:
            return False
        p = np.asarray(self.entries[-1].position)
        return float(np.hypot(*(p - np.asarray(xy, dtype=float)))) < radius_m

    def as_rows(self) -> list[dict]:
        """The table as dicts (P_mi, C_mi, eta_mi, ...) for printing or saving."""
        return [
            {"P_mi": e.position, "C_mi": e.code, "eta_mi": e.eta, "configuration":
             e.configuration, "from": e.from_configuration, "abandoned": e.abandoned,
             "decision": e.decision_index}
            for e in self.entries
        ]
