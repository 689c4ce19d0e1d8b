"""Reading building meshes: any format trimesh reads, loaded once per process, in metres, z up.

:func:`read_mesh` loads a file (OBJ, STL, PLY, GLB/GLTF, DAE, OFF, ...) as one triangle mesh
and keeps it in a cache keyed by path, size and modification time, so a scene loaded
several times in a run (the CLI, the loop, figures) reads the file once. The loader's
complaints about textures or materials become one line on stderr. :func:`to_z_up_metres`
applies a scene file's ``unit`` and ``up``; :func:`walking_surface_z` finds the floor.
"""

from __future__ import annotations

import logging
import math
import sys
import warnings
from pathlib import Path

import numpy as np

from amoeba_bullet.errors import UserInputError

#: Length units a mesh may be in, as metres per unit.
UNITS = {"m": 1.0, "cm": 0.01, "mm": 0.001, "inch": 0.0254, "in": 0.0254, "ft": 0.3048}
UP_AXES = ("z", "y")
#: A triangle is part of a walking surface when its unit normal's z is above this (about 18
#: degrees of slope at most).
WALKABLE_NORMAL_Z = 0.95
#: Heights of walking surfaces are grouped in bins of this size, m.
FLOOR_BIN_M = 0.01
#: The walking surface is the lowest height bin holding at least this much upward-facing
#: area, m^2 (room for several robots; a few low stray triangles do not count as the floor).
FLOOR_MIN_AREA_M2 = 4.0

_CACHE: dict[tuple, object] = {}


def unit_factor(value, where: str) -> float:
    """Metres per mesh unit from a unit name (:data:`UNITS`) or a positive number."""
    if isinstance(value, str) and value in UNITS:
        return UNITS[value]
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        if math.isfinite(value) and value > 0:
            return float(value)
    raise UserInputError(f"{where}: expected one of {', '.join(UNITS)} or a number > 0 "
                         f"(metres per unit) (got {value!r})")


def read_mesh(path: Path, where: str):
    """The triangle mesh in file ``path`` (a ``trimesh.Trimesh``, shared: do not modify it).

    Raises UserInputError naming ``where`` (the scene key) and the file when it is missing,
    unreadable, not a mesh, or has no triangles. Loader warnings: one line on stderr.
    """
    path = Path(path)
    if not path.is_file():
        raise UserInputError(f"{where}: mesh file {str(path)!r} does not exist")
    stat = path.stat()
    key = (str(path.resolve()), stat.st_size, stat.st_mtime_ns)
    if key in _CACHE:
        return _CACHE[key]
    mesh = _load_quietly(path, where)
    _CACHE[key] = mesh
    return mesh


class _Collect(logging.Handler):
    def __init__(self) -> None:
        super().__init__(logging.DEBUG)
        self.messages: list[str] = []

    def emit(self, record: logging.LogRecord) -> None:
        if record.levelno >= logging.WARNING:
            self.messages.append(record.getMessage().splitlines()[0] if record.getMessage()
                                 else record.levelname)


def _load_quietly(path: Path, where: str):
    import trimesh

    logger = logging.getLogger("trimesh")
    handler = _Collect()
    saved = (logger.handlers[:], logger.propagate, logger.level)
    logger.handlers, logger.propagate = [handler], False
    logger.setLevel(logging.WARNING)
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                mesh = trimesh.load(str(path), force="mesh", process=True)
            except Exception as exc:  # trimesh raises many kinds on a bad file
                text = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
                raise UserInputError(f"{where}: cannot read mesh {str(path)!r}: {text}") from None
    finally:
        logger.handlers, logger.propagate = saved[0], saved[1]
        logger.setLevel(saved[2])
    notes = handler.messages + [str(w.message).splitlines()[0] for w in caught]
    if notes:
        more = f" (and {len(notes) - 1} more)" if len(notes) > 1 else ""
        print(f"amoeba-bullet: note: {where}: {path.name}: {notes[0]}{more}", file=sys.stderr)
    faces = getattr(mesh, "faces", None)
    if faces is None or len(faces) == 0:
        raise UserInputError(f"{where}: mesh {str(path)!r} has no triangles "
                             "(expected a file trimesh reads as a triangle mesh)")
    return mesh


def to_z_up_metres(vertices: np.ndarray, unit: float, up: str) -> np.ndarray:
    """Vertices (N, 3) in the mesh's unit and up axis turned into metres, z up. ``up="y"``
    rotates +90 degrees about x, so the mesh's +y becomes +z and its +z becomes -y."""
    v = np.asarray(vertices, dtype=float) * float(unit)
    if up == "y":
        v = np.column_stack([v[:, 0], -v[:, 2], v[:, 1]])
    return v


def walking_surface_z(vertices: np.ndarray, faces: np.ndarray) -> float:
    """The height (m) of the lowest upward-facing surface of a mesh (vertices in metres)
    with at least :data:`FLOOR_MIN_AREA_M2` of area, the floor a robot stands on; the
    lowest vertex when the mesh has no such surface (walls only)."""
    tri = vertices[faces]
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    length = np.linalg.norm(n, axis=1)
    ok = length > 0
    nz = np.zeros(len(tri))
    nz[ok] = n[ok, 2] / length[ok]
    up = nz > WALKABLE_NORMAL_Z
    if not up.any():
        return float(vertices[:, 2].min())
    z = tri[up, :, 2].mean(axis=1)
    area = 0.5 * length[up]
    bins = np.floor((z - z.min()) / FLOOR_BIN_M).astype(np.int64)
    total = np.bincount(bins, weights=area)
    big = np.nonzero(total >= FLOOR_MIN_AREA_M2)[0]
    if len(big) == 0:
        return float(vertices[:, 2].min())
    first = int(big[0])
    in_bin = bins == first
    return float(np.average(z[in_bin], weights=area[in_bin]))
