"""A scene from any building mesh: ``amoeba-bullet scene from-mesh MESH --out DIR``.

:func:`scene_from_mesh` places the mesh (in metres, z up, its walking surface at z = 0) so
that the part reaching the robot's body band starts at ``MARGIN_M`` from the floor corner,
sizes the floor to it, and picks a start and a goal: in the largest connected free space
where the robot can turn on the spot, the two points farthest apart along the free space
(so in different rooms of a building), or the ones given. The goal is checked reachable by
the planner package's oracle on the scene's occupancy grid.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from amoeba_bullet.errors import UserInputError
from amoeba_bullet.scene.model import DEFAULT_Z_BAND, MeshItem, Pose2D, Scene

#: Free floor left around the part of the mesh that reaches the body band, m.
MARGIN_M = 0.5
#: Cell size of the grid on which start and goal are chosen and checked, m.
GRID_RESOLUTION_M = 0.1
#: A mesh is its own floor (``is_floor``) when its walking surface at z = 0 covers at least
#: this share of the plan rectangle of its part in the body band.
IS_FLOOR_SHARE = 0.9
#: Triangles whose every vertex lies within this height of z = 0 form the walking surface, m.
WALKING_SURFACE_TOL_M = 0.01
#: Extra free radius around the robot's turning circle at start and goal, m.
TURN_MARGIN_M = 0.1


@dataclass
class MeshScene:
    """A scene made from a mesh: ``scene``, the occupancy ``grid`` (True = occupied) with
    cell size ``resolution_m``, the ``free_share`` of the floor in the body band, and
    ``reachable_by`` (the configurations that reach the goal alone, plus ``any``)."""

    scene: Scene
    grid: np.ndarray
    resolution_m: float
    free_share: float
    reachable_by: list[str]


def scene_from_mesh(mesh_path, unit="m", up: str = "z", name: str | None = None,
                    start=None, goal=None, is_floor: bool | None = None,
                    check_reachable: bool = True) -> MeshScene:
    """The scene of the mesh file ``mesh_path`` (see the module docstring). ``start`` and
    ``goal`` are (x, y) in the scene's floor frame, m, or None to choose them; ``is_floor``
    None decides by :data:`IS_FLOOR_SHARE`; ``check_reachable`` False skips the oracle
    (``reachable_by`` is then empty). UserInputError names the bad option."""
    path = Path(mesh_path).resolve()
    try:
        item = MeshItem.parse(dict(file=path.name, unit=unit, up=up, floor="auto"), "MESH",
                              path.parent)
    except UserInputError as exc:
        raise UserInputError(str(exc).replace("MESH.unit", "--unit").replace("MESH.up", "--up")
                             .replace("MESH.file", "MESH")) from None
    verts = item.world_vertices()
    faces = np.asarray(item.load_mesh().faces, dtype=np.int64)
    low = verts[faces][:, :, 2].min(axis=1) <= DEFAULT_Z_BAND[1]
    if not low.any():
        raise UserInputError(f"MESH: {str(path)!r}: no part of the mesh comes down into the "
                             f"robot's height band {DEFAULT_Z_BAND} m above its floor")
    lo = verts[faces[low]].reshape(-1, 3)[:, :2].min(axis=0)
    hi = verts[faces[low]].reshape(-1, 3)[:, :2].max(axis=0)
    item.position = (float(MARGIN_M - lo[0]), float(MARGIN_M - lo[1]), 0.0)
    size = (float(hi[0] - lo[0] + 2 * MARGIN_M), float(hi[1] - lo[1] + 2 * MARGIN_M))
    size = (math.ceil(size[0] * 100) / 100, math.ceil(size[1] * 100) / 100)
    if is_floor is None:
        plan = float(np.prod(hi - lo))
        is_floor = _walking_area(item.world_vertices(), faces) >= IS_FLOOR_SHARE * plan
    item.is_floor = bool(is_floor)
    scene = Scene(name=name or path.stem, size=size, meshes=[item],
                  description=f"from the mesh {path.name} (amoeba-bullet scene from-mesh)")
    grid, _, res = scene.occupancy_grid(GRID_RESOLUTION_M)
    if start is None or goal is None:
        start, goal = _far_apart(grid, res, start, goal)
    scene.start, scene.goal = Pose2D(tuple(start)), Pose2D(tuple(goal))
    try:
        scene.validate()
    except UserInputError as exc:
        text = str(exc).replace("start.xy", "--start").replace("goal.xy", "--goal")
        raise UserInputError(text) from None
    reach = oracle_reachable(scene, grid, res) if check_reachable else {"any": True}
    if not reach["any"]:
        raise UserInputError(f"--goal: {list(goal)} cannot be reached from --start "
                             f"{list(start)} in any configuration (oracle on a "
                             f"{res} m grid of the body band)")
    by = [k for k, v in reach.items() if v] if check_reachable else []
    return MeshScene(scene, grid, res, float(1.0 - grid.mean()), by)


def _walking_area(verts: np.ndarray, faces: np.ndarray) -> float:
    """Plan area (m^2) of the triangles lying at z = 0 (the walking surface)."""
    tri = verts[faces]
    flat = np.abs(tri[:, :, 2]).max(axis=1) <= WALKING_SURFACE_TOL_M
    e1, e2 = tri[flat, 1, :2] - tri[flat, 0, :2], tri[flat, 2, :2] - tri[flat, 0, :2]
    return float(0.5 * np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]).sum())


def _shapes():
    """The robot's configurations the runs use (those turning on the spot, and T)."""
    from amoeba_bullet.configurations import TURNS_IN_PLACE, default_catalogue

    cat = default_catalogue()
    return cat, tuple(n for n in cat.names if n in TURNS_IN_PLACE or n == "T")


def turning_radius_m() -> float:
    """Radius (m) of the circle the robot sweeps turning on the spot in its travelling
    shape T, plus :data:`TURN_MARGIN_M`."""
    cat, _ = _shapes()
    fp = cat["T"].footprint
    ox, oy = (abs(float(v)) for v in fp.offset_m)
    return math.hypot(fp.length_m / 2 + ox, fp.width_m / 2 + oy) + TURN_MARGIN_M


def passing_radius_m() -> float:
    """Half the width of the robot's narrowest shape plus :data:`TURN_MARGIN_M`, m: the
    clearance it needs to drive through a passage."""
    cat, shapes = _shapes()
    return min(cat[n].footprint.width_m for n in shapes) / 2 + TURN_MARGIN_M


def _far_apart(grid: np.ndarray, res: float, start, goal):
    """Start and goal (x, y) m: two cells where the robot turns on the spot, in the largest
    space it can drive through (in its narrowest shape), farthest apart along that space;
    a given one is kept and the other found."""
    from amoeba_bullet.scene.generator import dilate, flood_fill

    passable = ~dilate(grid, passing_radius_m() / res)
    turnable = ~dilate(grid, turning_radius_m() / res) & passable
    if not turnable.any():
        raise UserInputError("MESH: the mesh leaves no free space where the robot can turn "
                             f"(a circle of {turning_radius_m():.2f} m)")

    def cell(xy):
        return (int(xy[1] / res), int(xy[0] / res))

    def centre(ji):
        return (round((ji[1] + 0.5) * res, 3), round((ji[0] + 0.5) * res, 3))

    given = start if start is not None else goal
    if given is not None:
        seed = cell(given)
        if not (0 <= seed[0] < grid.shape[0] and 0 <= seed[1] < grid.shape[1]) \
                or not turnable[seed]:
            key = "--start" if start is not None else "--goal"
            raise UserInputError(f"{key}: {list(given)} is not in free space where the robot "
                                 f"can turn (a circle of {turning_radius_m():.2f} m)")
        far = _farthest(passable, turnable, seed)
        return (given, centre(far)) if start is not None else (centre(far), given)
    best, best_n = None, -1
    todo = turnable.copy()
    while todo.any():  # the passable component holding the most turning room
        seed = tuple(int(v) for v in np.argwhere(todo)[0])
        comp = flood_fill(passable, seed)
        todo &= ~comp
        if int((comp & turnable).sum()) > best_n:
            best, best_n = seed, int((comp & turnable).sum())
    a = _farthest(passable, turnable, best)
    return centre(a), centre(_farthest(passable, turnable, a))


def _farthest(free: np.ndarray, targets: np.ndarray, seed: tuple[int, int]) -> tuple[int, int]:
    """The cell of ``targets`` farthest from ``seed`` in 4-connected steps through ``free``
    (a breadth-first wavefront in numpy); ``seed`` itself when none is reached."""
    reached = np.zeros_like(free)
    reached[seed] = True
    front = reached.copy()
    far = seed
    while front.any():
        hits = front & targets
        if hits.any():
            far = tuple(int(v) for v in np.argwhere(hits)[0])
        grown = np.zeros_like(front)
        grown[1:] |= front[:-1]
        grown[:-1] |= front[1:]
        grown[:, 1:] |= front[:, :-1]
        grown[:, :-1] |= front[:, 1:]
        front = grown & free & ~reached
        reached |= front
    return far


@functools.lru_cache(maxsize=1)
def _oracle_catalogue():
    """The planner's footprints of :func:`_shapes` (built once: the reconfiguration sweeps
    take seconds)."""
    from amoeba_bullet.configurations import planner_catalogue

    return planner_catalogue(*_shapes())


def oracle_reachable(scene: Scene, grid: np.ndarray, res: float) -> dict[str, bool]:
    """The planner package's oracle on ``grid``: for each configuration the runs may use
    (those turning on the spot, as in the loop) alone, and ``any`` with reconfigurations,
    whether it reaches the scene's goal from its start."""
    from planner.oracle import Oracle

    oracle = Oracle(grid, (0.0, 0.0), res, _oracle_catalogue())
    return oracle.reachable(scene.start.xy, scene.goal.xy)
