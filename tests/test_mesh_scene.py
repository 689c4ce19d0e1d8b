"""Building meshes as scenes: cross-sections of the real surface for the planner, concave
triangle meshes for the physics, the scene-file options, ``scene from-mesh``."""

from __future__ import annotations

import numpy as np
import pybullet as p
import pytest
import shapely
import trimesh

from amoeba_bullet.cli import main
from amoeba_bullet.errors import UserInputError
from amoeba_bullet.scene import Scene, load_into_bullet, load_scene_file, slicing
from amoeba_bullet.scene.from_mesh import scene_from_mesh
from amoeba_bullet.scene.mesh_io import read_mesh

WALL_H = 1.2
SIZE = (8.0, 5.0)  # the building's outer walls, m


def building_polygon() -> shapely.Polygon:
    """Plan of the walls: an 8 x 5 m building, 0.2 m walls, two rooms joined by a 1 m doorway
    in the wall at x = 4 (one concave, connected solid)."""
    outer = shapely.box(0, 0, *SIZE)
    rooms = shapely.union_all([shapely.box(0.2, 0.2, 3.9, 4.8), shapely.box(4.1, 0.2, 7.8, 4.8),
                               shapely.box(3.8, 2.0, 4.2, 3.0)])
    return outer.difference(rooms)


def building_mesh(floor: bool = True, slab: bool = True) -> trimesh.Trimesh:
    """The walls extruded to WALL_H, a 0.1 m floor slab under them (top at z = 0) and a slab
    at 0.6-0.7 m over the left room (the robot fits under it), all in metres, z up."""
    parts = [trimesh.creation.extrude_polygon(building_polygon(), WALL_H)]
    if floor:
        parts.append(trimesh.creation.box((SIZE[0], SIZE[1], 0.1),
                                          trimesh.transformations.translation_matrix(
                                              (SIZE[0] / 2, SIZE[1] / 2, -0.05))))
    if slab:
        parts.append(trimesh.creation.box((2.0, 2.0, 0.1),
                                          trimesh.transformations.translation_matrix(
                                              (2.0, 2.5, 0.65))))
    return trimesh.util.concatenate(parts)


def scene_yaml(tmp_path, mesh_file: str, extra: str = "", size=(9.0, 6.0)) -> Scene:
    text = (f"name: m\nsize: [{size[0]}, {size[1]}]\nstart: {{xy: [2.0, 2.0]}}\n"
            f"goal: {{xy: [6.0, 3.5]}}\nmeshes:\n  - {{file: {mesh_file}, "
            f"position: [0.5, 0.5, 0.0]{extra}}}\n")
    path = tmp_path / "scene.yaml"
    path.write_text(text)
    return load_scene_file(path)


def free_area(scene: Scene) -> float:
    floor = shapely.box(0, 0, *scene.size)
    blocked = shapely.union_all([shapely.Polygon(q) for q in scene.obstacle_polygons()])
    return floor.area - blocked.intersection(floor).area


# ------------------------------------------------------------------ the planner's map
def test_concave_building_has_free_rooms_and_a_doorway(tmp_path):
    building_mesh().export(tmp_path / "b.obj")
    scene = scene_yaml(tmp_path, "b.obj")
    for xy in [(2.5, 1.5), (6.5, 4.0), (4.5, 3.0)]:  # both rooms and the doorway
        assert not scene.point_blocked(xy), xy
    for xy in [(4.5, 1.5), (0.6, 3.0), (5.0, 5.4)]:  # the inner wall and two outer walls
        assert scene.point_blocked(xy), xy
    # the same file with a hull per connected piece is one solid block
    with pytest.raises(UserInputError, match="start.xy: .* lies inside an obstacle"):
        scene_yaml(tmp_path, "b.obj", ", obstacles: hull")


def test_free_area_agrees_with_a_mid_band_slice(tmp_path):
    mesh = building_mesh()
    mesh.export(tmp_path / "b.obj")
    scene = scene_yaml(tmp_path, "b.obj")
    z0, z1 = (0.03, 0.45)
    section = mesh.section(plane_origin=(0, 0, (z0 + z1) / 2), plane_normal=(0, 0, 1))
    planar, _ = section.to_2D(to_2D=np.eye(4))
    slice_area = sum(poly.area for poly in planar.polygons_full)
    reference = scene.size[0] * scene.size[1] - slice_area
    assert abs(free_area(scene) - reference) < 0.02 * scene.size[0] * scene.size[1]
    assert abs(slice_area - building_polygon().area) < 1e-6  # the reference is right


def test_slab_above_the_band_is_free_and_a_thin_table_in_it_is_not(tmp_path):
    table = trimesh.creation.box((1.0, 0.6, 0.01),
                                 trimesh.transformations.translation_matrix((6.0, 2.0, 0.213)))
    trimesh.util.concatenate([building_mesh(), table]).export(tmp_path / "b.obj")
    scene = scene_yaml(tmp_path, "b.obj")
    assert not scene.point_blocked((2.5, 3.0))  # under the slab at 0.6 m
    assert scene.point_blocked((6.5, 2.5))  # the 1 cm table top at 0.21 m, between two cuts
    high = scene.obstacle_polygons((0.03, 0.8))
    assert scene.point_blocked((2.5, 3.0), polygons=high)


def sheet_room(ceiling_normal_down: bool | None) -> trimesh.Trimesh:
    """Four walls of single triangles sheets (not watertight) round a 3 x 3 m room, with a
    ceiling sheet at 1 m facing down (as seen from inside), facing up, or none."""
    corners = [(0, 0), (3, 0), (3, 3), (0, 3)]
    verts, faces = [], []
    for (x0, y0), (x1, y1) in zip(corners, corners[1:] + corners[:1], strict=True):
        k = len(verts)
        verts += [(x0, y0, 0), (x1, y1, 0), (x1, y1, 1), (x0, y0, 1)]
        faces += [(k, k + 1, k + 2), (k, k + 2, k + 3)]  # normals point into the room
    if ceiling_normal_down is not None:
        k = len(verts)
        verts += [(0, 0, 1), (3, 0, 1), (3, 3, 1), (0, 3, 1)]
        down = [(k, k + 2, k + 1), (k, k + 3, k + 2)]
        faces += down if ceiling_normal_down else [(a, c, b) for a, b, c in down]
    return trimesh.Trimesh(np.array(verts, float), np.array(faces), process=False)


def test_sheet_walls_are_walls_and_the_room_inside_is_free():
    for ceiling in (None, True):
        mesh = sheet_room(ceiling)
        region = slicing.band_region(mesh.vertices, mesh.faces, 0.03, 0.45)
        assert not region.contains(shapely.Point(1.5, 1.5)), ceiling
        assert region.contains(shapely.Point(0.0, 1.5)) and region.area < 0.2
    # a ceiling whose outside faces down into the room: the room is inside material
    solid = sheet_room(False)
    assert slicing.band_region(solid.vertices, solid.faces, 0.03, 0.45).contains(
        shapely.Point(1.5, 1.5))


def test_convex_pieces_cover_the_region_exactly():
    region = building_polygon()
    pieces = slicing.convex_pieces(region)
    assert len(pieces) < 40
    for piece in pieces:
        x, y = piece[:, 0], piece[:, 1]
        assert 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y) > 0  # counter-clockwise
        assert shapely.Polygon(piece).convex_hull.area == pytest.approx(
            shapely.Polygon(piece).area, abs=1e-9)
    union = shapely.union_all([shapely.Polygon(q) for q in pieces])
    assert union.symmetric_difference(region).area < 1e-6


# ------------------------------------------------------------------ options
def test_inches_y_up_give_the_metre_z_up_scene(tmp_path):
    metres = building_mesh()
    metres.export(tmp_path / "m.obj")
    inches = metres.copy()
    inches.apply_transform(trimesh.transformations.rotation_matrix(-np.pi / 2, (1, 0, 0)))
    inches.apply_scale(1 / 0.0254)
    assert inches.bounds[1, 1] > 40  # y is up, in inches
    inches.export(tmp_path / "in.obj")
    a = scene_from_mesh(tmp_path / "m.obj", check_reachable=False)
    b = scene_from_mesh(tmp_path / "in.obj", unit="inch", up="y", check_reachable=False)
    assert a.scene.size == b.scene.size
    assert np.array_equal(a.grid, b.grid)
    assert a.scene.start == b.scene.start and a.scene.goal == b.scene.goal
    assert free_area(a.scene) == pytest.approx(free_area(b.scene), abs=1e-3)
    c = scene_from_mesh(tmp_path / "in.obj", unit=0.0254, up="y", check_reachable=False)
    assert np.array_equal(a.grid, c.grid)


def test_floor_auto_puts_the_walking_surface_at_zero(tmp_path):
    raised = building_mesh()
    raised.apply_translation((0, 0, 0.6))  # the floor slab at 0.5-0.6 m, above the band
    raised.export(tmp_path / "r.obj")
    as_is = scene_yaml(tmp_path, "r.obj")
    assert not as_is.point_blocked((4.5, 1.5))  # the wall starts above the band
    auto = scene_yaml(tmp_path, "r.obj", ", floor: auto")
    assert auto.meshes[0].floor_offset_m() == pytest.approx(-0.6)
    assert auto.point_blocked((4.5, 1.5)) and not auto.point_blocked((2.5, 1.5))
    assert auto.meshes[0].world_vertices()[:, 2].min() == pytest.approx(-0.1)


def test_units_by_name_and_factor(tmp_path):
    mesh = building_mesh()
    mesh.apply_scale(100.0)
    mesh.export(tmp_path / "cm.obj")
    by_name = scene_yaml(tmp_path, "cm.obj", ", unit: cm")
    by_factor = scene_yaml(tmp_path, "cm.obj", ", unit: 0.01")
    assert np.allclose(by_name.meshes[0].world_vertices(), by_factor.meshes[0].world_vertices())
    assert by_name.point_blocked((4.5, 1.5)) and not by_name.point_blocked((2.5, 1.5))
    saved = by_name.save(tmp_path / "copy.yaml")
    assert "unit: cm" in saved.read_text()
    assert load_scene_file(saved).meshes[0].unit == "cm"


@pytest.fixture
def client():
    cid = p.connect(p.DIRECT)
    p.setGravity(0, 0, -9.81, physicsClientId=cid)
    yield cid
    p.disconnect(cid)


def test_mesh_floor_friction_and_floor_bodies(client, tmp_path):
    building_mesh().export(tmp_path / "b.obj")
    scene = scene_yaml(tmp_path, "b.obj", ", friction: 0.8, is_floor: true")
    handle = load_into_bullet(client, scene)
    assert handle.floor_ids and handle.floor_id in handle.floor_ids and not handle.floor_box
    assert not set(handle.floor_ids) & set(handle.body_ids)
    for body in handle.all_ids:  # no floor box: every body is a part of the mesh
        assert p.getDynamicsInfo(body, -1, physicsClientId=client)[1] == pytest.approx(0.8)
    assert p.getNumBodies(physicsClientId=client) == len(handle.all_ids)
    # a block dropped in a room rests on the mesh's floor and touches no obstacle body
    col = p.createCollisionShape(p.GEOM_BOX, halfExtents=[0.2, 0.2, 0.1],
                                 physicsClientId=client)
    block = p.createMultiBody(2.0, col, basePosition=[2.5, 1.5, 0.3], physicsClientId=client)
    for _ in range(240):
        p.stepSimulation(physicsClientId=client)
    z = p.getBasePositionAndOrientation(block, physicsClientId=client)[0][2]
    assert z == pytest.approx(0.1, abs=0.01)
    touching = {c[2] for c in p.getContactPoints(bodyA=block, physicsClientId=client)}
    assert touching and touching <= set(handle.floor_ids)
    # and one pushed against the inner wall touches an obstacle body, a concave mesh
    p.resetBasePositionAndOrientation(block, [4.5, 1.5, 0.6], [0, 0, 0, 1],
                                      physicsClientId=client)
    p.performCollisionDetection(physicsClientId=client)
    touching = {c[2] for c in p.getContactPoints(bodyA=block, physicsClientId=client)}
    assert touching & set(handle.body_ids)


def test_a_room_is_free_in_the_physics_too(client, tmp_path):
    """The concave mesh, not its hull: a ray across a room travels to the far wall."""
    building_mesh(floor=False).export(tmp_path / "b.obj")
    scene = scene_yaml(tmp_path, "b.obj")
    load_into_bullet(client, scene)
    hit = p.rayTest([1.0, 2.0, 0.3], [5.0, 2.0, 0.3], physicsClientId=client)[0]
    assert hit[0] >= 0 and hit[3][0] == pytest.approx(4.4, abs=0.01)  # the inner wall


def test_the_chase_camera_sees_the_robot_inside_walls(client):
    """A red block ringed by 3 m walls 2.5 m away: the camera outside the ring sees only
    wall, unless what is between it and the block is cut away."""
    from amoeba_bullet.animation import CUTAWAY_M, render_frame

    for cx, cy, hx, hy in [(2.5, 0, 0.1, 2.6), (-2.5, 0, 0.1, 2.6), (0, 2.5, 2.6, 0.1),
                           (0, -2.5, 2.6, 0.1)]:
        col = p.createCollisionShape(p.GEOM_BOX, halfExtents=[hx, hy, 1.5],
                                     physicsClientId=client)
        vis = p.createVisualShape(p.GEOM_BOX, halfExtents=[hx, hy, 1.5],
                                  rgbaColor=[0.7, 0.7, 0.7, 1], physicsClientId=client)
        p.createMultiBody(0, col, vis, basePosition=[cx, cy, 1.5], physicsClientId=client)
    vis = p.createVisualShape(p.GEOM_BOX, halfExtents=[0.4, 0.4, 0.2], rgbaColor=[1, 0, 0, 1],
                              physicsClientId=client)
    p.createMultiBody(0, -1, vis, basePosition=[0, 0, 0.2], physicsClientId=client)

    def red(img):
        return int(np.sum((img[:, :, 0] > 200) & (img[:, :, 1] < 60) & (img[:, :, 2] < 60)))

    for yaw in (0.0, 90.0):
        assert red(render_frame(client, (0, 0, 0.2), yaw)) == 0
        assert red(render_frame(client, (0, 0, 0.2), yaw, cutaway_m=CUTAWAY_M)) > 500


# ------------------------------------------------------------------ loading once, errors
@pytest.mark.slow
def test_mesh_is_read_once_and_obstacles_computed_once(tmp_path, monkeypatch):
    building_mesh().export(tmp_path / "b.obj")
    first = read_mesh(tmp_path / "b.obj", "meshes[0].file")
    assert read_mesh(tmp_path / "b.obj", "meshes[0].file") is first
    calls = []
    real = slicing.band_region
    monkeypatch.setattr(slicing, "band_region", lambda *a: calls.append(1) or real(*a))
    from amoeba_bullet.simulation import Simulation

    scene = scene_yaml(tmp_path, "b.obj")
    assert scene.meshes[0].mesh is first
    sim = Simulation(scene, "shape-shifting", engine="planar", max_decisions=2)
    sim.run()
    scene.occupancy_grid(0.1)
    assert len(calls) == 1
    assert scene.obstacle_polygons() is scene.obstacle_polygons()


BAD = [
    ("missing.obj", None, ["missing.obj", "does not exist", "MESH"]),
    ("empty.stl", b"", ["empty.stl", "no triangles", "MESH"]),
    ("text.obj", b"this is not a mesh\n", ["text.obj", "no triangles"]),
    ("junk.glb", b"junk", ["junk.glb", "cannot read"]),
]


@pytest.mark.parametrize("name,content,words", BAD)
def test_bad_mesh_files_are_one_line_exit_2(tmp_path, capsys, name, content, words):
    if content is not None:
        (tmp_path / name).write_bytes(content)
    code = main(["scene", "from-mesh", str(tmp_path / name), "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1 and "Traceback" not in err
    for word in words:
        assert word in err


def test_bad_units_and_keys_name_the_key(tmp_path, capsys):
    building_mesh().export(tmp_path / "b.obj")
    code = main(["scene", "from-mesh", str(tmp_path / "b.obj"), "--unit", "furlong",
                 "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err.strip()
    assert code == 2 and "--unit" in err and "furlong" in err and len(err.splitlines()) == 1
    for extra, key in [(", unit: furlong", "meshes[0].unit"), (", up: x", "meshes[0].up"),
                       (", floor: lowest", "meshes[0].floor"),
                       (", friction: -1", "meshes[0].friction"),
                       (", obstacles: boxes", "meshes[0].obstacles")]:
        with pytest.raises(UserInputError) as err:
            scene_yaml(tmp_path, "b.obj", extra)
        assert key in str(err.value) and "scene.yaml" in str(err.value)


def test_loader_warnings_are_one_line(tmp_path, capsys, monkeypatch):
    import logging

    building_mesh().export(tmp_path / "b.obj")
    real = trimesh.load

    def noisy(*args, **kw):  # what the COLLADA reader does on a missing texture
        try:
            raise FileNotFoundError("texture.png")
        except FileNotFoundError:
            logging.getLogger("trimesh").warning("unable to load emissive texture",
                                                 exc_info=True)
        return real(*args, **kw)

    monkeypatch.setattr(trimesh, "load", noisy)
    read_mesh(tmp_path / "b.obj", "meshes[0].file")
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "texture" in err and "b.obj" in err


# ------------------------------------------------------------------ scene from-mesh
def test_start_and_goal_are_far_apart_in_different_rooms(tmp_path):
    building_mesh().export(tmp_path / "b.obj")
    made = scene_from_mesh(tmp_path / "b.obj", check_reachable=False)
    scene = made.scene
    assert scene.size == (9.0, 6.0) and scene.meshes[0].is_floor
    (sx, sy), (gx, _) = scene.start.xy, scene.goal.xy
    assert (sx - 4.5) * (gx - 4.5) < 0  # one in each room (the inner wall at x = 4.5)
    assert abs(sx - gx) > 3.0
    assert 0.5 < made.free_share < 0.9
    assert not scene.point_blocked((sx, sy)) and not scene.point_blocked(scene.goal.xy)
    open_mesh = building_mesh(floor=False)
    open_mesh.export(tmp_path / "walls.obj")
    assert not scene_from_mesh(tmp_path / "walls.obj", check_reachable=False
                               ).scene.meshes[0].is_floor


@pytest.mark.slow
def test_from_mesh_writes_a_scene_with_start_and_goal_in_different_rooms(tmp_path, capsys):
    building_mesh().export(tmp_path / "b.obj")
    code = main(["scene", "from-mesh", str(tmp_path / "b.obj"), "--out", str(tmp_path / "o")])
    assert code == 0
    out = capsys.readouterr().out
    assert "reachable by" in out
    scene = load_scene_file(tmp_path / "o" / "b.yaml")
    assert (tmp_path / "o" / "topdown.png").stat().st_size > 1000
    assert scene.size == (9.0, 6.0) and scene.meshes[0].is_floor
    given = scene_from_mesh(tmp_path / "b.obj", start=(2.0, 3.0), goal=(7.0, 1.5))
    assert given.scene.start.xy == (2.0, 3.0) and "any" in given.reachable_by
    with pytest.raises(UserInputError, match="--goal"):
        scene_from_mesh(tmp_path / "b.obj", start=(2.0, 3.0), goal=(4.5, 1.5))
