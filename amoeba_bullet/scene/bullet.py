"""Loading a :class:`~amoeba_bullet.scene.model.Scene` into a PyBullet client as static bodies.

Boxes and walls become box primitives (the fastest, most robust collision shape). Mesh
components become either convex hulls (``collision="convex"``, one body per connected
component) or concave triangle meshes (``collision="concave"``, the default: one body per
mesh item and colour, chunked below PyBullet's per-shape limits of 131072 vertices and
524288 indices). Visual shapes carry each solid's colour.

Measured by ``benchmarks/bench_scanner.py`` (a 6-wheel chassis driving 1200 steps at 240 Hz
over 120 concrete chunks and 20 blocks): concave 0.055-0.079 ms/step with 21 bodies, convex
0.084-0.128 ms/step with 140 bodies, the same distance covered; so concave is the default.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pybullet as p

from amoeba_bullet.errors import UserInputError
from amoeba_bullet.scene import geometry as geo
from amoeba_bullet.scene.model import Scene, Solid

#: PyBullet's in-memory mesh limits per shape on Linux (see pybullet-facts.md).
MAX_MESH_VERTICES = 131072
MAX_MESH_INDICES = 524288
#: Faces per concave chunk: 3 indices and at most 3 new vertices each, well under both limits.
FACES_PER_CHUNK = 40000

FLOOR_COLOR = (0.82, 0.80, 0.76)
COLLISION_MODES = ("convex", "concave")


@dataclass
class SceneHandle:
    """The PyBullet bodies of a loaded scene.

    ``floor_id`` is the floor body, ``body_ids`` every static obstacle body, ``tags`` the
    scene tag of each obstacle body (same order), ``collision`` the mesh collision mode.
    """

    client_id: int
    floor_id: int
    body_ids: list[int] = field(default_factory=list)
    tags: list[str] = field(default_factory=list)
    collision: str = "concave"

    @property
    def all_ids(self) -> list[int]:
        """Floor and obstacle body ids."""
        return [self.floor_id, *self.body_ids]

    def remove(self) -> None:
        """Remove every body of the scene from the client."""
        for body in self.all_ids:
            p.removeBody(body, physicsClientId=self.client_id)
        self.body_ids.clear()
        self.tags.clear()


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


def _add_mesh(client_id: int, vertices: np.ndarray, faces: np.ndarray, color, concave: bool) -> int:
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
    return p.createMultiBody(0.0, col, vis, basePosition=centre.tolist(), physicsClientId=client_id)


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
    side. ``collision`` picks the mesh collision shapes: ``"convex"`` (a hull per connected
    component) or ``"concave"`` (triangle meshes, chunked). Returns a :class:`SceneHandle`.
    """
    if collision not in COLLISION_MODES:
        raise UserInputError(
            f"collision: expected one of {', '.join(COLLISION_MODES)} (got {collision!r})"
        )
    sx, sy = scene.size
    half = [sx / 2 + 1.0, sy / 2 + 1.0, 0.05]
    col = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=client_id)
    vis = p.createVisualShape(
        p.GEOM_BOX, halfExtents=half, rgbaColor=_rgba(FLOOR_COLOR), physicsClientId=client_id
    )
    floor = p.createMultiBody(
        0.0, col, vis, basePosition=[sx / 2, sy / 2, -0.05], physicsClientId=client_id
    )
    handle = SceneHandle(client_id, floor, collision=collision)
    concave_groups: dict[tuple, list[Solid]] = {}
    for solid in scene.solids():
        if solid.kind == "box":
            handle.body_ids.append(_add_box(client_id, solid))
            handle.tags.append(solid.tag)
        elif collision == "convex":
            handle.body_ids.append(
                _add_mesh(client_id, solid.vertices, solid.faces, solid.color, False)
            )
            handle.tags.append(solid.tag)
        else:
            concave_groups.setdefault((solid.tag, solid.color), []).append(solid)
    for (tag, color), solids in concave_groups.items():
        offsets = np.cumsum([0] + [len(s.vertices) for s in solids[:-1]])
        verts = np.concatenate([s.vertices for s in solids])
        faces = np.concatenate([s.faces + o for s, o in zip(solids, offsets, strict=True)])
        for v, f in _concave_chunks(verts, faces):
            handle.body_ids.append(_add_mesh(client_id, v, f, color, True))
            handle.tags.append(tag)
    return handle
