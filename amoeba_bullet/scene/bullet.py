"""Loading a :class:`~amoeba_bullet.scene.model.Scene` into a PyBullet client as static bodies.

Boxes and walls become box primitives (the fastest, most robust collision shape). Mesh
components with ``obstacles: hull`` (generated rubble) become either convex hulls
(``collision="convex"``, one body per connected component) or concave triangle meshes
(``collision="concave"``, the default); building meshes (``obstacles: slices``) are always
static concave triangle meshes, never a hull (a V-HACD decomposition was measured and
closes a real building's free space: ``benchmarks/bench_mesh_scene.py --collision``).
Concave meshes are one body per mesh item and colour, chunked below PyBullet's per-shape
limits of 131072 vertices and 524288 indices.
Visual shapes carry each solid's colour; mesh bodies get the item's ``friction``.

The triangles of a building mesh (``obstacles: slices``) lying wholly below the body band
(:data:`FLOOR_PART_MAX_Z_M`) are ground the robot stands on: they become floor bodies
(``SceneHandle.floor_ids``), the rest obstacle bodies (``SceneHandle.body_ids``), so
contacts with a mesh's own floor are not counted as contacts with the scene. A mesh with
``is_floor: true`` also replaces the floor box.

Measured by ``benchmarks/bench_scanner.py`` (a 6-wheel chassis driving 1200 steps at 240 Hz
over 120 concrete chunks and 20 blocks): concave 0.055-0.079 ms/step with 21 bodies, convex
0.084-0.128 ms/step with 140 bodies, the same distance covered; so concave is the default.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pybullet as p

import amoeba_bullet.scene.geometry as geo
from amoeba_bullet.errors import UserInputError
from amoeba_bullet.scene.model import DEFAULT_Z_BAND, Scene, Solid

#: PyBullet's in-memory mesh limits per shape on Linux (see pybullet-facts.md).
MAX_MESH_VERTICES = 131072
MAX_MESH_INDICES = 524288
#: Faces per concave chunk: 3 indices and at most 3 new vertices each, well under both limits.
FACES_PER_CHUNK = 40000

FLOOR_COLOR = (0.82, 0.80, 0.76)
#: Triangles of a building mesh lying wholly below this height (m, the lower end of the
#: robot's body band) are its floor.
FLOOR_PART_MAX_Z_M = DEFAULT_Z_BAND[0]
COLLISION_MODES = ("convex", "concave")


@dataclass
class SceneHandle:
    """The PyBullet bodies of a loaded scene.

    ``floor_id`` is the floor box (or, when a mesh is the floor, the first of its floor
    bodies), ``floor_ids`` every floor body (contacts with them are the robot standing, not
    touching the scene), ``body_ids`` every static obstacle body, ``tags`` the scene tag of
    each obstacle body (same order), ``collision`` the mesh collision mode, ``floor_box``
    whether ``floor_id`` is the floor box (False: a mesh is the floor, and its friction is
    the mesh's own).
    """

    client_id: int
    floor_id: int
    body_ids: list[int] = field(default_factory=list)
    tags: list[str] = field(default_factory=list)
    collision: str = "concave"
    floor_ids: list[int] = field(default_factory=list)
    floor_box: bool = True

    @property
    def all_ids(self) -> list[int]:
        """Floor and obstacle body ids."""
        return [*dict.fromkeys([*self.floor_ids, self.floor_id]), *self.body_ids]

    def remove(self) -> None:
        """Remove every body of the scene from the client."""
        for body in self.all_ids:
            p.removeBody(body, physicsClientId=self.client_id)
        self.body_ids.clear()
        self.tags.clear()
        self.floor_ids.clear()


def _rgba(color) -> list[float]:
    return [float(color[0]), float(color[1]), float(color[2]), 1.0]


def _add_box(client_id: int, solid: Solid) -> int:
    half = [0.5 * s for s in solid.size]
    col = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=client_id)
    vis = p.createVisualShape(
        p.GEOM_BOX, halfExtents=half, rgbaColor=_rgba(solid.color), physicsClientId=client_id
    )
    return p.createMultiBody(
        0.0,
        col,
        vis,
        basePosition=list(solid.center),
        baseOrientation=geo.quaternion_from_matrix(solid.rotation),
        physicsClientId=client_id,
    )


def _add_mesh(client_id: int, vertices: np.ndarray, faces: np.ndarray, color, concave: bool,
              friction: float | None = None) -> int:
    centre = vertices.mean(axis=0)
    local = (vertices - centre).tolist()
    indices = faces.reshape(-1).astype(int).tolist()
    if concave:
        col = p.createCollisionShape(
            p.GEOM_MESH, vertices=local, indices=indices, physicsClientId=client_id
        )
    else:  # vertices only: PyBullet builds their convex hull
        col = p.createCollisionShape(p.GEOM_MESH, vertices=local, physicsClientId=client_id)
    vis = p.createVisualShape(
        p.GEOM_MESH,
        vertices=local,
        indices=indices,
        rgbaColor=_rgba(color),
        physicsClientId=client_id,
    )
    if col < 0 or vis < 0:
        raise RuntimeError(f"PyBullet refused a mesh shape of {len(local)} vertices")
    body = p.createMultiBody(0.0, col, vis, basePosition=centre.tolist(),
                             physicsClientId=client_id)
    if friction is not None:
        p.changeDynamics(body, -1, lateralFriction=float(friction), physicsClientId=client_id)
    return body


def _concave_chunks(vertices: np.ndarray, faces: np.ndarray):
    """Split one triangle mesh into pieces under PyBullet's per-shape limits."""
    for start in range(0, len(faces), FACES_PER_CHUNK):
        chunk = faces[start : start + FACES_PER_CHUNK]
        used, inverse = np.unique(chunk, return_inverse=True)
        assert len(used) <= MAX_MESH_VERTICES and chunk.size <= MAX_MESH_INDICES
        yield vertices[used], inverse.reshape(-1, 3)


def load_into_bullet(client_id: int, scene: Scene, collision: str = "concave") -> SceneHandle:
    """Create the scene's floor and static obstacles in PyBullet client ``client_id``.

    The floor is a 0.1 m thick box whose top is z = 0, 1 m larger than ``scene.size`` on each
    side, unless a mesh is the floor (``is_floor``). ``collision`` picks the collision shapes
    of ``hull`` meshes: ``"convex"`` (a hull per connected component) or ``"concave"``
    (triangle meshes, chunked). Returns a :class:`SceneHandle`.
    """
    if collision not in COLLISION_MODES:
        raise UserInputError(
            f"collision: expected one of {', '.join(COLLISION_MODES)} (got {collision!r})"
        )
    solids = scene.solids()
    handle = SceneHandle(client_id, -1, collision=collision,
                         floor_box=not any(s.is_floor for s in solids))
    if handle.floor_box:
        handle.floor_id = _add_floor_box(client_id, scene.size)
        handle.floor_ids.append(handle.floor_id)
    concave_groups: dict[tuple, list[Solid]] = {}
    for solid in solids:
        if solid.kind == "box":
            handle.body_ids.append(_add_box(client_id, solid))
            handle.tags.append(solid.tag)
        elif collision == "convex" and not solid.sliced:
            handle.body_ids.append(
                _add_mesh(client_id, solid.vertices, solid.faces, solid.color, False,
                          solid.friction)
            )
            handle.tags.append(solid.tag)
        else:
            concave_groups.setdefault((solid.tag, solid.color, solid.friction, solid.sliced),
                                      []).append(solid)
    for (tag, color, friction, sliced), group in concave_groups.items():
        offsets = np.cumsum([0] + [len(s.vertices) for s in group[:-1]])
        verts = np.concatenate([s.vertices for s in group])
        faces = np.concatenate([s.faces + o for s, o in zip(group, offsets, strict=True)])
        floor_part = np.zeros(len(faces), dtype=bool)
        if sliced:  # building meshes (rubble pieces resting on the floor stay obstacles)
            floor_part = verts[faces][:, :, 2].max(axis=1) < FLOOR_PART_MAX_Z_M
        for part, ids in ((floor_part, handle.floor_ids), (~floor_part, handle.body_ids)):
            for v, f in _concave_chunks(verts, faces[part]):
                ids.append(_add_mesh(client_id, v, f, color, True, friction))
                if ids is handle.body_ids:
                    handle.tags.append(tag)
    if handle.floor_id < 0:
        if not handle.floor_ids:
            raise UserInputError("meshes: is_floor is set but the mesh has no triangles below "
                                 f"{FLOOR_PART_MAX_Z_M} m to stand on")
        handle.floor_id = handle.floor_ids[0]
    return handle


def _add_floor_box(client_id: int, size) -> int:
    """The floor: a 0.1 m thick box whose top is z = 0, 1 m larger than ``size`` each side."""
    sx, sy = size
    half = [sx / 2 + 1.0, sy / 2 + 1.0, 0.05]
    col = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=client_id)
    vis = p.createVisualShape(
        p.GEOM_BOX, halfExtents=half, rgbaColor=_rgba(FLOOR_COLOR), physicsClientId=client_id
    )
    return p.createMultiBody(
        0.0, col, vis, basePosition=[sx / 2, sy / 2, -0.05], physicsClientId=client_id
    )
