"""The mapping planner's map with a tilted (multi-layer) scanner: a low obstacle seen by the
low beams stays in the map while higher beams pass over it."""

import numpy as np
import pytest

from planner.footprint import Footprint, FootprintCatalogue
from planner.map_planner import MapPlanner
from planner.mapping import OccupancyGrid
from planner.observation import Observation

SENSOR_Z = 0.42


def plank_and_wall(sensor_x: float, plank_seen: bool):
    """One scan along y = 1.025 from (sensor_x, 1.025): a wall hit at x = 3.975 (z 0.3)
    and, when ``plank_seen``, a 5 cm plank's face at x = 2.025 (z 0.04). Returns (points
    (N, 2), heights (N,))."""
    pts, z = [[3.975, 1.025]], [0.3]
    if plank_seen:
        pts.append([2.025, 1.025])
        z.append(0.04)
    return np.array(pts), np.array(z)


def test_beams_over_a_low_obstacle_do_not_clear_it():
    grid = OccupancyGrid((0.0, 0.0, 4.0, 2.0), 0.05)
    plank = grid.cells(np.array([[2.025, 1.025]]))
    cell = (int(plank[0][0]), int(plank[1][0]))
    pts, z = plank_and_wall(0.525, True)
    grid.integrate((0.525, 1.025), pts, z, SENSOR_Z)
    assert grid.occupied[cell]
    # nearer, no layer hits the plank; the beams to the wall pass 0.3-0.4 m above it
    for _ in range(10):
        pts, z = plank_and_wall(1.2, False)
        grid.integrate((1.2, 1.025), pts, z, SENSOR_Z)
    assert grid.occupied[cell]
    # a beam running lower than the plank's top through its cell (a level one from a
    # sensor 3.5 cm high) would have hit it: its free evidence counts, the plank is gone
    for _ in range(3):
        grid.integrate((1.2, 1.025), np.array([[3.975, 1.025]]), np.array([0.035]), 0.035)
    assert not grid.occupied[cell]


def test_first_hits_on_cells_crossed_by_high_beams_mark_them():
    """Beams passing over a low obstacle's cells before any hit on it make them free in
    the plane; the first hit below all of them voids that, and marks the cell at once."""
    grid = OccupancyGrid((0.0, 0.0, 4.0, 2.0), 0.05)
    j, i, _ = grid.cells(np.array([[2.025, 1.025]]))
    for _ in range(20):
        pts, z = plank_and_wall(0.525, False)
        grid.integrate((0.525, 1.025), pts, z, SENSOR_Z)
    assert grid.log_odds[j[0], i[0]] == -grid.clamp  # free, as far as these beams know
    pts, z = plank_and_wall(0.525, True)
    grid.integrate((0.525, 1.025), pts, z, SENSOR_Z)
    assert grid.occupied[j[0], i[0]]


def test_without_heights_every_beam_is_free_evidence():
    """A planar scanner (no heights): a hit crossed by later beams turns free, as before."""
    grid = OccupancyGrid((0.0, 0.0, 4.0, 2.0), 0.05)
    grid.integrate((0.525, 1.025), np.array([[2.025, 1.025]]))
    j, i, _ = grid.cells(np.array([[2.025, 1.025]]))
    assert grid.occupied[j[0], i[0]]
    for _ in range(3):
        grid.integrate((0.525, 1.025), np.array([[3.975, 1.025]]))
    assert not grid.occupied[j[0], i[0]]
    with pytest.raises(ValueError, match="together"):
        grid.integrate((0.525, 1.025), np.array([[3.975, 1.025]]), np.array([0.3]))


def test_the_planner_keeps_a_plank_its_latest_scans_miss():
    cat = FootprintCatalogue([Footprint("T", "00", 0.67, 1.08)], travelling="T")
    planner = MapPlanner(cat, bounds=(0.0, 0.0, 6.0, 2.0))
    planner.reset((0.525, 1.025, 0.0), (5.5, 1.025), "T")
    for x, seen in ((0.525, True), (1.2, False), (1.2, False), (1.2, False)):
        pts, z = plank_and_wall(x, seen)
        obs = Observation((x, 1.025, 0.0), "T", pts, (5.5, 1.025), point_heights_m=z,
                          sensor_height_m=SENSOR_Z)
        planner.decide(obs)
    j, i, _ = planner.grid.cells(np.array([[2.025, 1.025]]))
    assert planner.grid.occupied[j[0], i[0]]


def test_observation_heights_follow_the_points():
    obs = Observation((0, 0, 0), "T", np.array([[1.0, 0.0], [np.nan, 1.0], [2.0, 0.0]]),
                      (5, 0), point_heights_m=np.array([0.1, 0.2, 0.3]), sensor_height_m=0.4)
    assert obs.obstacle_points.shape == (2, 2)
    assert list(obs.point_heights_m) == [0.1, 0.3]
    with pytest.raises(ValueError, match="both or neither"):
        Observation((0, 0, 0), "T", np.zeros((1, 2)), (5, 0), point_heights_m=np.zeros(1))
    with pytest.raises(ValueError, match="one height per"):
        Observation((0, 0, 0), "T", np.zeros((2, 2)), (5, 0), point_heights_m=np.zeros(1),
                    sensor_height_m=0.4)
    plain = Observation((0, 0, 0), "T", np.zeros((2, 2)), (5, 0))
    assert plain.point_heights_m is None and plain.sensor_height_m is None


def test_a_back_out_keeps_off_the_cells_the_map_holds():
    """A back-out is checked against the scan and the map: the plank behind the robot is
    in the map from earlier scans but in no beam of this one (between two of the floor
    rings), and backing out onto it is refused; away from it the same back-out is made."""
    from planner.oracle import _Move

    cat = FootprintCatalogue([Footprint("T", "00", 2.0, 0.4)], travelling="T")
    planner = MapPlanner(cat, bounds=(0.0, 0.0, 8.0, 2.0))
    planner.reset((4.0, 1.0, 0.0), (7.5, 1.0), "T")
    obs = Observation((4.0, 1.0, 0.0), "T", np.array([[7.9, 1.9]]), (7.5, 1.0))
    back = _Move((2.0, 1.0), 0.0, "T")  # 2 m backwards: the rear end to x = 1.0
    assert planner._clear_of_map(obs, back)
    j, i, _ = planner.grid.cells(np.array([[1.3, 1.0], [1.3, 1.05]]))
    planner.grid.occupied[j, i] = True  # the plank the map holds
    assert not planner._clear_of_map(obs, back)
    assert planner._clear_of_map(obs, _Move((3.0, 1.0), 0.0, "T"))  # rear end at x = 2.0
    # cells the footprint stands on or against where it stands do not count
    j, i, _ = planner.grid.cells(np.array([[3.5, 1.0]]))  # under it now and after
    planner.grid.occupied[j, i] = True
    assert planner._clear_of_map(obs, _Move((3.0, 1.0), 0.0, "T"))
