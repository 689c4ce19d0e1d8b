"""Scene file model: loading, strict validation, saving, polygons and occupancy grid."""

from __future__ import annotations

import textwrap

import numpy as np
import pytest
import trimesh

from amoeba_bullet.errors import UserInputError
from amoeba_bullet.scene import Scene, load_scene_file, preset_names, resolve_scene

BASIC = """\
name: basic
size: [10.0, 6.0]
boundary: {height: 1.5, thickness: 0.2}
start: {xy: [1.0, 3.0], yaw_deg: 0}
goal: {xy: [9.0, 3.0]}
walls:
  - {points: [[5, 0], [5, 2.5]], thickness: 0.2, height: 1.5}
boxes:
  - {center: [3.0, 3.0, 0.3], size: [1.0, 0.4, 0.6], yaw_deg: 30}
  - {center: [7.0, 4.5, 0.6], size: [2.0, 1.0, 0.1], tag: slab}
"""


def write(tmp_path, text, name="scene.yaml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def test_load_basic_fields(tmp_path):
    scene = load_scene_file(write(tmp_path, BASIC))
    assert scene.name == "basic"
    assert scene.size == (10.0, 6.0)
    assert scene.start.xy == (1.0, 3.0) and scene.goal.yaw_deg == 0.0
    assert len(scene.walls) == 1 and len(scene.boxes) == 2
    assert Scene.load(tmp_path / "scene.yaml") == scene


def test_save_round_trip_and_bytes_stable(tmp_path):
    scene = load_scene_file(write(tmp_path, BASIC))
    a = scene.save(tmp_path / "out" / "a.yaml")
    again = load_scene_file(a)
    assert again.to_dict(a.parent) == scene.to_dict(a.parent)
    b = again.save(tmp_path / "out" / "b.yaml")
    assert a.read_bytes() == b.read_bytes()


@pytest.mark.parametrize(
    "patch, needle",
    [
        (("name: basic", "name: basic\ncolour: red"), "colour"),
        (("size: [10.0, 6.0]", "size: [10.0]"), "size"),
        (("size: [10.0, 6.0]", "size: [10.0, -6.0]"), "size[1]"),
        (("yaw_deg: 30", "yaw_deg: thirty"), "boxes[0].yaw_deg"),
        (("thickness: 0.2, height: 1.5}", "thickness: 0.2, height: 1.5, hieght: 2}"), "hieght"),
        (("goal: {xy: [9.0, 3.0]}", "goal: {xy: [3.0, 3.0]}"), "goal.xy"),
        (("start: {xy: [1.0, 3.0], yaw_deg: 0}", "start: {xy: [5.0, 1.0]}"), "start.xy"),
        (("start: {xy: [1.0, 3.0], yaw_deg: 0}", "start: {xy: [11.0, 3.0]}"), "outside the floor"),
        (("goal: {xy: [9.0, 3.0]}\n", ""), "goal"),
    ],
)
def test_rejects_bad_values_naming_the_key(tmp_path, patch, needle):
    old, new = patch
    assert old in BASIC
    path = write(tmp_path, BASIC.replace(old, new))
    with pytest.raises(UserInputError) as err:
        load_scene_file(path)
    message = str(err.value)
    assert needle in message
    assert "\n" not in message


def test_start_under_a_high_slab_is_free(tmp_path):
    text = BASIC.replace("goal: {xy: [9.0, 3.0]}", "goal: {xy: [7.0, 4.5]}")
    scene = load_scene_file(write(tmp_path, text))  # the slab's underside is 0.55 m up
    assert not scene.point_blocked((7.0, 4.5))
    assert scene.point_blocked((7.0, 4.5), z_band=(0.03, 0.6))


def test_missing_mesh_file_and_bad_yaml(tmp_path):
    path = write(tmp_path, BASIC + "meshes:\n  - {file: nowhere.obj}\n")
    with pytest.raises(UserInputError, match="nowhere.obj"):
        load_scene_file(path)
    with pytest.raises(UserInputError, match="not valid YAML"):
        load_scene_file(write(tmp_path, "name: [unclosed\n", "bad.yaml"))
    with pytest.raises(UserInputError, match="does not exist"):
        load_scene_file(tmp_path / "absent.yaml")


def two_cubes(path):
    a = trimesh.creation.box(extents=[0.4, 0.4, 0.4])
    a.apply_translation([0, 0, 0.2])
    b = trimesh.creation.box(extents=[0.2, 0.2, 0.2])
    b.apply_translation([1.0, 0, 0.1])
    trimesh.util.concatenate([a, b]).export(path)


def test_mesh_components_become_solids(tmp_path):
    two_cubes(tmp_path / "cubes.obj")
    text = BASIC + ("meshes:\n  - {file: cubes.obj, position: [2, 5, 0], yaw_deg: 90, "
                    "scale: 1.0, obstacles: hull}\n")
    scene = load_scene_file(write(tmp_path, text))
    meshes = [s for s in scene.solids() if s.kind == "mesh"]
    assert len(meshes) == 2
    # yaw 90: the small cube sits at (2, 6)... clipped to x = 2, y = 5 + 1 = 6
    assert scene.point_blocked((2.0, 5.0)) and scene.point_blocked((2.0, 5.95))
    assert not scene.point_blocked((2.0, 5.5))
    scene.save(tmp_path / "sub" / "copy.yaml")
    assert "../cubes.obj" in (tmp_path / "sub" / "copy.yaml").read_text()
    assert len(load_scene_file(tmp_path / "sub" / "copy.yaml").solids()) == len(scene.solids())


def test_polygons_and_grid(tmp_path):
    scene = load_scene_file(write(tmp_path, BASIC))
    polys = scene.obstacle_polygons()
    assert len(polys) == 4 + 1 + 1  # boundary, wall, box; the high slab is not an obstacle
    for poly in polys:
        x, y = poly[:, 0], poly[:, 1]
        assert 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y) > 0  # counter-clockwise
    grid, origin, res = scene.occupancy_grid(0.05)
    assert grid.shape == (120, 200) and origin == (0.0, 0.0) and res == 0.05

    def cell(x, y):
        return grid[int(y / res), int(x / res)]

    assert cell(5.0, 1.0) and not cell(5.0, 3.0)  # wall, then the opening above it
    assert cell(0.1, 3.0) and cell(9.9, 3.0)  # boundary
    assert cell(3.0, 3.0) and not cell(7.0, 4.5)  # box; free under the slab
    high, _, _ = scene.occupancy_grid(0.05, z_band=(0.03, 0.7))
    assert high[int(4.5 / res), int(7.0 / res)]


def test_thin_obstacle_not_lost_in_grid(tmp_path):
    text = BASIC + "  - {center: [2.0, 1.0, 0.1], size: [1.0, 0.01, 0.2]}\n"
    scene = load_scene_file(write(tmp_path, text))
    grid, _, res = scene.occupancy_grid(0.1)
    assert grid[int(1.0 / res), int(2.0 / res)]


def test_resolve_scene(tmp_path):
    path = write(tmp_path, BASIC)
    assert resolve_scene(str(path)) == path
    with pytest.raises(UserInputError) as err:
        resolve_scene("no-such-preset")
    assert "no-such-preset" in str(err.value)
    for name in preset_names():
        assert name in str(err.value)
        assert resolve_scene(name).is_file()


def test_the_readme_scene_file_example_loads_and_runs(tmp_path):
    """The README's scene-file example, as written (its rubble.obj made here), loads, and
    the robot fits at its start."""
    from pathlib import Path

    import trimesh

    from amoeba_bullet.simulation import Simulation

    readme = (Path(__file__).parent.parent / "README.md").read_text()
    block = readme.split("### Scene files", 1)[1].split("```yaml", 1)[1].split("```", 1)[0]
    trimesh.creation.box((0.6, 0.6, 0.4)).export(tmp_path / "rubble.obj")
    # a 0.5 m cube in inches, centred on its origin: floor: auto stands it on the floor
    trimesh.creation.box((19.7, 19.7, 19.7)).export(tmp_path / "ruin.obj")
    (tmp_path / "my-scene.yaml").write_text(block)
    scene = load_scene_file(tmp_path / "my-scene.yaml")
    assert scene.generator and scene.meshes and scene.walls and scene.boxes
    assert scene.meshes[1].world_vertices()[:, 2].min() == pytest.approx(0.0)  # floor: auto
    with Simulation(tmp_path / "my-scene.yaml", engine="planar", max_decisions=1) as sim:
        sim.run()
