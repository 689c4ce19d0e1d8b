"""Bug2 ends every run on a generated building: where its follower lost the boundary it hit
and went round a loop of its own path, or back and forth in a corner, it ran out of its
decisions before (planner/README.md, "Baselines: Bug2 and APF")."""

import pytest

from amoeba_bullet.scene import generate_building
from amoeba_bullet.simulation import Simulation


@pytest.mark.parametrize("seed, why", [(1011, "twice round a loop of its own path"),
                                       (1026, "went back and forth within 1.5 m")])
def test_bug2_ends_unreachable_where_its_follower_cycles(seed, why):
    scene, _ = generate_building(seed)
    with Simulation(scene, planner="bug2", engine="planar", max_decisions=1500,
                    max_time_s=1800) as sim:
        result = sim.run()
    assert result["status"] == "unreachable", result["status"]
    assert why in result["unreachable_reason"]
    assert result["decisions"] < 500
