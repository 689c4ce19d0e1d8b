"""The mapping planner in physics: the bullet engine passes its tilted beams' heights on,
the map keeps the low rubble they pass over, and long shapes turn on the spot before they
drive as the planner checked their steps."""

import math

import numpy as np
import pytest

from amoeba_bullet.configurations import default_catalogue
from amoeba_bullet.engines import TURN_FIRST_MAX_DEG, turn_first_deg
from amoeba_bullet.robot import STEP_TURN_TOLERANCE_DEG


def test_long_shapes_turn_on_the_spot_for_smaller_turns():
    cat = default_catalogue()
    t, d = turn_first_deg(cat["T"].footprint), turn_first_deg(cat["d"].footprint)
    assert STEP_TURN_TOLERANCE_DEG <= d < t < TURN_FIRST_MAX_DEG
    # the farthest point of d (1.3 m from its centre) swings by at most 0.1 m unturned
    fp = cat["d"].footprint
    assert math.hypot(fp.length_m / 2, fp.width_m / 2) * math.radians(d) < 0.1


@pytest.mark.slow
def test_the_bullet_engine_gives_the_heights_of_its_planar_points():
    from amoeba_bullet.scene import generate_building
    from amoeba_bullet.simulation import Simulation

    scene, _ = generate_building(1007)
    with Simulation(scene, planner="shape-shifting-map", engine="bullet",
                    max_decisions=2) as sim:
        pts = sim.engine.sense(None)
        heights, sensor_z = sim.engine.scan_heights()
        assert heights.shape == (len(pts),)
        assert ((heights >= 0.03) & (heights <= 0.45)).all()
        assert abs(sensor_z - 0.42) < 0.02
        sim.run()
        grid = sim.planner.grid
        assert np.isfinite(grid.top[:-1][grid.occupied.reshape(-1)]).all()


@pytest.mark.slow
def test_no_contact_with_the_lumber_of_building_1007():
    """Building 1007: the mapping planner used to forget a plank's end once its scans
    stopped hitting it (the higher beams crossing it in the plane erased it) and turned a
    2.56 m long d into it (843 contact steps, 8.9 mm deep)."""
    from amoeba_bullet.scene import generate_building
    from amoeba_bullet.simulation import Simulation

    scene, _ = generate_building(1007)
    with Simulation(scene, planner="shape-shifting-map", engine="bullet", max_decisions=1500,
                    max_time_s=1800) as sim:
        res = sim.run()
    assert res["status"] == "reached"
    assert res["contacts_with_scene"] == 0, res["max_penetration_m"]


@pytest.mark.slow
def test_a_noisy_scanner_leaves_the_way_open():
    """With 2 cm range noise the steep layers' floor returns used to rise into the body
    band round the robot, and the map closed every way after the first scan
    ('unreachable' after 1 decision); the scanner now tells them from obstacles."""
    from amoeba_bullet.scene import generate_building
    from amoeba_bullet.simulation import Simulation

    scene, _ = generate_building(1000)
    with Simulation(scene, planner="shape-shifting-map", engine="bullet", noise_std_m=0.02,
                    max_decisions=200) as sim:
        res = sim.run()
    assert res["status"] == "reached", res.get("reason")
    assert res["contacts_with_scene"] == 0
