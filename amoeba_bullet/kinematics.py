"""Forward kinematics and footprints computed from the URDF's own geometry.

:class:`UrdfModel` reads a URDF (links, joints, collision shapes) with the standard library.
:func:`UrdfModel.link_poses` gives every link frame in the base frame for given joint
angles, and :func:`footprint_from_poses` turns link poses (from this forward kinematics or
measured in PyBullet) into the footprint rectangle the planner uses: the smallest rectangle
aligned with the body frame (x forward) that holds every collision shape seen from above.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from amoeba_bullet.errors import UserInputError


def rpy_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """Rotation matrix (3, 3) of URDF roll-pitch-yaw angles (fixed axes x, y, z)."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def transform(xyz, rpy=(0.0, 0.0, 0.0)) -> np.ndarray:
    """Homogeneous transform (4, 4) from a translation (m) and roll-pitch-yaw (rad)."""
    t = np.eye(4)
    t[:3, :3] = rpy_matrix(*rpy)
    t[:3, 3] = xyz
    return t


def axis_angle_matrix(axis: np.ndarray, angle: float) -> np.ndarray:
    """Homogeneous rotation (4, 4) of ``angle`` rad about the unit ``axis``."""
    x, y, z = (float(v) for v in axis)
    n = math.sqrt(x * x + y * y + z * z)
    x, y, z = x / n, y / n, z / n
    c, s = math.cos(angle), math.sin(angle)
    C = 1.0 - c
    return np.array([
        [c + x * x * C, x * y * C - z * s, x * z * C + y * s, 0.0],
        [y * x * C + z * s, c + y * y * C, y * z * C - x * s, 0.0],
        [z * x * C - y * s, z * y * C + x * s, c + z * z * C, 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ])


@dataclass(frozen=True)
class Shape:
    """A collision shape of a link: ``kind`` box/sphere/cylinder, ``size`` in metres
    (box: sx, sy, sz; sphere: r; cylinder: r, length), ``origin`` (4, 4) in the link frame."""

    kind: str
    size: tuple[float, ...]
    origin: np.ndarray

    def outline_points(self) -> np.ndarray:
        """Points (N, 3) in the link frame whose top view bounds the shape (computed once
        per shape and kept, read-only: footprints ask for them thousands of times)."""
        pts = self.__dict__.get("_outline")
        if pts is None:
            pts = self._outline_points()
            pts.flags.writeable = False
            object.__setattr__(self, "_outline", pts)
        return pts

    def _outline_points(self) -> np.ndarray:
        if self.kind == "box":
            sx, sy, sz = (0.5 * s for s in self.size)
            pts = np.array([[x, y, z] for x in (-sx, sx) for y in (-sy, sy) for z in (-sz, sz)])
        else:
            r = self.size[0]
            half = 0.5 * self.size[1] if self.kind == "cylinder" else 0.0
            a = np.linspace(0.0, 2 * math.pi, 36, endpoint=False)
            ring = np.stack([r * np.cos(a), r * np.sin(a), np.zeros_like(a)], axis=1)
            if self.kind == "sphere":
                # Great circles in all three planes bound a sphere from any view.
                pts = np.concatenate([ring, ring[:, [0, 2, 1]], ring[:, [2, 0, 1]]])
            else:
                pts = np.concatenate([ring + [0, 0, half], ring - [0, 0, half]])
        return pts @ self.origin[:3, :3].T + self.origin[:3, 3]


@dataclass(frozen=True)
class Joint:
    name: str
    kind: str
    parent: str
    child: str
    origin: np.ndarray
    axis: np.ndarray
    lower: float
    upper: float
    effort: float
    velocity: float


@dataclass
class UrdfModel:
    """Links, joints and collision shapes of a URDF, enough for planar forward kinematics."""

    name: str
    root: str
    joints: dict[str, Joint]
    shapes: dict[str, list[Shape]] = field(default_factory=dict)

    @classmethod
    def load(cls, path: str | Path) -> UrdfModel:
        path = Path(path)
        if not path.is_file():
            raise UserInputError(f"URDF file {str(path)!r} does not exist")
        try:
            tree = ET.parse(path)
        except ET.ParseError as exc:
            raise UserInputError(f"URDF file {str(path)!r} is not valid XML: {exc}") from exc
        robot = tree.getroot()
        shapes: dict[str, list[Shape]] = {}
        for link in robot.findall("link"):
            items = []
            for col in link.findall("collision"):
                origin = _origin(col.find("origin"))
                geom = col.find("geometry")
                for kind in ("box", "sphere", "cylinder"):
                    el = geom.find(kind)
                    if el is None:
                        continue
                    if kind == "box":
                        size = tuple(float(v) for v in el.get("size").split())
                    elif kind == "sphere":
                        size = (float(el.get("radius")),)
                    else:
                        size = (float(el.get("radius")), float(el.get("length")))
                    items.append(Shape(kind, size, origin))
            shapes[link.get("name")] = items
        joints = {}
        children = set()
        for j in robot.findall("joint"):
            limit = j.find("limit")
            axis = j.find("axis")
            joints[j.get("name")] = Joint(
                name=j.get("name"),
                kind=j.get("type"),
                parent=j.find("parent").get("link"),
                child=j.find("child").get("link"),
                origin=_origin(j.find("origin")),
                axis=np.array([float(v) for v in axis.get("xyz").split()])
                if axis is not None
                else np.array([1.0, 0.0, 0.0]),
                lower=float(limit.get("lower", "nan")) if limit is not None else math.nan,
                upper=float(limit.get("upper", "nan")) if limit is not None else math.nan,
                effort=float(limit.get("effort", "nan")) if limit is not None else math.nan,
                velocity=float(limit.get("velocity", "nan")) if limit is not None else math.nan,
            )
            children.add(joints[j.get("name")].child)
        roots = [n for n in shapes if n not in children]
        return cls(name=robot.get("name"), root=roots[0], joints=joints, shapes=shapes)

    def link_poses(self, angles: dict[str, float],
                   links: tuple[str, ...] | None = None) -> dict[str, np.ndarray]:
        """Link frames (4, 4) in the root link's frame; joints not named are at 0.

        Every link by default; with ``links``, only those and the links between them and
        the root (the joints to walk are worked out once per set of links and kept)."""
        poses = {self.root: np.eye(4)}
        for j in self._joint_order(links):
            t = poses[j.parent] @ j.origin
            if j.kind in ("revolute", "continuous"):
                t = t @ axis_angle_matrix(j.axis, angles.get(j.name, 0.0))
            poses[j.child] = t
        return poses

    def _joint_order(self, links: tuple[str, ...] | None) -> list[Joint]:
        """The joints to walk, parents before children, for the frames of ``links`` (all
        links when None)."""
        cache = self.__dict__.setdefault("_order_cache", {})
        key = None if links is None else tuple(links)
        if key in cache:
            return cache[key]
        order, known, pending = [], {self.root}, list(self.joints.values())
        while pending:
            rest = []
            for j in pending:
                if j.parent in known:
                    order.append(j)
                    known.add(j.child)
                else:
                    rest.append(j)
            if len(rest) == len(pending):
                raise ValueError("URDF joints do not form a tree")
            pending = rest
        if key is not None:
            by_child = {j.child: j for j in order}
            need: set[str] = set()
            for link in key:
                if link != self.root and link not in by_child:
                    raise ValueError(f"unknown link {link!r}")
                while link in by_child and link not in need:
                    need.add(link)
                    link = by_child[link].parent
            order = [j for j in order if j.child in need]
        cache[key] = order
        return order


def _origin(el) -> np.ndarray:
    if el is None:
        return np.eye(4)
    xyz = [float(v) for v in el.get("xyz", "0 0 0").split()]
    rpy = [float(v) for v in el.get("rpy", "0 0 0").split()]
    return transform(xyz, rpy)


@dataclass(frozen=True)
class FootprintRect:
    """A footprint rectangle in the body frame: size (m) and centre offset (m)."""

    length_m: float
    width_m: float
    offset_m: tuple[float, float]

    @property
    def bounding_radius_m(self) -> float:
        """Largest distance from the reference point to a corner of the rectangle, m."""
        from planner.footprint import rect_bounding_radius

        return rect_bounding_radius(self.length_m, self.width_m, self.offset_m)

    def as_dict(self) -> dict:
        return {
            "length_m": round(self.length_m, 4),
            "width_m": round(self.width_m, 4),
            "offset_m": [round(self.offset_m[0], 4), round(self.offset_m[1], 4)],
        }


def footprint_from_poses(
    poses: dict[str, np.ndarray], shapes: dict[str, list[Shape]], base: str
) -> FootprintRect:
    """Footprint of the collision shapes at link ``poses`` (4, 4 each, any common frame),
    as the bounding rectangle aligned with the x and y axes of link ``base``."""
    to_base = np.linalg.inv(poses[base])
    pts = []
    for link, items in shapes.items():
        if link not in poses:
            continue
        t = to_base @ poses[link]
        for s in items:
            p = s.outline_points()
            pts.append(p @ t[:3, :3].T + t[:3, 3])
    xy = np.concatenate(pts)[:, :2]
    lo, hi = xy.min(axis=0), xy.max(axis=0)
    c = 0.5 * (lo + hi)
    return FootprintRect(float(hi[0] - lo[0]), float(hi[1] - lo[1]), (float(c[0]), float(c[1])))
