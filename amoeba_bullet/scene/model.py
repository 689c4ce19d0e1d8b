"""The scene file model: a dataclass per YAML key, strict loading and saving.

A scene is a rectangular floor ``[0, size_x] x [0, size_y]`` (metres, floor corner at the
origin, z up, the floor top at z = 0) with static obstacles: optional outer boundary walls
(standing inside the floor edges), walls along polylines, boxes, meshes, and optionally a
generated collapsed building (``generator:``). Every obstacle reduces to convex solids
(:class:`Solid`), from which the 2-D obstacle polygons and occupancy grid of the robot's
height band are derived, so the planner's planar world and the PyBullet world see the same
scene.

YAML keys::

    name: my-scene
    size: [20.0, 12.0]
    boundary: {height: 1.5, thickness: 0.2}
    start: {xy: [5.4, 8.0], yaw_deg: 0}
    goal: {xy: [15.2, 9.4]}
    walls: [{points: [[10, 0], [10, 5.5]], thickness: 0.2, height: 1.5}]
    boxes: [{center: [5, 3, 0.3], size: [1, 0.4, 0.6], yaw_deg: 30}]
    meshes: [{file: rubble.obj, position: [8, 8, 0], yaw_deg: 0, scale: 1.0}]
    generator: {kind: collapsed_building, seed: 7}

Optional extra keys: ``description`` (text); per box ``roll_deg``, ``pitch_deg``, ``color``
(RGB in 0..1), ``tag`` (a label such as ``slab``); per wall ``base_z``, ``color``, ``tag``;
per mesh ``color``, ``tag``; ``generator`` takes any :func:`generate_building` parameter.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from amoeba_bullet.errors import UserInputError
from amoeba_bullet.scene import geometry as geo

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
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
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


@dataclass
class MeshItem:
    """A mesh file (any format trimesh loads; path relative to the scene file) placed at
    ``position`` (m) with heading ``yaw_deg`` and uniform or per-axis ``scale``.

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

    @classmethod
    def parse(cls, value: Any, where: str, base_dir: Path) -> MeshItem:
        d = _mapping(
            value, where, ("file", "position", "yaw_deg", "scale", "color", "tag"), ("file",)
        )
        file = _text(d["file"], f"{where}.file")
        path = (base_dir / file).resolve()
        if not path.is_file():
            raise UserInputError(f"{where}.file: mesh file {str(path)!r} does not exist")
        scale = d.get("scale", 1.0)
        scale = (
            _vector(scale, f"{where}.scale", 3, positive=True)
            if isinstance(scale, list)
            else (_number(scale, f"{where}.scale", positive=True))
        )
        item = cls(
            file,
            _vector(d.get("position", [0.0, 0.0, 0.0]), f"{where}.position", 3),
            _number(d.get("yaw_deg", 0.0), f"{where}.yaw_deg"),
            scale,
            _color(d.get("color"), f"{where}.color"),
            _text(d.get("tag", "mesh"), f"{where}.tag"),
            base_dir=base_dir,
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
        return out

    def load_mesh(self, where: str = "meshes"):
        """The placed mesh (a ``trimesh.Trimesh`` in world coordinates), loaded once."""
        if self.mesh is None:
            import trimesh

            path = (self.base_dir or Path.cwd()) / str(self.file)
            try:
                mesh = trimesh.load(str(path), force="mesh", process=True)
            except Exception as exc:  # trimesh raises many kinds
                raise UserInputError(
                    f"{where}.file: cannot read mesh {str(path)!r}: {exc}"
                ) from exc
            if not hasattr(mesh, "faces") or len(mesh.faces) == 0:
                raise UserInputError(f"{where}.file: mesh {str(path)!r} has no triangles")
            self.mesh = mesh
        return self.mesh

    def world_vertices(self) -> np.ndarray:
        """Vertices (N, 3) of the mesh scaled, rotated by yaw and moved to ``position``."""
        mesh = self.load_mesh()
        scale = np.asarray(self.scale if isinstance(self.scale, tuple) else [self.scale] * 3, float)
        rot = geo.rotation_matrix(0.0, 0.0, self.yaw_deg)
        return (np.asarray(mesh.vertices, float) * scale) @ rot.T + np.asarray(self.position, float)


@dataclass
class Solid:
    """One convex static piece of a scene, in world coordinates (metres).

    ``kind`` is ``"box"`` (then ``center``, ``size``, ``rotation`` are set) or ``"mesh"``
    (then ``faces`` index ``vertices``; the piece is one connected mesh component, treated
    as its convex hull for the height-band polygons). ``vertices``/``edges`` always describe
    the solid's outline for :func:`geometry.band_polygon`.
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
            scene.generator = dict(
                _mapping(d["generator"], "generator", _generator_keys(), ("seed",))
            )
            scene._expand_generator()
        if scene.start is None or scene.goal is None:
            raise UserInputError(
                f"{'start' if scene.start is None else 'goal'}: missing key "
                "(needed unless a generator provides it)"
            )
        scene.validate()
        return scene

    def _expand_generator(self) -> None:
        from amoeba_bullet.scene.generator import generate_building

        params = dict(self.generator or {})
        kind = params.pop("kind", "collapsed_building")
        if kind != "collapsed_building":
            raise _fail("generator.kind", "'collapsed_building'", kind)
        seed = params.pop("seed")
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise _fail("generator.seed", "an integer >= 0", seed)
        for key, value in params.items():
            _generator_value(key, value)
        params.setdefault("extent", list(self.size))
        try:
            generated, meta = generate_building(seed, **params)
        except UserInputError as exc:  # named by its parameter: "rooms: expected ..."
            key, _, rest = str(exc).partition(": ")
            named = key in _generator_keys() and rest
            raise UserInputError(f"generator.{exc}" if named else f"generator: {exc}") from exc
        except (TypeError, ValueError) as exc:
            raise UserInputError(f"generator: bad parameter: {exc}") from exc
        self.generated = generated
        if self.start is None:
            self.start = generated.start
        if self.goal is None:
            self.goal = generated.goal
        if self.boundary is None:
            self.boundary = generated.boundary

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
    def solids(self) -> list[Solid]:
        """Every static obstacle as convex :class:`Solid` pieces (the floor excluded)."""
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
            mesh = item.load_mesh()
            verts = item.world_vertices()
            faces = np.asarray(mesh.faces, dtype=np.int64)
            for comp in geo.mesh_components(faces, len(verts)):
                used, inverse = np.unique(faces[comp], return_inverse=True)
                local = inverse.reshape(-1, 3)
                out.append(
                    Solid(
                        "mesh",
                        verts[used],
                        geo.mesh_edges(local),
                        item.color or DEFAULT_COLORS["mesh"],
                        item.tag,
                        faces=local,
                    )
                )
        if self.generated is not None:
            gen = self.generated
            out.extend(s for s in gen.solids() if s.tag != "boundary" or self.boundary is None)
        return out

    def obstacle_polygons(self, z_band: tuple[float, float] = DEFAULT_Z_BAND) -> list[np.ndarray]:
        """2-D outlines of what blocks the robot's height band ``z_band`` (m above the floor).

        Returns a list of convex counter-clockwise (N, 2) arrays in the floor frame (metres):
        walls, boxes and the band slices of mesh components (their convex hulls).
        """
        z0, z1 = z_band
        polys = []
        for solid in self.solids():
            poly = geo.band_polygon(solid.vertices, solid.edges, z0, z1)
            if poly is not None:
                polys.append(poly)
        return polys

    def occupancy_grid(
        self, resolution_m: float = 0.05, z_band: tuple[float, float] = DEFAULT_Z_BAND
    ):
        """Occupancy of the robot's height band over the floor.

        Returns ``(grid, origin_xy, resolution_m)``: ``grid`` bool (ny, nx), True = occupied,
        row j / column i covering ``origin + ([i, i+1], [j, j+1]) * resolution_m``;
        ``origin_xy`` = (0, 0), the floor corner. A cell is occupied when an obstacle
        polygon covers its centre or an outline passes through it.
        """
        if resolution_m <= 0:
            raise UserInputError(f"resolution_m: expected a number > 0 (got {resolution_m!r})")
        nx = int(math.ceil(self.size[0] / resolution_m - 1e-9))
        ny = int(math.ceil(self.size[1] / resolution_m - 1e-9))
        grid = geo.rasterize_polygons(
            self.obstacle_polygons(z_band), (ny, nx), (0.0, 0.0), resolution_m
        )
        return grid, (0.0, 0.0), float(resolution_m)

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


def _generator_keys() -> tuple[str, ...]:
    from amoeba_bullet.scene.generator import BuildingParams

    return ("kind", "seed", *BuildingParams.__dataclass_fields__.keys())


def _generator_value(key: str, value: Any) -> None:
    """Check the type of generator parameter ``key`` against its default in
    :class:`~amoeba_bullet.scene.generator.BuildingParams` (the generator checks ranges)."""
    from amoeba_bullet.scene.generator import BuildingParams

    if key not in BuildingParams.__dataclass_fields__:
        return  # the generator reports unknown parameters
    default = BuildingParams.__dataclass_fields__[key].default
    where = f"generator.{key}"

    def integer(v: Any) -> bool:
        return isinstance(v, int) and not isinstance(v, bool)

    if isinstance(default, tuple):
        if all(integer(v) for v in default):
            if not (
                isinstance(value, (list, tuple))
                and len(value) == len(default)
                and all(integer(v) for v in value)
            ):
                raise _fail(where, f"a list of {len(default)} integers", value)
        else:
            _vector(value, where, len(default))
    elif isinstance(default, str):
        _text(value, where)
    elif integer(default):
        if not integer(value):
            raise _fail(where, "an integer", value)
    elif isinstance(default, float):
        _number(value, where)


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
