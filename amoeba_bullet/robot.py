"""AMOEBA-I in PyBullet: joint actuation between configurations, track drive, waypoints.

* :meth:`Robot.reconfigure` moves the four arm joints with their motors (effort and speed
  limited) along a self-collision-free sequence while the simulation steps. It never sets
  joint angles directly.
* :meth:`Robot.set_twist` maps a body twist (forward speed, yaw rate) to the speed of every
  road wheel of every module, for whatever shape the robot is in.
* :meth:`Robot.drive_to` / :meth:`Robot.turn_to` close the loop on the measured base pose
  (skid-steer turning in PyBullet is far from ideal, so nothing here assumes ideal kinematics).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pybullet as p

from amoeba_bullet.configurations import ConfigurationCatalogue, default_catalogue
from amoeba_bullet.errors import UserInputError
from amoeba_bullet.kinematics import FootprintRect, footprint_from_poses
from amoeba_bullet.robot_model import ARM_JOINTS, DEFAULT_GEOMETRY, URDF_PATH, RobotGeometry
from amoeba_bullet.world import World
from planner.checks import is_number

WHEEL_CONTACT_STIFFNESS = 6e4
"""Contact stiffness of every road wheel, N/m: the rubber tread's give. The whole robot's
weight (777 N) on one wheel, as on the edge of a block, sinks it 777 / 6e4 = 1.3 cm into
the edge (2.6 cm at the former 3e4, which the physics check reported as penetration)."""

WHEEL_CONTACT_DAMPING = 2.1e3
"""Contact damping of every road wheel, N s/m (grown with the square root of the
stiffness, so the tread's damping ratio stays what it was at 3e4 and 1.5e3)."""


def clamp(x: float, lo: float, hi: float) -> float:
    """``x`` limited to [lo, hi] (a float; np.clip costs ~20 times as much on a scalar)."""
    return float(min(hi, max(lo, x)))


def wrap_angle(a: float) -> float:
    """Angle wrapped to [-pi, pi), rad."""
    return (a + math.pi) % (2 * math.pi) - math.pi


STEP_TURN_TOLERANCE_DEG = 4.0
"""A planner step's turn ends within this of its heading, deg (a turn in place smaller
than ``turn_first_deg / 3`` of :meth:`Robot.drive_segment` is not made at all). The
planners' off-plan test (``planner.oracle.REPLAN_HEADING_RAD``) must be wider, or a step
this follower leaves as done is planned and issued again."""


@dataclass(frozen=True)
class DriveParams:
    """Gains and limits of the track drive and the waypoint follower."""

    control_rate_hz: float = 60.0  # how often the follower updates the track speeds
    max_speed_m_s: float = 0.5  # forward speed limit
    max_yaw_rate_rad_s: float = 0.8
    heading_gain: float = 2.5  # yaw rate per rad of heading error, 1/s
    speed_gain: float = 1.2  # forward speed per metre of distance, 1/s
    turn_in_place_deg: float = 30.0  # heading error above which the robot turns on the spot
    position_tolerance_m: float = 0.05
    yaw_tolerance_deg: float = 2.0
    stall_window_s: float = 4.0  # no progress of 2 cm in this long means blocked
    min_turn_rate_rad_s: float = 0.08  # slowest on-the-spot turn expected (sets turn timeouts)
    tip_over_deg: float = 50.0  # roll or pitch beyond this counts as tipped over


@dataclass(frozen=True)
class ReconfigurationParams:
    tolerance_rad: float = 0.01  # every arm joint within this of its target ends the move
    settle_timeout_s: float = 4.0  # after the set-point arrives, time allowed to settle
    timeout_s: float = 30.0
    blocked_error_rad: float = 0.25  # set-point ahead of the joint by this much: blocked
    blocked_force_n: float = 40.0  # a scene body pressing on the robot this hard ...
    blocked_time_s: float = 0.3  # ... for this long stops the move: blocked
    max_base_drift_m: float = 0.2  # centre module pushed this far while touching: blocked
    max_base_drift_deg: float = 25.0
    position_gain: float = 0.4
    velocity_gain: float = 1.0


@dataclass
class ReconfigurationResult:
    """What :meth:`Robot.reconfigure` did."""

    target: str
    reached: bool
    duration_s: float  # simulated seconds
    max_joint_error_rad: float
    reason: str | None = None  # why not reached: "blocked by ...", "timeout"
    start: str | None = None  # name of the configuration it started from, if any

    def as_dict(self) -> dict:
        return {
            "from": self.start,
            "to": self.target,
            "reached": self.reached,
            "duration_s": round(self.duration_s, 4),
            "max_joint_error_rad": round(self.max_joint_error_rad, 5),
            "reason": self.reason,
        }


@dataclass
class DriveResult:
    reached: bool
    duration_s: float
    final_error_m: float
    final_yaw_error_deg: float = 0.0
    reason: str | None = None  # "timeout", "blocked", "tipped_over"


@dataclass
class _WheelSet:
    indices: list[int] = field(default_factory=list)
    names: list[str] = field(default_factory=list)
    module: list[str] = field(default_factory=list)


class Robot:
    """AMOEBA-I loaded into a :class:`~amoeba_bullet.world.World`.

    ``configuration`` is the shape it is spawned in (its joints are placed there once, before
    the first step; every later change goes through :meth:`reconfigure`).
    """

    def __init__(
        self,
        world: World,
        start_xy: tuple[float, float] = (0.0, 0.0),
        start_yaw: float = 0.0,
        configuration: str = "T",
        urdf_path: str | Path = URDF_PATH,
        geometry: RobotGeometry = DEFAULT_GEOMETRY,
        drive: DriveParams | None = None,
        reconfig: ReconfigurationParams | None = None,
        catalogue: ConfigurationCatalogue | None = None,
    ) -> None:
        finite = is_number
        if not (
            isinstance(start_xy, (tuple, list, np.ndarray))
            and len(start_xy) == 2
            and all(finite(v) for v in start_xy)
        ):
            raise UserInputError(
                f"robot start_xy: expected two finite numbers (x, y) in metres (got {start_xy!r})"
            )
        if not finite(start_yaw):
            raise UserInputError(
                f"robot start_yaw: expected a finite angle in radians (got {start_yaw!r})"
            )
        self.world = world
        self.cid = world.client
        self.geometry = geometry
        self.drive_params = drive or DriveParams()
        self.reconfig_params = reconfig or ReconfigurationParams()
        self.catalogue = catalogue or (
            default_catalogue() if Path(urdf_path) == URDF_PATH
            else ConfigurationCatalogue(urdf_path)
        )
        start_cfg = self.catalogue[configuration]
        z = 0.002
        self.body = p.loadURDF(
            str(urdf_path),
            basePosition=[start_xy[0], start_xy[1], geometry.axle_height + z],
            baseOrientation=p.getQuaternionFromEuler([0, 0, start_yaw]),
            flags=p.URDF_USE_INERTIA_FROM_FILE,
            physicsClientId=self.cid,
        )
        self.joint_index: dict[str, int] = {}
        self.link_index: dict[str, int] = {"centre_module": -1}
        for i in range(p.getNumJoints(self.body, physicsClientId=self.cid)):
            info = p.getJointInfo(self.body, i, physicsClientId=self.cid)
            self.joint_index[info[1].decode()] = i
            self.link_index[info[12].decode()] = i
        self.arm_idx = [self.joint_index[j] for j in ARM_JOINTS]
        self.wheels = _WheelSet()
        for name, i in self.joint_index.items():
            if "_wheel_" in name:
                self.wheels.indices.append(i)
                self.wheels.names.append(name)
                self.wheels.module.append(name.split("_wheel_")[0])
        self.laser_link = self.link_index["laser_link"]
        self._wheel_forces = [self.geometry.wheel_effort] * len(self.wheels.indices)
        # Each road wheel's frame in its module's frame is fixed (its own joint spins about
        # its axle, which moves neither its centre nor its rolling direction): the wheel
        # geometry of a shape needs the module frames only.
        model = self.catalogue.model
        wheel_joints = [model.joints[n] for n in self.wheels.names]
        self._wheel_parent = [j.parent for j in wheel_joints]
        self._wheel_modules = tuple(dict.fromkeys(self._wheel_parent))
        self._wheel_origin = np.array([j.origin[:, 3] for j in wheel_joints])  # (n, 4)
        self._wheel_x = np.array([j.origin[:3, 0] for j in wheel_joints])  # (n, 3)
        self._setup_dynamics()
        # Spawn in the requested shape (placement before the first step, not actuation).
        for j, q in zip(self.arm_idx, start_cfg.joint_vector(), strict=True):
            p.resetJointState(self.body, j, q, 0.0, physicsClientId=self.cid)
        self.configuration = start_cfg.name
        self._hold_arms(start_cfg.joint_vector())
        self._track_map = self._compute_track_map()
        self.on_control: list[Callable[[Robot], None]] = []  # called at every control update

    # -- set-up ----------------------------------------------------------------------------
    def _setup_dynamics(self) -> None:
        g, cid = self.geometry, self.cid
        lateral = g.wheel_lateral_friction_ratio
        for i in self.wheels.indices:
            # Every revolute joint starts with a braking motor; wheels get velocity control
            # from set_twist, here they start free.
            p.setJointMotorControl2(self.body, i, p.VELOCITY_CONTROL, targetVelocity=0,
                                    force=0, physicsClientId=cid)
            p.changeDynamics(self.body, i, lateralFriction=g.wheel_friction,
                             anisotropicFriction=[1.0, lateral, 1.0],
                             rollingFriction=0.0, spinningFriction=0.0,
                             contactStiffness=WHEEL_CONTACT_STIFFNESS,
                             contactDamping=WHEEL_CONTACT_DAMPING,
                             physicsClientId=cid)
        for link in ("centre_module", "front_module", "rear_module", "front_arm", "rear_arm"):
            p.changeDynamics(self.body, self.link_index[link], lateralFriction=0.4,
                             physicsClientId=cid)

    def _hold_arms(self, q: np.ndarray, qdot: np.ndarray | None = None) -> None:
        """Position set-points (rad) and feed-forward velocities (rad/s) for the arm motors,
        limited to the joints' effort and speed."""
        g, rp = self.geometry, self.reconfig_params
        qdot = np.zeros(len(self.arm_idx)) if qdot is None else qdot
        for j, qj, vj in zip(self.arm_idx, q, qdot, strict=True):
            p.setJointMotorControl2(
                self.body, j, p.POSITION_CONTROL, targetPosition=float(qj),
                targetVelocity=float(vj), force=g.arm_joint_effort,
                positionGain=rp.position_gain, velocityGain=rp.velocity_gain,
                maxVelocity=g.arm_joint_speed, physicsClientId=self.cid,
            )

    def _wheel_geometry(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Road-wheel centres (n, 2) and rolling directions (n, 2) in the body frame at arm
        angles ``q`` (rad), by forward kinematics of the URDF."""
        poses = self.catalogue.model.link_poses(dict(zip(ARM_JOINTS, q, strict=True)),
                                                self._wheel_modules)
        mats = np.stack([poses[m][:2] for m in self._wheel_parent])  # (n, 2, 4)
        pos = np.einsum("nij,nj->ni", mats, self._wheel_origin)
        fwd = np.einsum("nij,nj->ni", mats[:, :, :3], self._wheel_x)
        return pos, fwd

    def _compute_track_map(self, q: np.ndarray | None = None) -> np.ndarray:
        """Matrix (n_wheels, 2) from body twist (v m/s forward, w rad/s about the wheels'
        centroid) to road-wheel speeds (rad/s)."""
        q = self.arm_angles() if q is None else q
        return self._track_map_of(*self._wheel_geometry(q))

    def _track_map_of(self, pos: np.ndarray, fwd: np.ndarray) -> np.ndarray:
        """The track map (see :meth:`_compute_track_map`) of road wheels at body-frame
        centres ``pos`` (n, 2) rolling along ``fwd`` (n, 2)."""
        # The yaw rate turns the body about the centroid c of its road wheels, so that the
        # track forces of an asymmetric shape balance; for symmetric shapes c is the origin.
        # The velocity of a wheel centre for twist (v, w) is then (v - w (y - cy), w (x - cx)).
        rel = pos - pos.mean(axis=0)
        col_v = fwd[:, 0]
        col_w = -rel[:, 1] * fwd[:, 0] + rel[:, 0] * fwd[:, 1]
        return np.stack([col_v, col_w], axis=1) / self.geometry.wheel_radius

    def _joint_motion_wheel_speeds(self, q: np.ndarray, qdot: np.ndarray) -> np.ndarray:
        """Wheel speeds (rad/s) that let every module roll with the motion the arm joint
        velocities ``qdot`` (rad/s) give it, the centre module standing still."""
        return self._joint_motion_from(self._wheel_geometry(q), q, qdot)

    def _joint_motion_from(self, geometry: tuple[np.ndarray, np.ndarray], q: np.ndarray,
                           qdot: np.ndarray) -> np.ndarray:
        """:meth:`_joint_motion_wheel_speeds` given the wheel geometry at ``q``."""
        eps = 1e-3
        pos0, fwd = geometry
        pos1, _ = self._wheel_geometry(q + eps * qdot)
        vel = (pos1 - pos0) / eps
        return np.einsum("ij,ij->i", vel, fwd) / self.geometry.wheel_radius

    # -- state -----------------------------------------------------------------------------
    def pose(self) -> tuple[float, float, float]:
        """Base (centre module) pose on the floor: x m, y m, yaw rad."""
        pos, orn = p.getBasePositionAndOrientation(self.body, physicsClientId=self.cid)
        yaw = p.getEulerFromQuaternion(orn)[2]
        return float(pos[0]), float(pos[1]), float(yaw)

    def roll_pitch(self) -> tuple[float, float]:
        _, orn = p.getBasePositionAndOrientation(self.body, physicsClientId=self.cid)
        r, pt, _ = p.getEulerFromQuaternion(orn)
        return float(r), float(pt)

    def tipped_over(self) -> bool:
        r, pt = self.roll_pitch()
        lim = math.radians(self.drive_params.tip_over_deg)
        return abs(r) > lim or abs(pt) > lim

    def _pose_tipped(self) -> tuple[float, float, float, bool]:
        """:meth:`pose` and :meth:`tipped_over` from one reading of the base state (the
        followers need both at every control update)."""
        pos, orn = p.getBasePositionAndOrientation(self.body, physicsClientId=self.cid)
        r, pt, yaw = p.getEulerFromQuaternion(orn)
        lim = math.radians(self.drive_params.tip_over_deg)
        return float(pos[0]), float(pos[1]), float(yaw), abs(r) > lim or abs(pt) > lim

    def arm_angles(self) -> np.ndarray:
        states = p.getJointStates(self.body, self.arm_idx, physicsClientId=self.cid)
        return np.array([s[0] for s in states])

    def link_world_poses(self) -> dict[str, np.ndarray]:
        """Every link frame (URDF frame, 4 x 4) in the world, as measured in physics."""
        poses = {}
        pos, orn = p.getBasePositionAndOrientation(self.body, physicsClientId=self.cid)
        poses["centre_module"] = _pose_matrix(pos, orn)
        named = [(n, i) for n, i in self.link_index.items() if i >= 0]
        states = p.getLinkStates(self.body, [i for _, i in named], physicsClientId=self.cid)
        for (name, _), st in zip(named, states, strict=True):
            poses[name] = _pose_matrix(st[4], st[5])
        return poses

    def measured_footprint(self) -> FootprintRect:
        """Footprint from the links' collision geometry at their poses in physics."""
        return footprint_from_poses(self.link_world_poses(), self.catalogue.model.shapes,
                                    "centre_module")

    # -- driving ---------------------------------------------------------------------------
    def wheel_speeds(self, v: float, w: float) -> np.ndarray:
        """Road-wheel speeds (rad/s) for body twist (v m/s, w rad/s), scaled down together
        when any wheel would exceed its speed limit."""
        s = self._track_map @ np.array([v, w])
        peak = float(np.abs(s).max()) if len(s) else 0.0
        if peak > self.geometry.wheel_max_speed:
            s *= self.geometry.wheel_max_speed / peak
        return s

    def set_twist(self, v: float, w: float) -> None:
        """Command forward speed ``v`` (m/s) and yaw rate ``w`` (rad/s) of the body."""
        self._command_wheels(self.wheel_speeds(v, w))

    def _command_wheels(self, speeds: np.ndarray) -> None:
        p.setJointMotorControlArray(
            self.body, self.wheels.indices, p.VELOCITY_CONTROL,
            targetVelocities=speeds.tolist(),
            forces=self._wheel_forces,
            physicsClientId=self.cid,
        )

    def stop(self) -> None:
        self.set_twist(0.0, 0.0)

    def reset_commands(self, configuration: str) -> None:
        """After the physics state was restored (``restoreState``) to a moment when the robot
        stood in ``configuration``: drop the control callbacks, hold the arms there with their
        motors, recompute the track map of that shape and stop the wheels. Motor commands are
        not part of a saved state, so they are issued again here."""
        cfg = self.catalogue[configuration]
        self.on_control.clear()
        self.configuration = cfg.name
        self._hold_arms(cfg.joint_vector())
        self._track_map = self._compute_track_map(cfg.joint_vector())
        self.stop()

    def _control_steps(self) -> int:
        return max(1, round(1.0 / (self.drive_params.control_rate_hz * self.world.dt)))

    def _advance(self) -> None:
        self.world.step(self._control_steps())
        for cb in self.on_control:
            cb(self)

    def drive_to(
        self, xy: tuple[float, float], timeout_s: float = 60.0, tolerance_m: float | None = None,
        max_speed: float | None = None,
    ) -> DriveResult:
        """Drive the base to ``xy`` (m) with the closed-loop follower; turns on the spot
        first when the heading error is large."""
        dp = self.drive_params
        tol = dp.position_tolerance_m if tolerance_m is None else tolerance_m
        vmax = dp.max_speed_m_s if max_speed is None else max_speed
        t0 = self.world.sim_time_s
        watch = _MotionWatch(self, t0, timeout_s)
        while True:
            x, y, yaw, tipped = self._pose_tipped()
            dx, dy = xy[0] - x, xy[1] - y
            dist = math.hypot(dx, dy)
            t = self.world.sim_time_s
            if dist < tol:
                self.stop()
                return DriveResult(True, t - t0, dist)
            reason = watch.interrupt(t, -dist, tipped)
            if reason:
                self.stop()
                return DriveResult(False, t - t0, dist, reason=reason)
            err = wrap_angle(math.atan2(dy, dx) - yaw)
            reverse = abs(err) > math.radians(100) and dist < 0.4
            if reverse:
                err = wrap_angle(err + math.pi)
            w = clamp(dp.heading_gain * err, -dp.max_yaw_rate_rad_s, dp.max_yaw_rate_rad_s)
            if abs(err) > math.radians(dp.turn_in_place_deg):
                v = 0.0
            else:
                v = min(vmax, dp.speed_gain * dist) * math.cos(err)
                v = -v if reverse else v
            self.set_twist(v, w)
            self._advance()

    def drive_segment(self, target_xy: tuple[float, float], timeout_s: float = 60.0,
                      turn_first_deg: float = 12.0, lookahead_m: float = 0.4,
                      line_start: tuple[float, float] | None = None,
                      body_heading: float | None = None) -> DriveResult:
        """Execute one planner step as the planar model does: turn on the spot to the
        segment's heading, then drive along the straight segment to ``target_xy``, ending
        when the along-track progress reaches the segment's end.

        The segment starts at ``line_start`` (the position the step was planned from; by
        default the current position), so a drift since planning (e.g. during a
        reconfiguration) is steered out instead of carried along. ``body_heading`` (rad) is
        the heading the step was planned in: when the segment points more than 90 deg away
        from it the robot drives backwards, as planned, instead of turning round; a step
        that does not move (a turn in place) turns to it."""
        dp = self.drive_params
        x, y, yaw = self.pose()
        x0, y0 = (x, y) if line_start is None else line_start
        dx, dy = target_xy[0] - x0, target_xy[1] - y0
        length = math.hypot(dx, dy)
        t0 = self.world.sim_time_s
        left = math.hypot(target_xy[0] - x, target_xy[1] - y)
        if length < dp.position_tolerance_m or left < dp.position_tolerance_m:
            # Shorter than the position tolerance: a turn in place (a planned one, or its
            # end moved by a few cm to keep d_s); turning to the segment's own heading
            # instead would turn the body somewhere nobody planned.
            if body_heading is not None and \
                    abs(wrap_angle(body_heading - yaw)) > math.radians(turn_first_deg / 3):
                turn = self.turn_to(body_heading, timeout_s=10.0 + abs(wrap_angle(
                    body_heading - yaw)) / dp.min_turn_rate_rad_s,
                    tolerance_deg=STEP_TURN_TOLERANCE_DEG)
                x, y, _ = self.pose()
                return DriveResult(turn.reached, self.world.sim_time_s - t0,
                                   math.hypot(target_xy[0] - x, target_xy[1] - y),
                                   turn.final_yaw_error_deg, reason=turn.reason)
            return DriveResult(True, 0.0, left)
        heading = math.atan2(dy, dx)
        backwards = body_heading is not None and \
            abs(wrap_angle(heading - body_heading)) > math.pi / 2
        if backwards:  # the body faces away from the motion
            heading = wrap_angle(heading + math.pi)
        turn_angle = abs(wrap_angle(heading - yaw))
        if turn_angle > math.radians(turn_first_deg):
            # Long shapes turn slowly on their tracks (d: about 0.15 rad/s): allow for it.
            turn_timeout = 10.0 + turn_angle / dp.min_turn_rate_rad_s
            turn = self.turn_to(heading, timeout_s=turn_timeout,
                                tolerance_deg=STEP_TURN_TOLERANCE_DEG)
            if not turn.reached:
                # Undo the part of the turn that was made: the planner planned from the
                # old heading, and a shape wedged against a wall can do nothing else.
                self.turn_to(yaw, timeout_s=turn_timeout,
                             tolerance_deg=STEP_TURN_TOLERANCE_DEG)
                return DriveResult(False, self.world.sim_time_s - t0, length,
                                   turn.final_yaw_error_deg,
                                   reason="blocked" if turn.reason == "timeout" else turn.reason)
        ux, uy = dx / length, dy / length
        watch = _MotionWatch(self, t0, timeout_s)
        while True:
            x, y, yaw, tipped = self._pose_tipped()
            t = self.world.sim_time_s
            along = (x - x0) * ux + (y - y0) * uy
            cross = -(x - x0) * uy + (y - y0) * ux
            remaining = length - along
            if remaining < dp.position_tolerance_m * 0.5:
                self.stop()
                return DriveResult(True, t - t0, math.hypot(target_xy[0] - x, target_xy[1] - y))
            reason = watch.interrupt(t, along, tipped)
            if reason:
                self.stop()
                return DriveResult(False, t - t0, remaining, reason=reason)
            # Stanley-type steering: the segment's heading plus a correction towards the line
            # that grows with the cross-track error (m), fading out over the last 0.2 m
            # so that the robot ends on the planned heading.
            fade = min(1.0, remaining / 0.2)
            err = wrap_angle(heading - yaw) - fade * math.atan(cross / lookahead_m)
            w = clamp(dp.heading_gain * err, -dp.max_yaw_rate_rad_s, dp.max_yaw_rate_rad_s)
            v = min(dp.max_speed_m_s, dp.speed_gain * remaining + 0.05) * max(math.cos(err), 0)
            self.set_twist(-v if backwards else v, w)
            self._advance()

    def turn_to(self, yaw_target: float, timeout_s: float = 30.0,
                tolerance_deg: float | None = None) -> DriveResult:
        """Turn on the spot to heading ``yaw_target`` (rad), closed loop on the measured yaw."""
        dp = self.drive_params
        tol = math.radians(dp.yaw_tolerance_deg if tolerance_deg is None else tolerance_deg)
        t0 = self.world.sim_time_s
        settled = 0
        hold = self.pose()
        while True:
            x, y, yaw = self.pose()
            err = wrap_angle(yaw_target - yaw)
            # Hold the start position along the current heading while turning.
            along = (hold[0] - x) * math.cos(yaw) + (hold[1] - y) * math.sin(yaw)
            v = clamp(1.5 * along, -0.15, 0.15)
            t = self.world.sim_time_s
            if abs(err) < tol:
                settled += 1
                if settled >= 3:
                    self.stop()
                    return DriveResult(True, t - t0, 0.0, math.degrees(err))
            else:
                settled = 0
            if t - t0 > timeout_s:
                self.stop()
                return DriveResult(False, t - t0, 0.0, math.degrees(err), reason="timeout")
            w = clamp(dp.heading_gain * err, -dp.max_yaw_rate_rad_s, dp.max_yaw_rate_rad_s)
            # Skid-steer needs some yaw rate to break static friction; keep at least 0.15.
            if abs(w) < 0.15:
                w = math.copysign(0.15, err)
            self.set_twist(v, w)
            self._advance()

    # -- reconfiguration -------------------------------------------------------------------
    def reconfigure(self, name: str, timeout_s: float | None = None) -> ReconfigurationResult:
        """Actuate the change to configuration ``name`` with the joint motors.

        The arm set-points follow the catalogue's self-collision-free waypoints at the
        joints' speed limit while the simulation steps; the centre module's tracks brake and
        the end modules' road wheels roll freely. Returns whether every joint ended within
        tolerance, the simulated duration, and why not (blocked by a body, timeout).
        """
        target = self.catalogue[name]
        rp, g = self.reconfig_params, self.geometry
        timeout = rp.timeout_s if timeout_s is None else timeout_s
        start_name = self.configuration
        t0 = self.world.sim_time_s
        q = self.arm_angles()
        waypoints = self.catalogue.transition(q, target.name)
        goal = target.joint_vector()
        self.stop()
        x0, y0, yaw0 = self.pose()
        n_ctrl = self._control_steps()
        dt_ctrl = n_ctrl * self.world.dt
        setpoint = q.copy()
        reason = None
        pressed_s, touched = 0.0, set()
        for wp in waypoints:
            delta = wp - setpoint
            span = float(np.max(np.abs(delta)))
            steps = max(1, math.ceil(span / (g.arm_joint_speed * 0.95 * dt_ctrl)))
            qdot = delta / (steps * dt_ctrl)
            for k in range(1, steps + 1):
                sp = setpoint + delta * (k / steps)
                self._hold_arms(sp, qdot)
                self._assist_tracks(self.arm_angles(), qdot, (x0, y0, yaw0))
                self.world.step(n_ctrl)
                for cb in self.on_control:
                    cb(self)
                lag = float(np.max(np.abs(sp - self.arm_angles())))
                forces = self._scene_contact_forces()  # one contact query for both sets
                pushing = {b for b, f in forces if f > rp.blocked_force_n}
                touched |= {b for b, f in forces if f > 0.0}
                pressed_s = pressed_s + dt_ctrl if pushing else 0.0
                if (lag > rp.blocked_error_rad or pressed_s > rp.blocked_time_s
                        or (touched and self._pushed_away((x0, y0, yaw0)))):
                    reason = self._blocked_reason(touched)
                    break
                if self.world.sim_time_s - t0 > timeout:
                    reason = "timeout"
                    break
            if reason:
                break
            setpoint = wp.copy()
        if reason is None:
            self._hold_arms(goal)
            self.stop()
            settle_t0 = self.world.sim_time_s
            while True:
                err = float(np.max(np.abs(goal - self.arm_angles())))
                if err < rp.tolerance_rad:
                    break
                if (self.world.sim_time_s - settle_t0 > rp.settle_timeout_s
                        or self.world.sim_time_s - t0 > timeout):
                    reason = "timeout"
                    break
                self.world.step(n_ctrl)
                for cb in self.on_control:
                    cb(self)
        q_now = self.arm_angles()
        err = float(np.max(np.abs(goal - q_now)))
        duration = self.world.sim_time_s - t0
        if reason is None:
            self.configuration = target.name
        else:
            # Hold where it stopped; the shape is no longer a catalogue one.
            self._hold_arms(q_now)
        self._track_map = self._compute_track_map(q_now)
        self.stop()
        return ReconfigurationResult(target.name, reason is None, duration, err, reason,
                                     start=start_name)

    def _assist_tracks(self, q: np.ndarray, qdot: np.ndarray,
                       hold: tuple[float, float, float]) -> None:
        """During a reconfiguration: the end modules' tracks roll with the motion the arms
        give them, and every track corrects drift of the centre module from pose ``hold``."""
        x, y, yaw = self.pose()
        dx, dy = hold[0] - x, hold[1] - y
        along = dx * math.cos(yaw) + dy * math.sin(yaw)
        v = clamp(2.0 * along, -0.2, 0.2)
        w = clamp(3.0 * wrap_angle(hold[2] - yaw), -0.4, 0.4)
        geometry = self._wheel_geometry(q)  # one forward kinematics for both terms
        track = self._track_map_of(*geometry)
        speeds = track @ np.array([v, w]) + self._joint_motion_from(geometry, q, qdot)
        self._command_wheels(np.clip(speeds, -self.geometry.wheel_max_speed,
                                     self.geometry.wheel_max_speed))

    def _pushed_away(self, hold: tuple[float, float, float]) -> bool:
        """Whether the centre module moved more than the reconfiguration allows from
        ``hold`` (a scene body is pushing the robot around instead of giving way)."""
        rp = self.reconfig_params
        x, y, yaw = self.pose()
        return (math.hypot(x - hold[0], y - hold[1]) > rp.max_base_drift_m
                or abs(wrap_angle(yaw - hold[2])) > math.radians(rp.max_base_drift_deg))

    def _scene_contacts(self, min_force_n: float = 0.0) -> set[int]:
        """Bodies other than the robot and the floor touching the robot with a normal force
        above ``min_force_n`` (N)."""
        return {b for b, f in self._scene_contact_forces() if f > min_force_n}

    def _scene_contact_forces(self) -> list[tuple[int, float]]:
        """(body, normal force N) of every contact point of a body other than the robot
        and the floor bodies with the robot."""
        floors = self.world.floor_ids or (self.world.floor_id,)
        return [(c[2], c[9])
                for c in p.getContactPoints(bodyA=self.body, physicsClientId=self.cid)
                if c[2] != self.body and c[2] not in floors]

    def _blocked_reason(self, touched: set[int]) -> str:
        others = self._scene_contacts() | touched
        if others:
            return "blocked by body " + ",".join(str(b) for b in sorted(others))
        return "blocked"

    def move_joints(self, joints: dict[str, float], timeout_s: float = 20.0) -> float:
        """Drive the named arm joints to targets (rad) with their motors, outside the
        catalogue; returns the largest remaining error (rad). Unknown joints and targets
        outside the limits raise :class:`UserInputError` naming the value."""
        self.catalogue.check_joint_targets(joints)
        goal = self.arm_angles()
        for name, v in joints.items():
            goal[ARM_JOINTS.index(name)] = v
        self._hold_arms(goal)
        t0 = self.world.sim_time_s
        while self.world.sim_time_s - t0 < timeout_s:
            if np.max(np.abs(goal - self.arm_angles())) < self.reconfig_params.tolerance_rad:
                break
            self.world.step(self._control_steps())
        self.configuration = self.catalogue.match(self.arm_angles())
        self._track_map = self._compute_track_map()
        return float(np.max(np.abs(goal - self.arm_angles())))


class _MotionWatch:
    """Ends a closed-loop motion that cannot finish: the robot tipped over, made no progress
    of 2 cm within the stall window ("blocked"), or ran out of time ("timeout")."""

    def __init__(self, robot: Robot, t0: float, timeout_s: float) -> None:
        self.robot, self.t0, self.timeout_s = robot, t0, timeout_s
        self.best, self.best_t = -math.inf, t0

    def interrupt(self, t: float, progress: float, tipped: bool | None = None) -> str | None:
        """``progress`` (m) grows as the motion advances; ``tipped``: whether the robot is
        tipped over now (read here when not given). Returns why to stop, or None."""
        if self.robot.tipped_over() if tipped is None else tipped:
            return "tipped_over"
        if progress > self.best + 0.02:
            self.best, self.best_t = progress, t
        if t - self.best_t > self.robot.drive_params.stall_window_s:
            return "blocked"
        if t - self.t0 > self.timeout_s:
            return "timeout"
        return None


def _pose_matrix(pos, orn) -> np.ndarray:
    t = np.eye(4)
    t[:3, :3] = np.array(p.getMatrixFromQuaternion(orn)).reshape(3, 3)
    t[:3, 3] = pos
    return t


def check_configuration_name(name: str, catalogue: ConfigurationCatalogue | None = None) -> str:
    """``name`` if it is a configuration of the catalogue, else a clear :class:`UserInputError`."""
    cat = catalogue or default_catalogue()
    if name not in cat.names:
        raise UserInputError(
            f"unknown configuration {name!r}; valid names are {', '.join(cat.names)}"
        )
    return name
