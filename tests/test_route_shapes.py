"""The route through the scan with every shape of the robot, and rule 2 of the memory for
its changes of shape (planner/README.md, "A route through the scan where a side closes")."""

import math

import numpy as np
import pytest

from planner import make_planner
from planner.memory import MemoryEntry
from planner.oracle import OraclePath


@pytest.mark.slow
def test_a_start_pocket_left_only_through_a_shape_between_is_left():
    # generated building 8125: the T starts in a rubble pocket that no T -> d sweep has
    # room in; the oracle keeping d_s leaves it only through T -> C -> d. With the route's
    # three shapes (current, travelling, narrow) the scan held no route and the run ended
    # `unreachable` after 32 decisions, still in the pocket
    from amoeba_bullet.scene import generate_building
    from amoeba_bullet.simulation import Simulation

    scene, _ = generate_building(8125)
    with Simulation(scene, planner="shape-shifting", engine="planar", max_decisions=60,
                    max_time_s=1800) as sim:
        result = sim.run()
    assert result["status"] != "unreachable", result.get("unreachable_reason")
    shapes = {d.configuration for d in sim.episode.decisions}
    assert shapes - {"T", "d"}, shapes  # a shape between was taken
    x_end = max(d.target_xy[0] for d in sim.episode.decisions)
    assert x_end > 3.3, x_end  # out of the pocket (its rubble ends at x = 3.2 m)


def _path(points, configurations) -> OraclePath:
    pts = np.asarray(points, dtype=float)
    length = float(np.sum(np.hypot(*np.diff(pts, axis=0).T)))
    changes = sum(configurations[i] != configurations[i - 1]
                  for i in range(1, len(configurations)))
    return OraclePath(pts, list(configurations), length, changes, np.zeros(len(pts)))


@pytest.mark.parametrize("use_memory", [True, False])
def test_a_route_changing_shape_where_rule_2_bans_it_is_banned(use_memory):
    from planner.scenarios import example_catalogue

    catalogue = example_catalogue()
    name = "shape-shifting" if use_memory else "shape-shifting-no-memory"
    pl = make_planner(name, catalogue, seed=0)
    pl.reset((0.0, 0.0, 0.0), (10.0, 0.0), "T")
    entry = pl.memory_table.store(MemoryEntry((1.0, 0.0), "01", "d", "T"))
    into_d = _path([(0.0, 0.0), (1.5, 0.0), (3.0, 0.0)], ["T", "T", "d"])
    back_to_t = _path([(0.0, 0.0), (1.5, 0.0), (3.0, 0.0)], ["d", "d", "T"])
    far = _path([(0.0, 0.0), (4.0, 0.0), (5.0, 0.0)], ["T", "T", "d"])
    assert not pl._route_banned(into_d)  # eta = 0: no ban yet
    pl.memory_table.mark_reached(entry)
    # the change is made at the point before it, 0.5 m from P_mi
    assert pl._route_banned(into_d) is use_memory
    assert not pl._route_banned(back_to_t)  # changing back to the travelling shape
    assert not pl._route_banned(far)  # 3 m from P_mi, beyond the 2 m radius
    assert math.isclose(pl.params.memory_ban_radius_m, 2.0)


def test_rule_2_bans_a_route_back_into_the_passage_it_came_out_of():
    # the robot changed to "d" at P_mi = (1, 0), drove north into a dead end up to (1, 4)
    # and came back. A route changing to "d" near P_mi again is banned where its way in "d"
    # goes back into that passage, beyond the 2 m disc round P_mi; one going east through
    # another gap is "the other path" of the paper's rule 2
    from planner.scenarios import example_catalogue

    pl = make_planner("shape-shifting", example_catalogue(), seed=0)
    pl.reset((0.0, 0.0, 0.0), (10.0, 0.0), "T")
    entry = pl.memory_table.store(MemoryEntry((1.0, 0.0), "01", "d", "T"))
    pl.memory_table.mark_reached(entry)
    entry.passage = np.array([(1.0, y) for y in np.arange(0.0, 4.01, 0.25)])
    north = _path([(0.0, 0.0), (1.2, 0.2), (1.3, 2.5), (1.2, 3.5)], ["T", "T", "d", "d"])
    east = _path([(0.0, 0.0), (1.2, 0.2), (2.5, 0.3), (4.0, 0.3)], ["T", "T", "d", "d"])
    short = _path([(0.0, 0.0), (1.2, 0.2), (1.5, 1.5), (1.6, 1.6)], ["T", "T", "d", "T"])
    assert pl._route_banned(north)
    assert not pl._route_banned(east)
    assert not pl._route_banned(short)  # its "d" never leaves the disc round P_mi
    # a passage that never leaves the disc cannot be told from P_mi's surroundings
    entry.passage = np.array([(1.0, 0.0), (1.0, 1.5)])
    assert pl._route_banned(east)
    # and the ban ends as before: lifted once, or by a newer row
    entry.passage = np.array([(1.0, y) for y in np.arange(0.0, 4.01, 0.25)])
    assert pl.memory_table.lift_ban() and not pl._route_banned(north)


@pytest.mark.slow
def test_a_gap_beside_the_place_returned_to_is_still_taken():
    # a 16 x 16 m building with 3 x 3 rooms: the "d" goes north from P_mi into a room whose
    # far gap nothing fits and returns; the way on is a change 0.3 m from P_mi into the
    # doorway east and a gap only "d" fits. With every route's change within 2 m of P_mi
    # banned, the routes went round in T one after another: `unreachable` after 642
    # decisions
    from amoeba_bullet.scene import generate_building
    from amoeba_bullet.simulation import Simulation

    scene, _ = generate_building(8415, extent=(16.0, 16.0), rooms=(3, 3),
                                 rubble_density=0.4, n_d_gaps=3)
    with Simulation(scene, planner="shape-shifting", engine="planar", max_decisions=400,
                    max_time_s=1800) as sim:
        result = sim.run()
    assert result["status"] == "reached", result.get("unreachable_reason")
    assert result["memory_returns"] >= 1
