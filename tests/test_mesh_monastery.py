"""A real building mesh nobody here made: ``pybullet_data``'s samurai_monastry.obj, a walled
courtyard in metres with y up. ``scene from-mesh`` makes it a scene; it loads, scans, and
every planner runs on it in both engines (short budgets)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pybullet_data
import pytest
import shapely

from amoeba_bullet.cli import main
from amoeba_bullet.scene import load_scene_file

MONASTERY = Path(pybullet_data.getDataPath()) / "samurai_monastry.obj"

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def monastery(tmp_path_factory):
    out = tmp_path_factory.mktemp("monastery")
    assert main(["scene", "from-mesh", str(MONASTERY), "--up", "y", "--out", str(out)]) == 0
    return load_scene_file(out / "samurai_monastry.yaml")


def test_the_courtyard_is_free_and_its_walls_are_walls(monastery):
    scene = monastery
    item = scene.meshes[0]
    assert item.up == "y" and item.floor == "auto"
    assert item.floor_offset_m() == pytest.approx(0.02, abs=0.005)  # its ground at -0.02 m
    grid, _, res = scene.occupancy_grid(0.1)
    free = 1.0 - grid.mean()
    assert 0.6 < free < 0.95  # a hull would block nearly all of it
    sx, sy = scene.size
    assert not scene.point_blocked((sx / 2, sy / 2))  # the middle of the courtyard
    # start and goal far apart, both free, at opposite sides of the courtyard
    assert np.hypot(*np.subtract(scene.start.xy, scene.goal.xy)) > 0.5 * np.hypot(sx, sy)


@pytest.mark.parametrize("engine", ["planar", "bullet"])
@pytest.mark.parametrize("planner", ["shape-shifting", "shape-shifting-no-memory", "fixed",
                                     "bug2", "apf", "oracle"])
def test_planners_run_in_the_monastery(monastery, engine, planner):
    from amoeba_bullet.simulation import Simulation

    sim = Simulation(monastery, planner, engine=engine, max_decisions=4, max_time_s=20.0)
    result = sim.run()
    assert result["status"] in ("timeout", "reached")
    if planner in ("shape-shifting", "fixed"):
        assert result["path_length_m"] > 1.0  # it drove
    else:
        assert result["path_length_m"] > 0.0
    assert result["contacts_with_scene"] == 0  # standing on the mesh's ground is no contact
    if engine == "bullet":
        handle = sim.handle
        assert set(handle.floor_ids) - {handle.floor_id}  # the mesh's ground: floor bodies
        scan = sim.scanner.scan()
        blocked = shapely.union_all([shapely.Polygon(q) for q in monastery.obstacle_polygons()])
        dist = shapely.distance(blocked, shapely.points(scan.planar_points))
        assert len(scan.planar_points) > 50
        assert np.quantile(dist, 0.95) < 0.05  # the cloud lies on the planner's obstacles
