"""A plain OBJ of a building, made here as a user would export one: two rooms joined by a
doorway at robot height, walls and floor merged into one triangle mesh in metres.
``scene from-mesh`` makes it a scene with the start in one room and the goal in the other;
the scene loads, a scan's cloud lies on the mesh within the scanner's noise, and the
shape-shifting and fixed robots reach the goal in both engines."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
import trimesh

from amoeba_bullet.cli import main
from amoeba_bullet.scene import load_scene_file
from amoeba_bullet.scene.from_mesh import MARGIN_M

pytestmark = pytest.mark.slow  # the scene is made once with the oracle's check (13 s)

WALL_H = 1.5
WALL_T = 0.2
ROOM = 3.5  # inner side of each square room, m
DOOR_W = 1.6  # the doorway in the wall between the rooms (T is 1.08 m wide), m
#: Distance (m) a band point of a noiseless scan may lie from the mesh surface: PyBullet's
#: contact margins on concave meshes and the float32 ray casts stay well inside it.
SURFACE_TOL_M = 0.01
#: A noisy range is off by more than this many standard deviations about once in 1.7
#: million beams; a scan has about 1500 in the body band.
NOISE_SIGMAS = 5.0


def plan() -> shapely.Polygon:
    """The walls: two ROOM x ROOM rooms side by side, 0.2 m walls, a doorway DOOR_W wide
    in the middle of the wall between them."""
    x1 = WALL_T + ROOM  # the inner wall from x1 to x1 + WALL_T
    outer = shapely.box(0, 0, 2 * ROOM + 3 * WALL_T, ROOM + 2 * WALL_T)
    mid = WALL_T + ROOM / 2
    free = shapely.union_all([
        shapely.box(WALL_T, WALL_T, x1, WALL_T + ROOM),
        shapely.box(x1 + WALL_T, WALL_T, 2 * ROOM + 2 * WALL_T, WALL_T + ROOM),
        shapely.box(x1 - 0.01, mid - DOOR_W / 2, x1 + WALL_T + 0.01, mid + DOOR_W / 2)])
    return outer.difference(free)


def building_obj(path) -> trimesh.Trimesh:
    """Walls extruded to WALL_H on a 0.15 m floor slab (its top at z = 0), merged into one
    mesh, written as OBJ; returns the mesh as written."""
    walls = trimesh.creation.extrude_polygon(plan(), WALL_H)
    (x0, y0), (x1, y1) = walls.bounds[0, :2], walls.bounds[1, :2]
    slab = trimesh.creation.box((x1 - x0, y1 - y0, 0.15), trimesh.transformations
                                .translation_matrix(((x0 + x1) / 2, (y0 + y1) / 2, -0.075)))
    mesh = trimesh.util.concatenate([walls, slab])
    mesh.export(path)
    return mesh


#: Start and goal in the scene's frame (the mesh moved by MARGIN_M): the middles of the
#: two rooms, on the line through the doorway.
MID_Y = MARGIN_M + WALL_T + ROOM / 2
START = (MARGIN_M + WALL_T + ROOM / 2, MID_Y)
GOAL = (MARGIN_M + 2 * WALL_T + 1.5 * ROOM, MID_Y)


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    """(scene, the mesh in the scene's frame, the scene file) from ``scene from-mesh
    --start --goal``."""
    out = tmp_path_factory.mktemp("building")
    mesh = building_obj(out / "two_rooms.obj")
    code = main(["scene", "from-mesh", str(out / "two_rooms.obj"), "--out", str(out / "s"),
                 "--start", f"{START[0]},{START[1]}", "--goal", f"{GOAL[0]},{GOAL[1]}"])
    assert code == 0
    scene = load_scene_file(out / "s" / "two_rooms.yaml")
    item = scene.meshes[0]
    world = trimesh.Trimesh(item.world_vertices(), np.asarray(item.load_mesh().faces),
                            process=False)
    assert np.allclose(world.bounds, mesh.bounds + (MARGIN_M, MARGIN_M, 0.0), atol=1e-6)
    assert world.area == pytest.approx(mesh.area)
    return scene, world, out / "s" / "two_rooms.yaml"


def test_the_obj_loads_with_rooms_doorway_and_walls(made):
    scene, _, _ = made
    assert scene.meshes[0].is_floor  # its own slab is the floor
    assert scene.start.xy == START and scene.goal.xy == GOAL
    inner_wall_x = MARGIN_M + WALL_T + ROOM + WALL_T / 2
    assert (START[0] - inner_wall_x) * (GOAL[0] - inner_wall_x) < 0  # different rooms
    for xy in (START, GOAL, (inner_wall_x, MID_Y)):  # both rooms and the doorway
        assert not scene.point_blocked(xy), xy
    for xy in ((inner_wall_x, MID_Y + DOOR_W / 2 + 0.3), (inner_wall_x, MID_Y - DOOR_W / 2 - 0.3),
               (MARGIN_M + 0.1, MID_Y)):  # the inner wall beside the doorway, an outer wall
        assert scene.point_blocked(xy), xy


def band_distances(scene, mesh: trimesh.Trimesh, noise_std_m: float, seed: int = 0):
    """Distances (m) from the mesh surface of the world points in the body band of one scan
    by the bullet engine's scanner on the robot at the start, with range noise, and the
    points' azimuths about the sensor (deg)."""
    from amoeba_bullet.configurations import default_catalogue
    from amoeba_bullet.engines import BulletContext, scanner_params
    from amoeba_bullet.scanner import LaserScanner

    context = BulletContext(scene, "T", default_catalogue())
    try:
        scanner = LaserScanner(context.world.client, scanner_params(noise_std_m),
                               mount=(context.robot.body, context.robot.laser_link))
        scan = scanner.scan(rng=np.random.default_rng(seed))
    finally:
        context.close()
    pts = in_band(scan.points_world, scan.z_band_m)
    _, dist, _ = trimesh.proximity.closest_point(mesh, pts)
    azimuths = np.degrees(np.arctan2(pts[:, 1] - scan.origin_world[1],
                                     pts[:, 0] - scan.origin_world[0]))
    return dist, azimuths


@pytest.mark.parametrize("noise_std_m", [0.0, 0.01])
def test_the_scan_cloud_lies_on_the_mesh_within_the_noise(made, noise_std_m):
    scene, mesh, _ = made
    dist, azimuths = band_distances(scene, mesh, noise_std_m)
    # the walls all round are seen in the band: a point in nearly every degree of azimuth
    seen = np.unique(np.floor(azimuths).astype(int) % 360)
    assert len(seen) >= 350, f"band points in {len(seen)} of 360 degrees"
    assert_on_surface(dist, noise_std_m)


def assert_on_surface(dist: np.ndarray, noise_std_m: float) -> None:
    """Every distance within the noise bound, and the noise there: with range noise the
    points leave the surface by about its size (a ray meeting a wall at an angle moves off
    it by less than the range error), without it they lie on it."""
    assert dist.max() <= NOISE_SIGMAS * noise_std_m + SURFACE_TOL_M
    if noise_std_m:
        assert 0.2 * noise_std_m < np.median(dist) < 1.5 * noise_std_m
    else:
        assert np.median(dist) < 1e-3


def in_band(points: np.ndarray, band=(0.03, 0.45)) -> np.ndarray:
    return points[(points[:, 2] >= band[0]) & (points[:, 2] <= band[1])]


@pytest.mark.parametrize("noise_std_m", [0.0, 0.01])
def test_the_scan_command_cloud_lies_on_the_mesh(made, tmp_path, noise_std_m):
    """``amoeba-bullet scan`` (no robot, 8 layers) writes a PLY whose band points lie on
    the mesh within the noise."""
    _, mesh, scene_file = made
    out = tmp_path / "cloud.ply"
    code = main(["scan", "--scene", str(scene_file), "--pose", f"{GOAL[0]},{GOAL[1]},30",
                 "--layers", "8", "--noise", str(noise_std_m), "--seed", "3",
                 "--out", str(out)])
    assert code == 0
    points = in_band(np.asarray(trimesh.load(out).vertices))
    assert len(points) > 500
    _, dist, _ = trimesh.proximity.closest_point(mesh, points)
    assert_on_surface(dist, noise_std_m)


@pytest.mark.parametrize("engine", ["planar", "bullet"])
@pytest.mark.parametrize("planner", ["shape-shifting", "fixed"])
def test_robots_reach_the_goal_in_the_other_room(made, engine, planner):
    from amoeba_bullet.simulation import Simulation

    scene, _, _ = made
    result = Simulation(scene, planner, engine=engine, max_decisions=60,
                        max_time_s=120.0).run()
    assert result["status"] == "reached", result["status"]
    assert result["contacts_with_scene"] == 0 or engine == "planar"
    if engine == "bullet":
        assert result["max_penetration_m"] < 0.01
