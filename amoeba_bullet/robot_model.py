"""The AMOEBA-I robot description: one parameter set, and the URDF generated from it.

All sizes and masses of the robot are stated here, in :class:`RobotGeometry`, and nowhere
else. ``urdf/amoeba_i.urdf`` is the output of :func:`urdf_xml` for the default geometry;
regenerate it with ``python -m amoeba_bullet.robot_model`` (a test checks the committed file
equals the generator's output).

Structure (REP-103: x forward, y left, z up, SI units)::

    rear_module --rear_arm_tip-- rear_arm --rear_arm_base-- centre_module (base)
    centre_module --front_arm_base-- front_arm --front_arm_tip-- front_module
    centre_module --fixed-- control_platform --fixed-- laser_link

Each module is a tracked body: its tracks are modelled by road wheels per side (spheres on
continuous joints under velocity control). The four arm joints are revolute about z, so the
three modules stay on the floor and form in-line, side-by-side and angled shapes.
"""

from __future__ import annotations

import argparse
import math
from dataclasses import dataclass
from pathlib import Path
from xml.sax.saxutils import quoteattr

from amoeba_bullet.paths import data_dir

URDF_PATH = data_dir("urdf") / "amoeba_i.urdf"

#: Names of the four reconfiguration joints, in the order joint vectors are given.
ARM_JOINTS = ("front_arm_base", "front_arm_tip", "rear_arm_base", "rear_arm_tip")
MODULES = ("centre_module", "front_module", "rear_module")


@dataclass(frozen=True)
class RobotGeometry:
    """Sizes (m), masses (kg), limits (rad, rad/s, N m) of AMOEBA-I as modelled here.

    The paper gives no dimensions; these are chosen for a tracked rescue robot of this class
    (module 0.56 m long, 79.2 kg in all) and are the single source of every size used by
    the URDF, the footprints and the drive mapping.
    """

    module_length: float = 0.56  # m, along the module's x axis
    module_width: float = 0.32  # m, outer width including the tracks
    body_bottom: float = 0.075  # m above the floor (ground clearance)
    body_top: float = 0.255  # m above the floor
    module_mass: float = 20.0  # kg, hull, motors and batteries of one module
    wheel_radius: float = 0.07  # m, road wheels that stand in for the tracks
    wheels_per_side: int = 3
    wheel_spacing: float = 0.20  # m between road-wheel centres along the module
    wheel_mass: float = 0.6  # kg
    wheel_effort: float = 15.0  # N m, per road wheel
    wheel_max_speed: float = 10.0  # rad/s, i.e. 0.7 m/s track speed
    wheel_friction: float = 1.0  # longitudinal friction coefficient of a road wheel
    # Tracks slip sideways when a skid-steer vehicle turns; the road wheels' friction along
    # their axles is this fraction of the longitudinal one (anisotropic friction).
    wheel_lateral_friction_ratio: float = 0.06
    arm_length: float = 0.38  # m between the two joint axes of an arm
    arm_bracket: float = 0.03  # m from a module's end face to the joint axis
    arm_thickness: float = 0.05  # m, arm size along the module's x
    arm_height: float = 0.06  # m
    arm_mass: float = 2.5  # kg
    arm_joint_limit: float = 1.75  # rad, symmetric limit of every arm joint (about 100 deg)
    arm_joint_effort: float = 350.0  # N m
    arm_joint_speed: float = 0.6  # rad/s
    platform_size: tuple[float, float, float] = (0.20, 0.18, 0.10)  # m, control platform box
    platform_mass: float = 3.0  # kg
    laser_height: float = 0.42  # m above the floor, laser range sensor origin
    laser_mass: float = 0.4  # kg

    @property
    def axle_height(self) -> float:
        """Height of a module's frame origin (its road-wheel axles) above the floor, m."""
        return self.wheel_radius

    @property
    def arm_z(self) -> float:
        """Height of the arm joints in a module frame, m (mid-height of the hull)."""
        return 0.5 * (self.body_bottom + self.body_top) - self.axle_height

    @property
    def joint_offset_x(self) -> float:
        """Distance from a module's centre to the arm joint axis on its end, m."""
        return 0.5 * self.module_length + self.arm_bracket

    @property
    def track_y(self) -> float:
        """Lateral offset of the road-wheel centres from the module's centre line, m."""
        return 0.5 * self.module_width - self.wheel_radius

    def wheel_x(self) -> list[float]:
        """Positions of the road wheels along a module, m."""
        n = self.wheels_per_side
        return [(i - 0.5 * (n - 1)) * self.wheel_spacing for i in range(n)]

    @property
    def height(self) -> float:
        """Overall height above the floor, m (top of the laser)."""
        return self.laser_height + 0.03

    def validate(self) -> None:
        problems = []
        if self.arm_length < self.module_width + 0.02:
            problems.append(
                f"arm_length {self.arm_length} m must exceed module_width + 0.02 m so that a "
                "folded end module clears the centre module"
            )
        if (self.wheels_per_side - 1) * self.wheel_spacing + 2 * self.wheel_radius > (
            self.module_length + 0.05
        ):
            problems.append("road wheels do not fit under the module")
        if self.body_bottom >= self.body_top:
            problems.append("body_bottom must be below body_top")
        if problems:
            raise ValueError("; ".join(problems))


DEFAULT_GEOMETRY = RobotGeometry()


def _box_inertia(m: float, sx: float, sy: float, sz: float) -> tuple[float, float, float]:
    return (
        m * (sy * sy + sz * sz) / 12.0,
        m * (sx * sx + sz * sz) / 12.0,
        m * (sx * sx + sy * sy) / 12.0,
    )


def _f(x: float) -> str:
    """Format a number for the URDF: fixed precision, no negative zero."""
    s = f"{x:.6f}".rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def _v(*xs: float) -> str:
    return " ".join(_f(x) for x in xs)


class _Writer:
    def __init__(self) -> None:
        self.lines: list[str] = []

    def add(self, text: str, indent: int = 0) -> None:
        self.lines.append("  " * indent + text)

    def material(self, name: str, rgba: tuple[float, float, float, float]) -> None:
        color = f"<color rgba={quoteattr(_v(*rgba))}/>"
        self.add(f"<material name={quoteattr(name)}>{color}</material>", 1)

    def link(
        self,
        name: str,
        mass: float,
        inertia: tuple[float, float, float],
        com: tuple[float, float, float],
        shapes: list[tuple[str, tuple[float, float, float], str]],
        material: str,
    ) -> None:
        """A link; ``shapes`` are (geometry xml, origin xyz, kind) used for visual+collision."""
        ixx, iyy, izz = inertia
        self.add(f"<link name={quoteattr(name)}>", 1)
        self.add("<inertial>", 2)
        self.add(f'<origin xyz="{_v(*com)}" rpy="0 0 0"/>', 3)
        self.add(f'<mass value="{_f(mass)}"/>', 3)
        self.add(
            f'<inertia ixx="{_f(ixx)}" ixy="0" ixz="0" iyy="{_f(iyy)}" iyz="0" izz="{_f(izz)}"/>',
            3,
        )
        self.add("</inertial>", 2)
        for geometry, xyz, rpy in shapes:
            for tag in ("visual", "collision"):
                self.add(f"<{tag}>", 2)
                self.add(f'<origin xyz="{_v(*xyz)}" rpy="{rpy}"/>', 3)
                self.add(f"<geometry>{geometry}</geometry>", 3)
                if tag == "visual":
                    self.add(f"<material name={quoteattr(material)}/>", 3)
                self.add(f"</{tag}>", 2)
        self.add("</link>", 1)

    def joint(
        self,
        name: str,
        kind: str,
        parent: str,
        child: str,
        xyz: tuple[float, float, float],
        yaw: float = 0.0,
        axis: tuple[float, float, float] | None = None,
        limit: tuple[float, float, float, float] | None = None,
    ) -> None:
        self.add(f"<joint name={quoteattr(name)} type={quoteattr(kind)}>", 1)
        self.add(f"<parent link={quoteattr(parent)}/>", 2)
        self.add(f"<child link={quoteattr(child)}/>", 2)
        self.add(f'<origin xyz="{_v(*xyz)}" rpy="0 0 {_f(yaw)}"/>', 2)
        if axis is not None:
            self.add(f'<axis xyz="{_v(*axis)}"/>', 2)
        if limit is not None:
            lo, hi, effort, vel = limit
            if kind == "continuous":
                self.add(f'<limit effort="{_f(effort)}" velocity="{_f(vel)}"/>', 2)
            else:
                self.add(
                    f'<limit lower="{_f(lo)}" upper="{_f(hi)}" effort="{_f(effort)}" '
                    f'velocity="{_f(vel)}"/>',
                    2,
                )
            self.add('<dynamics damping="0.0" friction="0.0"/>', 2)
        self.add("</joint>", 1)


def urdf_xml(g: RobotGeometry = DEFAULT_GEOMETRY) -> str:
    """The URDF text of AMOEBA-I for geometry ``g`` (deterministic)."""
    g.validate()
    w = _Writer()
    w.add('<?xml version="1.0"?>')
    w.add("<!-- AMOEBA-I three-module shape-shifting rescue robot.")
    w.add("     Generated by amoeba_bullet.robot_model from RobotGeometry; do not edit. -->")
    w.add('<robot name="amoeba_i">')
    w.material("hull_orange", (0.93, 0.45, 0.10, 1.0))
    w.material("hull_grey", (0.55, 0.57, 0.60, 1.0))
    w.material("track_black", (0.08, 0.08, 0.08, 1.0))
    w.material("arm_steel", (0.35, 0.38, 0.42, 1.0))
    w.material("sensor_blue", (0.15, 0.35, 0.85, 1.0))

    hull_h = g.body_top - g.body_bottom
    hull_z = 0.5 * (g.body_bottom + g.body_top) - g.axle_height
    hull = f'<box size="{_v(g.module_length, g.module_width, hull_h)}"/>'
    hull_inertia = _box_inertia(g.module_mass, g.module_length, g.module_width, hull_h)
    j = g.joint_offset_x

    def module(name: str, frame_x: float, material: str) -> None:
        # The module's frame sits on its arm joint (end modules) or at its centre (centre);
        # ``frame_x`` is the module centre in that frame.
        w.link(name, g.module_mass, hull_inertia, (frame_x, 0, hull_z),
               [(hull, (frame_x, 0, hull_z), "0 0 0")], material)

    def wheels(module_name: str, frame_x: float) -> None:
        sphere = f'<sphere radius="{_f(g.wheel_radius)}"/>'
        i_s = 0.4 * g.wheel_mass * g.wheel_radius**2
        for side, sy in (("left", 1.0), ("right", -1.0)):
            for i, wx in enumerate(g.wheel_x()):
                wname = f"{module_name}_wheel_{side}_{i}"
                w.link(wname, g.wheel_mass, (i_s, i_s, i_s), (0, 0, 0),
                       [(sphere, (0, 0, 0), "0 0 0")], "track_black")
                w.joint(f"{wname}_joint", "continuous", module_name, wname,
                        (frame_x + wx, sy * g.track_y, 0), axis=(0, 1, 0),
                        limit=(0, 0, g.wheel_effort, g.wheel_max_speed))

    def arm(name: str) -> None:
        box = f'<box size="{_v(g.arm_length, g.arm_thickness, g.arm_height)}"/>'
        w.link(name, g.arm_mass,
               _box_inertia(g.arm_mass, g.arm_length, g.arm_thickness, g.arm_height),
               (0.5 * g.arm_length, 0, 0), [(box, (0.5 * g.arm_length, 0, 0), "0 0 0")],
               "arm_steel")

    arm_limit = (-g.arm_joint_limit, g.arm_joint_limit, g.arm_joint_effort, g.arm_joint_speed)
    # Centre module: the base link, frame at its centre on the axle plane.
    module("centre_module", 0.0, "hull_orange")
    wheels("centre_module", 0.0)
    # Control platform and laser range sensor on top of the centre module.
    px, py, pz = g.platform_size
    platform_z = g.body_top - g.axle_height + 0.5 * pz
    w.link("control_platform", g.platform_mass, _box_inertia(g.platform_mass, px, py, pz),
           (0, 0, 0), [(f'<box size="{_v(px, py, pz)}"/>', (0, 0, 0), "0 0 0")], "hull_grey")
    w.joint("control_platform_joint", "fixed", "centre_module", "control_platform",
            (0, 0, platform_z))
    laser_r = 0.04
    w.link("laser_link", g.laser_mass, _box_inertia(g.laser_mass, 0.08, 0.08, 0.06), (0, 0, 0),
           [(f'<cylinder radius="{_f(laser_r)}" length="0.06"/>', (0, 0, 0), "0 0 0")],
           "sensor_blue")
    w.joint("laser_joint", "fixed", "control_platform", "laser_link",
            (0, 0, g.laser_height - g.axle_height - platform_z))
    # Front chain: arm joints at the centre module's front end and the front module's rear end.
    arm("front_arm")
    w.joint("front_arm_base", "revolute", "centre_module", "front_arm", (j, 0, g.arm_z),
            axis=(0, 0, 1), limit=arm_limit)
    module("front_module", j, "hull_orange")
    w.joint("front_arm_tip", "revolute", "front_arm", "front_module",
            (g.arm_length, 0, -g.arm_z), axis=(0, 0, 1), limit=arm_limit)
    wheels("front_module", j)
    # Rear chain: the same, mirrored by a half turn about z.
    arm("rear_arm")
    w.joint("rear_arm_base", "revolute", "centre_module", "rear_arm", (-j, 0, g.arm_z),
            yaw=math.pi, axis=(0, 0, 1), limit=arm_limit)
    module("rear_module", j, "hull_orange")
    w.joint("rear_arm_tip", "revolute", "rear_arm", "rear_module",
            (g.arm_length, 0, -g.arm_z), axis=(0, 0, 1), limit=arm_limit)
    wheels("rear_module", j)
    w.add("</robot>")
    return "\n".join(w.lines) + "\n"


def write_urdf(path: Path = URDF_PATH, geometry: RobotGeometry = DEFAULT_GEOMETRY) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(urdf_xml(geometry), encoding="utf-8")
    return path


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="Write the AMOEBA-I URDF from RobotGeometry.")
    parser.add_argument("--out", type=Path, default=URDF_PATH, help="output file")
    args = parser.parse_args(argv)
    print(write_urdf(args.out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
