"""Scenes: the YAML scene file model, the collapsed-building generator, PyBullet loading.

Public API::

    Scene, load_scene_file(path)             # model + strict validation (scene/model.py)
    Scene.occupancy_grid(), Scene.obstacle_polygons(z_band)
    load_into_bullet(client_id, scene)       # static bodies (scene/bullet.py)
    generate_building(seed, **params)        # -> (Scene, metadata)  (scene/generator.py)
    write_building(scene, metadata, out_dir)
    resolve_scene(name_or_path), preset_names()   # committed presets under assets/scenes
    from_mesh.scene_from_mesh(path, unit, up)      # a scene from a building mesh
    slicing.band_region(vertices, faces, z0, z1)  # a mesh's obstacles in a height band
"""

from amoeba_bullet.scene.model import (
    DEFAULT_Z_BAND,
    Boundary,
    Box,
    MeshItem,
    Pose2D,
    Scene,
    Solid,
    Wall,
    load_scene_file,
)
from amoeba_bullet.scene.presets import PRESET_DIR, preset_names, resolve_scene

# the generator registers itself for scene files' ``generator:`` key (model never imports it)
from amoeba_bullet.scene import generator as _generator  # noqa: E402, F401  isort: skip


def __getattr__(name):  # lazy: pybullet is only imported when used
    if name in ("load_into_bullet", "SceneHandle"):
        from amoeba_bullet.scene import bullet

        return getattr(bullet, name)
    if name in ("generate_building", "write_building", "BuildingParams", "BuildingMetadata"):
        from amoeba_bullet.scene import generator

        return getattr(generator, name)
    raise AttributeError(name)


__all__ = [
    "DEFAULT_Z_BAND",
    "Boundary",
    "Box",
    "MeshItem",
    "Pose2D",
    "Scene",
    "Solid",
    "Wall",
    "load_scene_file",
    "PRESET_DIR",
    "preset_names",
    "resolve_scene",
    "load_into_bullet",
    "SceneHandle",
    "generate_building",
    "write_building",
    "BuildingParams",
    "BuildingMetadata",
]
