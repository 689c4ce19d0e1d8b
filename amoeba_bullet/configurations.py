"""The nine configurations of AMOEBA-I: joint targets, binary codes, footprints, transitions.

Joint angles are given for (front_arm_base, front_arm_tip, rear_arm_base, rear_arm_tip), in
degrees here and radians everywhere else. Footprints are not typed in: they are computed by
forward kinematics from the URDF's collision geometry (:mod:`amoeba_bullet.kinematics`).

Codes: the paper fixes "T" = 00 and "d" = 01; the other seven continue the binary count
(the code is the configuration's index written in binary, at least two digits).

Transitions between any two configurations follow a self-collision-free sequence of joint
waypoints: the arm that unfolds moves first, then the one that folds; if a straight move
of one arm would bring two parts into contact (checked on the top view of every collision
box), the robot passes through the in-line shape "d" first.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from amoeba_bullet.errors import UserInputError
from amoeba_bullet.kinematics import FootprintRect, UrdfModel, footprint_from_poses
from amoeba_bullet.robot_model import ARM_JOINTS, URDF_PATH

#: name, description, joint angles in degrees (front base, front tip, rear base, rear tip).
_TABLE: tuple[tuple[str, str, tuple[float, float, float, float]], ...] = (
    ("T", "travelling: three modules abreast, front to the left, rear to the right",
     (90.0, 90.0, 90.0, 90.0)),
    ("d", "narrow: three modules in line", (0.0, 0.0, 0.0, 0.0)),
    ("Tm", "travelling, mirrored: front to the right, rear to the left",
     (-90.0, -90.0, -90.0, -90.0)),
    ("pL", "front module folded to the left, rear in line", (90.0, 90.0, 0.0, 0.0)),
    ("pR", "front module folded to the right, rear in line", (-90.0, -90.0, 0.0, 0.0)),
    ("bL", "rear module folded to the left, front in line", (0.0, 0.0, -90.0, -90.0)),
    ("bR", "rear module folded to the right, front in line", (0.0, 0.0, 90.0, 90.0)),
    ("C", "arc: both end modules bent 25 degrees per joint to the left",
     (25.0, 25.0, -25.0, -25.0)),
    ("S", "zigzag: front bent to the left, rear to the right", (25.0, 25.0, 25.0, 25.0)),
)

TRAVELLING = "T"
NARROW = "d"
#: Shapes that turn on the spot in both directions in physics (measured by
#: tests/test_robot_physics.py::test_turn_in_place_both_ways). In pL, pR, bL and bR one
#: module is folded beside the centre and the other in line; their tracks turn them one
#: way only, so the simulation offers the planner these five.
TURNS_IN_PLACE = ("T", "d", "Tm", "C", "S")


@dataclass(frozen=True)
class Configuration:
    """One named shape of the robot."""

    name: str
    code: str  # binary code used in the Reconfiguration Memory table
    description: str
    joints: dict[str, float]  # joint name -> target angle, rad
    footprint: FootprintRect  # from forward kinematics of the URDF

    def joint_vector(self) -> np.ndarray:
        return np.array([self.joints[j] for j in ARM_JOINTS])

    def as_dict(self) -> dict:
        return {
            "name": self.name,
            "code": self.code,
            "description": self.description,
            "joints": {k: round(v, 6) for k, v in self.joints.items()},
            "footprint": self.footprint.as_dict(),
        }


class ConfigurationCatalogue:
    """The nine configurations, looked up by name, with their transition sequences."""

    def __init__(self, urdf_path: str | Path = URDF_PATH) -> None:
        self.urdf_path = Path(urdf_path)
        self.model = UrdfModel.load(urdf_path)
        self.limits = {j: (self.model.joints[j].lower, self.model.joints[j].upper)
                       for j in ARM_JOINTS}
        self._configs: dict[str, Configuration] = {}
        for i, (name, desc, deg) in enumerate(_TABLE):
            joints = {j: math.radians(a) for j, a in zip(ARM_JOINTS, deg, strict=True)}
            self.check_joint_targets(joints, context=f"configuration {name!r}")
            fp = self.footprint(joints)
            self._configs[name] = Configuration(name, format(i, "02b"), desc, joints, fp)

    # -- look-up ---------------------------------------------------------------------------
    @property
    def names(self) -> list[str]:
        return list(self._configs)

    def __iter__(self):
        return iter(self._configs.values())

    def __len__(self) -> int:
        return len(self._configs)

    def __getitem__(self, name: str) -> Configuration:
        try:
            return self._configs[name]
        except KeyError:
            raise UserInputError(
                f"unknown configuration {name!r}; valid names are {', '.join(self._configs)}"
            ) from None

    def by_code(self, code: str) -> Configuration:
        for c in self._configs.values():
            if c.code == code:
                return c
        codes = ", ".join(c.code for c in self._configs.values())
        raise UserInputError(f"unknown configuration code {code!r}; valid codes are {codes}")

    def match(self, q: np.ndarray, tolerance_rad: float = 0.02) -> str | None:
        """Name of the configuration whose joint targets are within ``tolerance_rad`` of arm
        angles ``q``, or None."""
        for cfg in self._configs.values():
            if np.max(np.abs(cfg.joint_vector() - np.asarray(q))) <= tolerance_rad:
                return cfg.name
        return None

    def check_joint_targets(self, joints: dict[str, float], context: str = "joint target") -> None:
        """Raise :class:`UserInputError` naming the joint if a target is unknown or outside
        its limits."""
        for name, value in joints.items():
            if name not in self.limits:
                raise UserInputError(
                    f"{context}: unknown joint {name!r}; valid joints are {', '.join(ARM_JOINTS)}"
                )
            lo, hi = self.limits[name]
            if not (lo <= value <= hi) or not math.isfinite(value):
                raise UserInputError(
                    f"{context}: joint {name!r} target {value:.4f} rad is outside its limits "
                    f"[{lo:.4f}, {hi:.4f}] rad"
                )

    # -- geometry --------------------------------------------------------------------------
    def footprint(self, joints: dict[str, float]) -> FootprintRect:
        poses = self.model.link_poses(joints)
        return footprint_from_poses(poses, self.model.shapes, self.model.root)

    def part_outlines(self, q: np.ndarray) -> dict[str, np.ndarray]:
        """Top-view corner polygons (4, 2) of every hull and arm box at arm angles ``q``."""
        poses = self.model.link_poses(dict(zip(ARM_JOINTS, q, strict=True)))
        out = {}
        for link, shapes in self.model.shapes.items():
            for s in shapes:
                if s.kind != "box":
                    continue
                sx, sy = 0.5 * s.size[0], 0.5 * s.size[1]
                corners = np.array([[-sx, -sy, 0], [sx, -sy, 0], [sx, sy, 0], [-sx, sy, 0]])
                t = poses[link] @ s.origin
                out[link] = (corners @ t[:3, :3].T + t[:3, 3])[:, :2]
        return out

    def self_collision(self, q: np.ndarray, margin: float = 0.01) -> list[tuple[str, str]]:
        """Pairs of non-adjacent parts whose top views overlap (with ``margin``, m) at ``q``."""
        parts = self.part_outlines(q)
        adjacent = {frozenset((j.parent, j.child)) for j in self.model.joints.values()}
        names = sorted(parts)
        hits = []
        for i, a in enumerate(names):
            for b in names[i + 1:]:
                if frozenset((a, b)) in adjacent:
                    continue
                if _polygons_overlap(parts[a], parts[b], margin):
                    hits.append((a, b))
        return hits

    def _segment_free(self, q0: np.ndarray, q1: np.ndarray, samples: int = 40) -> bool:
        return all(
            not self.self_collision(q0 + t * (q1 - q0)) for t in np.linspace(0, 1, samples)
        )

    def transition_envelope(self, start_name: str, goal_name: str,
                            samples_per_segment: int = 24) -> FootprintRect:
        """Body-frame rectangle that holds every part of the robot during the change from
        ``start_name`` to ``goal_name`` (the area a reconfiguration sweeps, m)."""
        q0 = self[start_name].joint_vector()
        path = [q0, *self.transition(q0, goal_name)]
        pts = []
        for a, b in zip(path, path[1:], strict=False):
            for t in np.linspace(0.0, 1.0, samples_per_segment):
                q = a + t * (b - a)
                fp = self.footprint(dict(zip(ARM_JOINTS, q, strict=True)))
                hx, hy = 0.5 * fp.length_m, 0.5 * fp.width_m
                cx, cy = fp.offset_m
                pts += [(cx - hx, cy - hy), (cx + hx, cy + hy)]
        if not pts:
            return self[start_name].footprint
        arr = np.array(pts)
        lo, hi = arr.min(axis=0), arr.max(axis=0)
        c = 0.5 * (lo + hi)
        return FootprintRect(float(hi[0] - lo[0]), float(hi[1] - lo[1]),
                             (float(c[0]), float(c[1])))

    def transition(self, start: np.ndarray, goal_name: str) -> list[np.ndarray]:
        """Joint waypoints (each (4,), rad) from arm angles ``start`` to configuration
        ``goal_name``, every straight segment between them free of self-collision."""
        goal = self[goal_name].joint_vector()
        return _transition(self, tuple(np.round(start, 3)), tuple(goal))


def _one_arm_at_a_time(start: np.ndarray, goal: np.ndarray) -> list[np.ndarray]:
    """Move the arm that unfolds (towards zero) first, then the other arm."""
    front, rear = slice(0, 2), slice(2, 4)
    arms = sorted(
        (front, rear),
        key=lambda s: np.abs(goal[s]).sum() - np.abs(start[s]).sum(),  # unfolding first
    )
    mid = start.copy()
    mid[arms[0]] = goal[arms[0]]
    out = [mid.copy()]
    if not np.allclose(mid, goal):
        out.append(goal.copy())
    return out


@lru_cache(maxsize=512)
def _transition(cat: ConfigurationCatalogue, start_t: tuple, goal_t: tuple) -> list[np.ndarray]:
    start, goal = np.array(start_t), np.array(goal_t)
    if np.allclose(start, goal, atol=1e-3):
        return [goal]
    straight = _one_arm_at_a_time(start, goal)
    path = [start, *straight]
    if all(cat._segment_free(a, b) for a, b in zip(path, path[1:], strict=False)):
        return straight
    inline = cat[NARROW].joint_vector()
    via = _one_arm_at_a_time(start, inline) + _one_arm_at_a_time(inline, goal)
    path = [start, *via]
    if all(cat._segment_free(a, b) for a, b in zip(path, path[1:], strict=False)):
        return via
    raise RuntimeError(f"no self-collision-free transition from {start_t} to {goal_t}")


def _polygons_overlap(a: np.ndarray, b: np.ndarray, margin: float) -> bool:
    """Separating-axis test for two convex polygons (N, 2), grown by ``margin``."""
    for poly in (a, b):
        edges = np.roll(poly, -1, axis=0) - poly
        normals = np.stack([-edges[:, 1], edges[:, 0]], axis=1)
        normals /= np.linalg.norm(normals, axis=1, keepdims=True)
        pa, pb = a @ normals.T, b @ normals.T
        if np.any((pa.max(axis=0) + margin < pb.min(axis=0))
                  | (pb.max(axis=0) + margin < pa.min(axis=0))):
            return False
    return True


@lru_cache(maxsize=4)
def _catalogue_for(path: str) -> ConfigurationCatalogue:
    return ConfigurationCatalogue(path)


def default_catalogue() -> ConfigurationCatalogue:
    """The catalogue for the committed URDF (built once per process)."""
    return _catalogue_for(str(URDF_PATH))


PLANNER_CATALOGUES_KEPT = 16
"""Planner footprint catalogues kept per process (one per set of shapes)."""


class Hashed:
    """An unhashable value made a cache key by a digest of its own (the map, the catalogue)."""

    def __init__(self, value, key: str) -> None:
        self.value, self.key = value, key

    def __hash__(self) -> int:
        return hash(self.key)

    def __eq__(self, other) -> bool:
        return isinstance(other, Hashed) and other.key == self.key


def planner_catalogue(cat: ConfigurationCatalogue | None = None,
                      names: tuple[str, ...] | None = None, travelling: str = "T"):
    """The planner's footprint catalogue built from the robot's configurations (``names``,
    default all), with the area every reconfiguration between them sweeps; ``travelling``
    is the shape the planner prefers (``travelling_configuration``). Built once per
    catalogue, shapes and travelling shape in a process (the sweeps take 1-2 s)."""
    cat = cat or default_catalogue()
    names = tuple(names or cat.names)
    if travelling not in names:
        raise UserInputError(f"travelling_configuration {travelling!r}: expected one of "
                             f"{', '.join(names)}")
    return _planner_catalogue(Hashed(cat, str(id(cat))), names, travelling)


@lru_cache(maxsize=PLANNER_CATALOGUES_KEPT)
def _planner_catalogue(hashed_cat, names: tuple[str, ...], travelling: str):
    import inspect

    from planner.footprint import Footprint, FootprintCatalogue

    cat = hashed_cat.value
    fps = [Footprint(c.name, c.code, c.footprint.length_m, c.footprint.width_m,
                     c.footprint.offset_m) for c in cat if c.name in names]
    kw = {}
    if "sweeps" in inspect.signature(FootprintCatalogue).parameters:
        sweeps = {}
        for key, (length, width, ox, oy) in _sweep_envelopes(cat, names).items():
            a, b = key.split("->")
            sweeps[(a, b)] = Footprint(key, cat[b].code, length, width, (ox, oy))
        kw["sweeps"] = sweeps
    return FootprintCatalogue(fps, travelling=travelling, narrow="d", **kw)


def _sweep_envelopes(cat: ConfigurationCatalogue, names: tuple[str, ...]) -> dict:
    """``{"a->b": [length, width, offset x, offset y]}`` of every reconfiguration between
    ``names``, m: kept in the file cache (:mod:`amoeba_bullet.disk_cache`) by the URDF's
    content and this code, so each process does not sweep them again."""
    from amoeba_bullet.disk_cache import cached, file_digest

    def compute() -> dict:
        out = {}
        for a in names:
            for b in names:
                if a != b:
                    e = cat.transition_envelope(a, b)
                    out[f"{a}->{b}"] = [e.length_m, e.width_m, *e.offset_m]
        return out

    inputs = {"urdf": file_digest(cat.urdf_path), "names": list(names)}
    return cached("sweeps", inputs, ("amoeba_bullet.configurations", "amoeba_bullet.kinematics"),
                  compute)
