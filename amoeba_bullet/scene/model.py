"""The scene file model: a dataclass per YAML key, strict loading and saving.

A scene is a rectangular floor ``[0, size_x] x [0, size_y]`` (metres, floor corner at the
origin, z up, the floor top at z = 0) with static obstacles: optional outer boundary walls
(standing inside the floor edges), walls along polylines, boxes, meshes, and optionally a
generated collapsed building (``generator:``). Every obstacle reduces to solids
(:class:`Solid`: boxes, convex mesh pieces, whole building meshes), from which the 2-D obstacle
polygons and occupancy grid of the robot's height band are derived (a building mesh by
cross-sections of its surface, scene/slicing.py), so the planner's planar world and the
PyBullet world see the same scene.

YAML keys::

    name: my-scene
    size: [20.0, 12.0]
    boundary: {height: 1.5, thickness: 0.2}
    start: {xy: [5.4, 8.0], yaw_deg: 0}
    goal: {xy: [15.2, 9.4]}
    walls: [{points: [[10, 0], [10, 5.5]], thickness: 0.2, height: 1.5}]
    boxes: [{center: [5, 3, 0.3], size: [1, 0.4, 0.6], yaw_deg: 30}]
    meshes: [{file: rubble.obj, position: [8, 8, 0], yaw_deg: 0, scale: 1.0},
             {file: ruin.dae, unit: inch, up: y, floor: auto, friction: 0.9, is_floor: true}]
    generator: {kind: collapsed_building, seed: 7}

Optional extra keys: ``description`` (text); per box ``roll_deg``, ``pitch_deg``, ``color``
(RGB in 0..1), ``tag`` (a label such as ``slab``); per wall ``base_z``, ``color``, ``tag``;
per mesh ``color``, ``tag``, ``unit``, ``up``, ``floor``, ``friction``, ``is_floor``,
``obstacles`` (see :class:`MeshItem`); ``generator`` takes any :func:`generate_building` parameter.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

import amoeba_bullet.scene.geometry as geo
from amoeba_bullet.errors import UserInputError
from planner.checks import is_number

#: The robot body's height band above the floor, metres: (lowest, highest) point that
#: blocks it. A slab whose underside is above the upper bound is not an obstacle.
DEFAULT_Z_BAND = (0.03, 0.45)

DEFAULT_COLORS = {
    "boundary": (0.55, 0.55, 0.58),
    "wall": (0.72, 0.68, 0.62),
    "box": (0.60, 0.45, 0.35),
    "mesh": (0.50, 0.50, 0.50),
}


#: The largest magnitude a number of a scene file may have (metres, degrees, scale): a
#: 1 km floor is far beyond any rescue scene and still a 100 MB occupancy grid at 0.1 m;
#: larger values (1e12, 1e300) ran out of memory in the planner's world with a traceback.
MAX_SCENE_NUMBER = 1e3


# --------------------------------------------------------------------------- validation helpers
def _fail(where: str, expected: str, value: Any = None) -> UserInputError:
    shown = "" if value is None else f" (got {value!r})"
    return UserInputError(f"{where}: expected {expected}{shown}")


def _mapping(value: Any, where: str, allowed: tuple[str, ...], required: tuple[str, ...] = ()):
    if not isinstance(value, dict):
        raise _fail(where, "a mapping", value)
    unknown = [k for k in value if k not in allowed]
    if unknown:
        raise UserInputError(
            f"{where}: unknown key {unknown[0]!r}; expected one of {', '.join(allowed)}"
        )
    for key in required:
        if key not in value:
            raise UserInputError(f"{where}: missing key {key!r}")
    return value


def _number(value: Any, where: str, positive: bool = False, nonneg: bool = False) -> float:
    if not is_number(value):
        raise _fail(where, "a finite number", value)
    if abs(value) > MAX_SCENE_NUMBER:
        raise _fail(where, f"a number between -{MAX_SCENE_NUMBER:g} and {MAX_SCENE_NUMBER:g}",
                    value)
    if positive and value <= 0:
        raise _fail(where, "a number > 0", value)
    if nonneg and value < 0:
        raise _fail(where, "a number >= 0", value)
    return float(value)


def _vector(value: Any, where: str, n: int, positive: bool = False) -> tuple[float, ...]:
    if not isinstance(value, (list, tuple)) or len(value) != n:
        raise _fail(where, f"a list of {n} numbers", value)
    return tuple(_number(v, f"{where}[{i}]", positive=positive) for i, v in enumerate(value))


def _color(value: Any, where: str) -> tuple[float, float, float] | None:
    if value is None:
        return None
    rgb = _vector(value, where, 3)
    if any(c < 0 or c > 1 for c in rgb):
        raise _fail(where, "RGB values between 0 and 1", value)
    return rgb


def _text(value: Any, where: str) -> str:
    if not isinstance(value, str):
        raise _fail(where, "a string", value)
    return value


def _clean(x: float) -> float:
    """A float rounded to 0.1 mm / 1e-4 units, so saved files are short and reproducible."""
    r = round(float(x), 4)
    return 0.0 if r == 0 else r


# --------------------------------------------------------------------------- dataclasses
@dataclass
class Pose2D:
    """A planar pose: position ``xy`` (m) in the floor frame and heading ``yaw_deg`` (deg)."""

    xy: tuple[float, float]
    yaw_deg: float = 0.0

    @classmethod
    def parse(cls, value: Any, where: str) -> Pose2D:
        d = _mapping(value, where, ("xy", "yaw_deg"), ("xy",))
        return cls(
            _vector(d["xy"], f"{where}.xy", 2), _number(d.get("yaw_deg", 0.0), f"{where}.yaw_deg")
        )

    def to_dict(self) -> dict:
        return {"xy": [_clean(self.xy[0]), _clean(self.xy[1])], "yaw_deg": _clean(self.yaw_deg)}


@dataclass
class Boundary:
    """Outer walls standing inside the floor edges: ``height`` and ``thickness`` in metres."""

    height: float = 1.5
    thickness: float = 0.2

    @classmethod
    def parse(cls, value: Any, where: str) -> Boundary:
        d = _mapping(value, where, ("height", "thickness"))
        return cls(
            _number(d.get("height", 1.5), f"{where}.height", positive=True),
            _number(d.get("thickness", 0.2), f"{where}.thickness", positive=True),
        )

    def to_dict(self) -> dict:
        return {"height": _clean(self.height), "thickness": _clean(self.thickness)}


@dataclass
class Wall:
    """A vertical wall along a polyline ``points`` (K >= 2, metres), standing on ``base_z``."""

    points: list[tuple[float, float]]
    thickness: float = 0.2
    height: float = 1.5
    base_z: float = 0.0
    color: tuple[float, float, float] | None = None
    tag: str = "wall"

    @classmethod
    def parse(cls, value: Any, where: str) -> Wall:
        d = _mapping(
            value, where, ("points", "thickness", "height", "base_z", "color", "tag"), ("points",)
        )
        pts = d["points"]
        if not isinstance(pts, list) or len(pts) < 2:
            raise _fail(f"{where}.points", "a list of at least 2 [x, y] points", pts)
        points = [_vector(p, f"{where}.points[{i}]", 2) for i, p in enumerate(pts)]
        return cls(
            points,
            _number(d.get("thickness", 0.2), f"{where}.thickness", positive=True),
            _number(d.get("height", 1.5), f"{where}.height", positive=True),
            _number(d.get("base_z", 0.0), f"{where}.base_z"),
            _color(d.get("color"), f"{where}.color"),
            _text(d.get("tag", "wall"), f"{where}.tag"),
        )

    def to_dict(self) -> dict:
        out: dict = {
            "points": [[_clean(x), _clean(y)] for x, y in self.points],
            "thickness": _clean(self.thickness),
            "height": _clean(self.height),
        }
        if self.base_z:
            out["base_z"] = _clean(self.base_z)
        if self.color is not None:
            out["color"] = [_clean(c) for c in self.color]
        if self.tag != "wall":
            out["tag"] = self.tag
        return out

    def boxes(self) -> list[Box]:
        """The wall as one box per polyline segment. Segments are extended by half a
        thickness at interior joints so that corners close; the free ends stay exact, so an
        opening between two walls keeps its stated width."""
        out = []
        n = len(self.points)
        for k, ((x0, y0), (x1, y1)) in enumerate(
            zip(self.points[:-1], self.points[1:], strict=True)
        ):
            length = math.hypot(x1 - x0, y1 - y0)
            if length == 0:
                continue
            ux, uy = (x1 - x0) / length, (y1 - y0) / length
            ext0 = self.thickness / 2 if k > 0 else 0.0
            ext1 = self.thickness / 2 if k + 2 < n else 0.0
            cx = (x0 + x1) / 2 + (ext1 - ext0) / 2 * ux
            cy = (y0 + y1) / 2 + (ext1 - ext0) / 2 * uy
            out.append(
                Box(
                    center=(cx, cy, self.base_z + self.height / 2),
                    size=(length + ext0 + ext1, self.thickness, self.height),
                    yaw_deg=math.degrees(math.atan2(y1 - y0, x1 - x0)),
                    color=self.color or DEFAULT_COLORS["wall"],
                    tag=self.tag,
                )
            )
        return out


@dataclass
class Box:
    """A box: ``center`` (x, y, z) and full ``size`` (sx, sy, sz) in metres, rotated by
    ``R = Rz(yaw) Ry(pitch) Rx(roll)`` (degrees)."""

    center: tuple[float, float, float]
    size: tuple[float, float, float]
    yaw_deg: float = 0.0
    roll_deg: float = 0.0
    pitch_deg: float = 0.0
    color: tuple[float, float, float] | None = None
    tag: str = "box"

    @classmethod
    def parse(cls, value: Any, where: str) -> Box:
        d = _mapping(
            value,
            where,
            ("center", "size", "yaw_deg", "roll_deg", "pitch_deg", "color", "tag"),
            ("center", "size"),
        )
        return cls(
            _vector(d["center"], f"{where}.center", 3),
            _vector(d["size"], f"{where}.size", 3, positive=True),
            _number(d.get("yaw_deg", 0.0), f"{where}.yaw_deg"),
            _number(d.get("roll_deg", 0.0), f"{where}.roll_deg"),
            _number(d.get("pitch_deg", 0.0), f"{where}.pitch_deg"),
            _color(d.get("color"), f"{where}.color"),
            _text(d.get("tag", "box"), f"{where}.tag"),
        )

    def to_dict(self) -> dict:
        out: dict = {
            "center": [_clean(c) for c in self.center],
            "size": [_clean(s) for s in self.size],
        }
        for key in ("yaw_deg", "roll_deg", "pitch_deg"):
            if getattr(self, key) or key == "yaw_deg":
                out[key] = _clean(getattr(self, key))
        if self.color is not None:
            out["color"] = [_clean(c) for c in self.color]
        if self.tag != "box":
            out["tag"] = self.tag
        return out

    @property
    def rotation(self) -> np.ndarray:
        return geo.rotation_matrix(self.roll_deg, self.pitch_deg, self.yaw_deg)


#: What a mesh item's obstacle map is made of: ``slices`` (cuts of the real surface in the
#: band, for buildings: see scene/slicing.py) or ``hull`` (the convex hull of each connected
#: piece, exact and fast for convex pieces such as generated rubble).
OBSTACLE_MODES = ("slices", "hull")
#: Friction of a mesh's surface when the scene file gives none: the floor's (World params).
DEFAULT_MESH_FRICTION = 1.0
MESH_KEYS = ("file", "position", "yaw_deg", "scale", "color", "tag", "unit", "up", "floor",
             "friction", "is_floor", "obstacles")


@dataclass
class MeshItem:
    """A mesh file (any format trimesh loads; path relative to the scene file) placed at
    ``position`` (m) with heading ``yaw_deg`` and uniform or per-axis ``scale``.

    ``unit`` is the file's length unit in metres (``m``, ``cm``, ``mm``, ``inch`` or a
    factor), ``up`` its up axis (``z`` or ``y``); ``floor: auto`` moves the mesh so its
    walking surface (:func:`~amoeba_bullet.scene.mesh_io.walking_surface_z`) is at z = 0
    before ``position`` is added. ``friction`` is the surface's lateral friction,
    ``is_floor`` says that the mesh carries its own floor (the scene then has no floor box,
    and the mesh's floor triangles are floor bodies, not obstacles). ``obstacles`` picks how
    the planner's map is made (:data:`OBSTACLE_MODES`).

    ``mesh`` may hold an in-memory ``trimesh.Trimesh`` instead of a file (generated rubble).
    """

    file: str | None
    position: tuple[float, float, float] = (0.0, 0.0, 0.0)
    yaw_deg: float = 0.0
    scale: float | tuple[float, float, float] = 1.0
    color: tuple[float, float, float] | None = None
    tag: str = "mesh"
    base_dir: Path | None = field(default=None, repr=False, compare=False)
    mesh: Any = field(default=None, repr=False, compare=False)
    unit: str | float = "m"
    up: str = "z"
    floor: str | None = None
    friction: float | None = None
    is_floor: bool = False
    obstacles: str = "slices"
    _world: Any = field(default=None, repr=False, compare=False)

    @classmethod
    def parse(cls, value: Any, where: str, base_dir: Path) -> MeshItem:
        from amoeba_bullet.scene.mesh_io import UP_AXES, unit_factor

        d = _mapping(value, where, MESH_KEYS, ("file",))
        file = _text(d["file"], f"{where}.file")
        scale = d.get("scale", 1.0)
        scale = (
            _vector(scale, f"{where}.scale", 3, positive=True)
            if isinstance(scale, list)
            else (_number(scale, f"{where}.scale", positive=True))
        )
        unit = d.get("unit", "m")
        unit_factor(unit, f"{where}.unit")
        up = d.get("up", "z")
        if up not in UP_AXES:
            raise _fail(f"{where}.up", f"one of {', '.join(UP_AXES)}", up)
        floor = d.get("floor")
        if floor not in (None, "auto"):
            raise _fail(f"{where}.floor", "'auto' (or no floor key)", floor)
        is_floor = d.get("is_floor", False)
        if not isinstance(is_floor, bool):
            raise _fail(f"{where}.is_floor", "true or false", is_floor)
        obstacles = d.get("obstacles", "slices")
        if obstacles not in OBSTACLE_MODES:
            raise _fail(f"{where}.obstacles", f"one of {', '.join(OBSTACLE_MODES)}", obstacles)
        friction = d.get("friction")
        item = cls(
            file,
            _vector(d.get("position", [0.0, 0.0, 0.0]), f"{where}.position", 3),
            _number(d.get("yaw_deg", 0.0), f"{where}.yaw_deg"),
            scale,
            _color(d.get("color"), f"{where}.color"),
            _text(d.get("tag", "mesh"), f"{where}.tag"),
            base_dir=base_dir,
            unit=unit,
            up=up,
            floor=floor,
            friction=None if friction is None
            else _number(friction, f"{where}.friction", nonneg=True),
            is_floor=is_floor,
            obstacles=obstacles,
        )
        item.load_mesh(where)
        return item

    def to_dict(self, save_dir: Path) -> dict:
        if self.file is None:
            raise UserInputError(
                "meshes: an in-memory mesh cannot be saved; write it to a file first"
            )
        path = (self.base_dir or save_dir) / self.file
        rel = os.path.relpath(path.resolve(), save_dir.resolve())
        out: dict = {
            "file": Path(rel).as_posix(),
            "position": [_clean(c) for c in self.position],
            "yaw_deg": _clean(self.yaw_deg),
        }
        out["scale"] = (
            [_clean(s) for s in self.scale] if isinstance(self.scale, tuple) else _clean(self.scale)
        )
        if self.color is not None:
            out["color"] = [_clean(c) for c in self.color]
        if self.tag != "mesh":
            out["tag"] = self.tag
        for key, default in (("unit", "m"), ("up", "z"), ("floor", None), ("friction", None),
                             ("is_floor", False), ("obstacles", "slices")):
            if getattr(self, key) != default:
                out[key] = getattr(self, key)
        return out

    def load_mesh(self, where: str = "meshes"):
        """The mesh as read from its file (a shared ``trimesh.Trimesh``), read once per
        process (:func:`~amoeba_bullet.scene.mesh_io.read_mesh`)."""
        if self.mesh is None:
            from amoeba_bullet.scene.mesh_io import read_mesh

            self.mesh = read_mesh((self.base_dir or Path.cwd()) / str(self.file), f"{where}.file")
        return self.mesh

    def floor_offset_m(self) -> float:
        """Height (m) added so the walking surface is at z = 0 (``floor: auto``), else 0."""
        return -self._placed()[1]

    def _placed(self) -> tuple[np.ndarray, float]:
        """Vertices in metres, z up, scaled (before yaw and position), and the walking
        surface height found for ``floor: auto`` (0 without it)."""
        from amoeba_bullet.scene.mesh_io import to_z_up_metres, unit_factor, walking_surface_z

        mesh = self.load_mesh()
        scale = np.asarray(self.scale if isinstance(self.scale, tuple) else [self.scale] * 3, float)
        v = to_z_up_metres(mesh.vertices, unit_factor(self.unit, "unit"), self.up) * scale
        z_floor = walking_surface_z(v, np.asarray(mesh.faces)) if self.floor == "auto" else 0.0
        return v, z_floor

    def world_vertices(self) -> np.ndarray:
        """Vertices (N, 3) of the mesh in metres, z up, scaled, its walking surface moved to
        z = 0 for ``floor: auto``, rotated by yaw and moved to ``position``. Computed once."""
        key = (self.unit, self.up, self.floor, self.scale, self.yaw_deg, self.position,
               id(self.mesh))
        if self._world is None or self._world[0] != key:
            v, z_floor = self._placed()
            v = v - np.array([0.0, 0.0, z_floor])
            rot = geo.rotation_matrix(0.0, 0.0, self.yaw_deg)
            self._world = (key, v @ rot.T + np.asarray(self.position, float))
        return self._world[1]


@dataclass
class Solid:
    """One convex static piece of a scene, in world coordinates (metres).

    ``kind`` is ``"box"`` (then ``center``, ``size``, ``rotation`` are set) or ``"mesh"``
    (then ``faces`` index ``vertices``). A mesh item with ``obstacles: hull`` gives one
    solid per connected component, treated as its convex hull for the height-band polygons
    (``vertices``/``edges`` describe that outline for :func:`geometry.band_polygon`); one
    with ``obstacles: slices`` gives one solid with all its triangles (``sliced`` True: the
    band polygons come from cuts of its surface, not from a hull, and it is never convex).
    ``friction`` is the surface friction (None: PyBullet's default), ``is_floor`` marks a
    mesh that carries the scene's floor.
    """

    kind: str
    vertices: np.ndarray
    edges: np.ndarray
    color: tuple[float, float, float]
    tag: str
    center: tuple[float, float, float] | None = None
    size: tuple[float, float, float] | None = None
    rotation: np.ndarray | None = None
    faces: np.ndarray | None = None
    sliced: bool = False
    friction: float | None = None
    is_floor: bool = False

    @classmethod
    def from_box(cls, box: Box, default_color=DEFAULT_COLORS["box"]) -> Solid:
        rot = box.rotation
        return cls(
            "box",
            geo.box_vertices(box.center, box.size, rot),
            geo.BOX_EDGES,
            box.color or default_color,
            box.tag,
            box.center,
            box.size,
            rot,
        )


# --------------------------------------------------------------------------- the scene
#: What expands a scene file's ``generator:`` mapping, by ``kind``: a function
#: ``expand(scene, spec)`` that checks ``spec``, sets ``scene.generator`` and
#: ``scene.generated`` (and start, goal, boundary when the file has none). Registered by
#: :mod:`amoeba_bullet.scene.generator` (imported with the package), so this module never
#: imports the generator.
GENERATORS: dict[str, Any] = {}
DEFAULT_GENERATOR = "collapsed_building"

SCENE_KEYS = (
    "name",
    "description",
    "size",
    "boundary",
    "start",
    "goal",
    "walls",
    "boxes",
    "meshes",
    "generator",
)


@dataclass
class Scene:
    """A static rescue scene (see the module docstring for the YAML keys)."""

    name: str
    size: tuple[float, float]
    start: Pose2D | None = None
    goal: Pose2D | None = None
    boundary: Boundary | None = None
    walls: list[Wall] = field(default_factory=list)
    boxes: list[Box] = field(default_factory=list)
    meshes: list[MeshItem] = field(default_factory=list)
    generator: dict | None = None
    description: str = ""
    #: Geometry expanded from ``generator`` at load time (not saved; ``generator`` is).
    generated: Scene | None = field(default=None, repr=False, compare=False)
    source_path: Path | None = field(default=None, repr=False, compare=False)
    _cache: dict = field(default_factory=dict, repr=False, compare=False)

    # ------------------------------------------------------------------ loading and saving
    @classmethod
    def load(cls, path: str | os.PathLike) -> Scene:
        """Read and validate a YAML scene file; raises UserInputError naming the bad key."""
        return load_scene_file(path)

    @classmethod
    def from_dict(cls, data: Any, base_dir: Path, where: str = "scene") -> Scene:
        """Build and validate a scene from ``data``, the mapping of a parsed scene file
        (keys as in the module docstring).

        ``base_dir`` (a :class:`~pathlib.Path`) is the folder that relative mesh ``file``
        paths are resolved against, and a relative ``base_dir`` against the working folder;
        for a scene file it is the file's folder (:func:`load_scene_file` passes that).
        Absolute mesh paths are used as they are. ``where`` names ``data`` in the message
        about a non-mapping or an unknown top-level key. A generated building (``generator:``)
        is expanded here. Raises :class:`UserInputError` naming the bad key and value, e.g.
        ``generator.rooms``.
        """
        d = _mapping(data, where, SCENE_KEYS, ("name", "size"))
        size = _vector(d["size"], "size", 2, positive=True)
        scene = cls(
            name=_text(d["name"], "name"),
            size=size,
            description=_text(d.get("description", ""), "description"),
            boundary=Boundary.parse(d["boundary"], "boundary")
            if d.get("boundary") is not None
            else None,
            start=Pose2D.parse(d["start"], "start") if "start" in d else None,
            goal=Pose2D.parse(d["goal"], "goal") if "goal" in d else None,
        )
        for key, parse in (("walls", Wall.parse), ("boxes", Box.parse)):
            items = d.get(key) or []
            if not isinstance(items, list):
                raise _fail(key, "a list", items)
            getattr(scene, key).extend(parse(v, f"{key}[{i}]") for i, v in enumerate(items))
        items = d.get("meshes") or []
        if not isinstance(items, list):
            raise _fail("meshes", "a list", items)
        scene.meshes.extend(
            MeshItem.parse(v, f"meshes[{i}]", base_dir) for i, v in enumerate(items)
        )
        if d.get("generator") is not None:
            spec = d["generator"]
            kind = spec.get("kind", DEFAULT_GENERATOR) if isinstance(spec, dict) else None
            # an unknown kind goes to the default generator, whose checks name it
            GENERATORS.get(kind, GENERATORS[DEFAULT_GENERATOR])(scene, spec)
        if scene.start is None or scene.goal is None:
            raise UserInputError(
                f"{'start' if scene.start is None else 'goal'}: missing key "
                "(needed unless a generator provides it)"
            )
        scene.validate()
        return scene

    def to_dict(self, save_dir: Path) -> dict:
        out: dict = {"name": self.name}
        if self.description:
            out["description"] = self.description
        out["size"] = [_clean(s) for s in self.size]
        if self.boundary is not None:
            out["boundary"] = self.boundary.to_dict()
        if self.start is not None:
            out["start"] = self.start.to_dict()
        if self.goal is not None:
            out["goal"] = self.goal.to_dict()
        out["walls"] = [w.to_dict() for w in self.walls]
        out["boxes"] = [b.to_dict() for b in self.boxes]
        out["meshes"] = [m.to_dict(save_dir) for m in self.meshes]
        if self.generator is not None:
            out["generator"] = dict(self.generator)
        return out

    def save(self, path: str | os.PathLike) -> Path:
        """Write the scene as YAML (mesh paths made relative to the file). Deterministic."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        text = yaml.safe_dump(
            self.to_dict(path.parent), sort_keys=False, default_flow_style=None, width=100
        )
        path.write_text(text)
        return path

    # ------------------------------------------------------------------ geometry
    def _solids(self) -> list[Solid]:
        out: list[Solid] = []
        sx, sy = self.size
        if self.boundary is not None:
            t, h = self.boundary.thickness, self.boundary.height
            color = DEFAULT_COLORS["boundary"]
            for center, size in (
                ((sx / 2, t / 2, h / 2), (sx, t, h)),
                ((sx / 2, sy - t / 2, h / 2), (sx, t, h)),
                ((t / 2, sy / 2, h / 2), (t, sy - 2 * t, h)),
                ((sx - t / 2, sy / 2, h / 2), (t, sy - 2 * t, h)),
            ):
                out.append(Solid.from_box(Box(center, size, color=color, tag="boundary")))
        for wall in self.walls:
            out.extend(Solid.from_box(b) for b in wall.boxes())
        out.extend(Solid.from_box(b) for b in self.boxes)
        for item in self.meshes:
            out.extend(_mesh_solids(item))
        if self.generated is not None:
            gen = self.generated
            out.extend(s for s in gen.solids() if s.tag != "boundary" or self.boundary is None)
        return out

    def _cached(self, key: tuple, make):
        """``make()`` computed once per scene geometry and ``key`` (see :meth:`clear_cache`)."""
        fingerprint = (
            len(self.walls), len(self.boxes), len(self.meshes), id(self.generated),
            self.size, None if self.boundary is None else self.boundary.to_dict().values(),
        )
        fingerprint = repr(fingerprint)
        if self._cache.get("fingerprint") != fingerprint:
            self._cache.clear()
            self._cache["fingerprint"] = fingerprint
        if key not in self._cache:
            self._cache[key] = make()
        return self._cache[key]

    def clear_cache(self) -> None:
        """Forget the obstacle map computed so far. Adding or removing walls, boxes or
        meshes does so by itself; call this after changing an obstacle in place."""
        self._cache.clear()

    def obstacle_polygons(self, z_band: tuple[float, float] = DEFAULT_Z_BAND) -> list[np.ndarray]:
        """2-D outlines of what blocks the robot's height band ``z_band`` (m above the floor).

        Returns a list of convex counter-clockwise (N, 2) arrays in the floor frame (metres):
        walls, boxes, the band slices of ``hull`` mesh components (their convex hulls) and
        the convex pieces of the cross-sections of ``slices`` meshes
        (:mod:`~amoeba_bullet.scene.slicing`). Computed once per scene and band; the list
        is shared, do not modify it.
        """
        z0, z1 = (float(z_band[0]), float(z_band[1]))
        return self._cached(("polygons", z0, z1), lambda: self._obstacle_polygons(z0, z1))

    def _obstacle_polygons(self, z0: float, z1: float) -> list[np.ndarray]:
        import amoeba_bullet.scene.slicing as slicing

        polys = []
        for solid in self.solids():
            if solid.sliced:
                continue
            poly = geo.band_polygon(solid.vertices, solid.edges, z0, z1)
            if poly is not None:
                polys.append(poly)
        sliced = [s for s in self.solids() if s.sliced]
        if sliced:
            import shapely

            floor = shapely.box(0.0, 0.0, *self.size)
            for solid in sliced:
                region = slicing.band_region(solid.vertices, solid.faces, z0, z1)
                polys.extend(slicing.convex_pieces(region.intersection(floor)))
        return polys

    def solids(self) -> list[Solid]:
        """Every static obstacle as :class:`Solid` pieces (the floor box excluded).
        Computed once per scene; the list is shared, do not modify it."""
        return self._cached(("solids",), self._solids)

    def occupancy_grid(
        self, resolution_m: float = 0.05, z_band: tuple[float, float] = DEFAULT_Z_BAND
    ):
        """Occupancy of the robot's height band over the floor.

        Returns ``(grid, origin_xy, resolution_m)``: ``grid`` bool (ny, nx), True = occupied,
        row j / column i covering ``origin + ([i, i+1], [j, j+1]) * resolution_m``;
        ``origin_xy`` = (0, 0), the floor corner. A cell is occupied when an obstacle
        polygon covers its centre or an outline passes through it. Computed once per scene,
        resolution and band (a copy is returned).
        """
        if resolution_m <= 0:
            raise UserInputError(f"resolution_m: expected a number > 0 (got {resolution_m!r})")
        z0, z1 = (float(z_band[0]), float(z_band[1]))

        def make():
            nx = int(math.ceil(self.size[0] / resolution_m - 1e-9))
            ny = int(math.ceil(self.size[1] / resolution_m - 1e-9))
            return geo.rasterize_polygons(
                self.obstacle_polygons((z0, z1)), (ny, nx), (0.0, 0.0), resolution_m
            )

        grid = self._cached(("grid", float(resolution_m), z0, z1), make)
        return grid.copy(), (0.0, 0.0), float(resolution_m)

    def point_blocked(
        self, xy, z_band: tuple[float, float] = DEFAULT_Z_BAND, polygons=None
    ) -> bool:
        """True when the floor point ``xy`` (m) lies inside an obstacle polygon of ``z_band``."""
        polys = self.obstacle_polygons(z_band) if polygons is None else polygons
        p = np.asarray(xy, dtype=float).reshape(1, 2)
        return any(bool(geo.points_in_convex_polygon(p, poly)[0]) for poly in polys)

    def validate(self) -> None:
        """Reject start/goal outside the floor or inside an obstacle (UserInputError)."""
        polys = self.obstacle_polygons()
        for key in ("start", "goal"):
            pose = getattr(self, key)
            if pose is None:
                continue
            x, y = pose.xy
            if not (0 < x < self.size[0] and 0 < y < self.size[1]):
                raise UserInputError(
                    f"{key}.xy: {list(pose.xy)} lies outside the floor "
                    f"[0, {self.size[0]}] x [0, {self.size[1]}]"
                )
            if self.point_blocked(pose.xy, polygons=polys):
                raise UserInputError(f"{key}.xy: {list(pose.xy)} lies inside an obstacle")


def _mesh_solids(item: MeshItem) -> list[Solid]:
    """The solids of one mesh item: one per connected component (``obstacles: hull``) or
    one with every triangle (``slices``)."""
    mesh = item.load_mesh()
    verts = item.world_vertices()
    faces = np.asarray(mesh.faces, dtype=np.int64)
    color = item.color or DEFAULT_COLORS["mesh"]
    friction = item.friction if item.friction is not None else DEFAULT_MESH_FRICTION
    if item.obstacles == "slices":
        return [Solid("mesh", verts, np.zeros((0, 2), dtype=np.int64), color, item.tag,
                      faces=faces, sliced=True, friction=friction, is_floor=item.is_floor)]
    out = []
    for comp in geo.mesh_components(faces, len(verts)):
        used, inverse = np.unique(faces[comp], return_inverse=True)
        local = inverse.reshape(-1, 3)
        out.append(Solid("mesh", verts[used], geo.mesh_edges(local), color, item.tag,
                         faces=local, friction=friction, is_floor=item.is_floor))
    return out


def load_scene_file(path: str | os.PathLike) -> Scene:
    """Read and validate a YAML scene file (see :class:`Scene`); UserInputError on mistakes."""
    path = Path(path)
    if not path.is_file():
        raise UserInputError(f"scene file {str(path)!r} does not exist")
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        line = getattr(getattr(exc, "problem_mark", None), "line", None)
        where = f" at line {line + 1}" if line is not None else ""
        raise UserInputError(f"scene file {str(path)!r} is not valid YAML{where}") from exc
    try:
        scene = Scene.from_dict(data, path.parent.resolve())
    except UserInputError as exc:
        raise UserInputError(f"{path.name}: {exc}") from exc
    scene.source_path = path
    return scene
