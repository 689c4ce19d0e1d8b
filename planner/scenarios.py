"""Planar test worlds after the paper's Figs. 9, 10 and 11 (the figures are not in the text;
these are our planar readings of what the text says about them).

All sizes in metres; the gaps are sized so that of a travelling shape about 1.1 m wide and a
narrow shape about 0.3 m wide only the narrow one fits (gap 0.8 m, safe distance 0.1 m).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner.footprint import Footprint, FootprintCatalogue
from planner.planar_world import PlanarWorld


def box(x0: float, y0: float, x1: float, y1: float) -> np.ndarray:
    """An axis-aligned rectangle polygon, (4, 2) m."""
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], dtype=float)


@dataclass(frozen=True)
class Scenario:
    """A planar world with a start pose (x, y, yaw) and a goal (x, y), m and rad."""

    name: str
    polygons: tuple
    bounds: tuple[float, float, float, float]
    start_pose: tuple[float, float, float]
    goal: tuple[float, float]
    description: str

    def world(self) -> PlanarWorld:
        """The :class:`PlanarWorld` of this scenario."""
        return PlanarWorld(list(self.polygons), self.bounds)


def wall_with_gap(x: float, thickness: float, y_min: float, y_max: float, gap_centre: float,
                  gap_width: float) -> list[np.ndarray]:
    """A wall across y at ``x`` with one gap, as two boxes."""
    lo = gap_centre - gap_width / 2
    hi = gap_centre + gap_width / 2
    return [box(x, y_min, x + thickness, lo), box(x, hi, x + thickness, y_max)]


def fig9_narrow_gap(gap_width_m: float = 0.8) -> Scenario:
    """Fig. 9: an 8 m wall across the way with one gap only the narrow shape fits. A fixed
    travelling robot deadlocks at the wall and must follow it round an end (about 4 m off)."""
    polys = wall_with_gap(4.0, 0.3, -4.0, 4.0, 0.0, gap_width_m)
    return Scenario("fig9", tuple(polys), (-2.0, -7.0, 12.0, 7.0), (0.0, 0.0, 0.0), (9.0, 0.0),
                    f"wall x=4..4.3 m, y=-4..4 m, gap {gap_width_m} m on the line start-goal")


def fig10_trap_and_room(gap_width_m: float = 0.8) -> Scenario:
    """Fig. 10: a U-shaped trap opening towards the start (escaped by boundary following),
    then a closed room holding the goal whose only door is a gap only the narrow shape fits:
    a fixed travelling robot cannot reach the goal at all."""
    trap = [box(3.0, -2.0, 3.3, 2.0), box(1.5, 2.0, 3.3, 2.3), box(1.5, -2.3, 3.3, -2.0)]
    room = wall_with_gap(7.0, 0.3, -2.3, 2.3, 0.0, gap_width_m) + [
        box(7.0, 2.0, 11.3, 2.3), box(7.0, -2.3, 11.3, -2.0), box(11.0, -2.0, 11.3, 2.0)]
    return Scenario("fig10", tuple(trap + room), (-2.0, -6.0, 13.0, 6.0), (0.0, 0.0, 0.0),
                    (9.5, 0.0), "U trap x=1.5..3.3 m opening to the start; room x=7..11.3 m "
                    f"with a {gap_width_m} m door at y=0; goal inside the room")


def fig11_dead_end(gap_width_m: float = 0.8) -> Scenario:
    """Fig. 11: a wall with a gap (only the narrow shape fits) opening into a closed pocket;
    the goal lies beyond the pocket. After passing the gap the robot deadlocks in the pocket,
    within l = 5 m of where it reconfigured, and must go back out and round the wall."""
    polys = wall_with_gap(3.0, 0.3, -4.0, 4.0, 0.0, gap_width_m) + [
        box(3.3, 1.5, 6.6, 1.8), box(3.3, -1.8, 6.6, -1.5), box(6.3, -1.5, 6.6, 1.5)]
    return Scenario("fig11", tuple(polys), (-2.0, -7.0, 12.0, 7.0), (0.0, 0.0, 0.0),
                    (9.0, 0.0), "wall x=3..3.3 m, y=-4..4 m, gap at y=0 into a 3 x 3 m pocket "
                    "closed at x=6.3 m; goal at (9, 0) beyond it")


def open_field() -> Scenario:
    """No obstacles: a sanity case for step lengths and the goal clip (eq. 3)."""
    return Scenario("open", (), (-5.0, -5.0, 15.0, 5.0), (0.0, 0.0, 0.0), (10.0, 0.0),
                    "empty walled field")


SCENARIOS = {"fig9": fig9_narrow_gap, "fig10": fig10_trap_and_room, "fig11": fig11_dead_end,
             "open": open_field}


#: An approximate nine-shape catalogue for examples, tests and benchmarks of the planner on
#: its own (the simulation computes the real one from the robot description).
EXAMPLE_FOOTPRINTS = (
    Footprint("T", "00", 0.67, 1.08),
    Footprint("d", "01", 2.56, 0.32),
    Footprint("pL", "10", 1.59, 0.70, (0.0, 0.19)),
    Footprint("pR", "11", 1.59, 0.70, (0.0, -0.19)),
    Footprint("row", "100", 0.55, 1.30),
    Footprint("tri", "101", 1.10, 0.95),
    Footprint("L", "110", 1.60, 0.90, (0.3, 0.1)),
    Footprint("J", "111", 1.60, 0.90, (0.3, -0.1)),
    Footprint("s", "1000", 1.90, 0.62),
)


def example_catalogue() -> FootprintCatalogue:
    """:data:`EXAMPLE_FOOTPRINTS` as a catalogue with "T" travelling."""
    return FootprintCatalogue(EXAMPLE_FOOTPRINTS, travelling="T")
