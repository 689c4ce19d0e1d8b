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
