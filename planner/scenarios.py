"""Planar test worlds after the paper's Figs. 9, 10 and 11 (the figures are not in the text;
these are our planar readings of what the text says about them).

All sizes in metres; the gaps are sized so that of a travelling shape about 1.1 m wide and a
narrow shape about 0.3 m wide only the narrow one fits (gap 0.8 m, safe distance 0.1 m).
"""

from __future__ import annotations

import math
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


def _positive(**sizes: float) -> None:
    """Refuse a size that is not a positive finite number (one line naming it)."""
    for name, value in sizes.items():
        if not (isinstance(value, (int, float)) and not isinstance(value, bool)
                and math.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be a positive number of metres, got {value!r}")


def fig9_narrow_gap(gap_width_m: float = 0.8, wall_half_length_m: float = 4.0) -> Scenario:
    """Fig. 9: a wall across the way (``2 wall_half_length_m`` long, 4 m before the 9 m goal)
    with one gap only the narrow shape fits. A fixed travelling robot deadlocks at the wall
    and must follow it round an end (about ``wall_half_length_m`` off)."""
    _positive(gap_width_m=gap_width_m, wall_half_length_m=wall_half_length_m)
    half = float(wall_half_length_m)
    polys = wall_with_gap(4.0, 0.3, -half, half, 0.0, gap_width_m)
    return Scenario("fig9", tuple(polys), (-2.0, -half - 3.0, 12.0, half + 3.0),
                    (0.0, 0.0, 0.0), (9.0, 0.0),
                    f"wall x=4..4.3 m, y={-half:g}..{half:g} m, gap {gap_width_m} m on the "
                    "line start-goal")


def fig10_trap_and_room(gap_width_m: float = 0.8, room_depth_m: float = 3.7,
                        room_half_width_m: float = 2.0) -> Scenario:
    """Fig. 10: a U-shaped trap opening towards the start (escaped by boundary following),
    then a closed room holding the goal whose only door is a gap only the narrow shape fits:
    a fixed travelling robot cannot reach the goal at all. The room's inside is
    ``room_depth_m`` deep (from its door wall, x = 7.3 m) and ``2 room_half_width_m`` wide;
    the goal lies on its axis, ``min(1.5, room_depth_m / 2)`` before its back wall."""
    _positive(gap_width_m=gap_width_m, room_depth_m=room_depth_m,
              room_half_width_m=room_half_width_m)
    w, back = float(room_half_width_m), 7.3 + float(room_depth_m)
    trap = [box(3.0, -2.0, 3.3, 2.0), box(1.5, 2.0, 3.3, 2.3), box(1.5, -2.3, 3.3, -2.0)]
    room = wall_with_gap(7.0, 0.3, -w - 0.3, w + 0.3, 0.0, gap_width_m) + [
        box(7.0, w, back + 0.3, w + 0.3), box(7.0, -w - 0.3, back + 0.3, -w),
        box(back, -w, back + 0.3, w)]
    goal_x = back - min(1.5, 0.5 * float(room_depth_m))
    return Scenario("fig10", tuple(trap + room),
                    (-2.0, -max(6.0, w + 4.0), back + 2.0, max(6.0, w + 4.0)),
                    (0.0, 0.0, 0.0), (goal_x, 0.0),
                    f"U trap x=1.5..3.3 m opening to the start; room x=7..{back + 0.3:g} m "
                    f"with a {gap_width_m} m door at y=0; goal inside the room")


def fig11_dead_end(gap_width_m: float = 0.8, pocket_depth_m: float = 3.0,
                   pocket_half_width_m: float = 1.5) -> Scenario:
    """Fig. 11: a wall with a gap (only the narrow shape fits) opening into a closed pocket
    (``pocket_depth_m`` deep behind the wall, ``2 pocket_half_width_m`` wide inside); the
    goal lies 2.4 m beyond the pocket's end. After passing the gap the robot deadlocks in
    the pocket, within l = 5 m of where it reconfigured, and must go back out and round the
    wall."""
    _positive(gap_width_m=gap_width_m, pocket_depth_m=pocket_depth_m,
              pocket_half_width_m=pocket_half_width_m)
    w, end = float(pocket_half_width_m), 3.3 + float(pocket_depth_m)
    half = max(4.0, w + 2.5)
    polys = wall_with_gap(3.0, 0.3, -half, half, 0.0, gap_width_m) + [
        box(3.3, w, end + 0.3, w + 0.3), box(3.3, -w - 0.3, end + 0.3, -w),
        box(end, -w, end + 0.3, w)]
    goal_x = end + 2.7
    return Scenario("fig11", tuple(polys), (-2.0, -half - 3.0, goal_x + 3.0, half + 3.0),
                    (0.0, 0.0, 0.0), (goal_x, 0.0),
                    f"wall x=3..3.3 m, y={-half:g}..{half:g} m, gap at y=0 into a "
                    f"{pocket_depth_m:g} x {2 * w:g} m pocket closed at x={end:g} m; goal at "
                    f"({goal_x:g}, 0) beyond it")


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
