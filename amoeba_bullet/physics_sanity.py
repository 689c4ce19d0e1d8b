"""Physics sanity of a bullet run: how deep the robot went into the scene, how far it
tilted, whether its pose stayed finite, and how often it touched an obstacle.

A :class:`PhysicsMonitor` is called at every control update of the robot (it is a callable
taking the robot, as :attr:`amoeba_bullet.robot.Robot.on_control` expects)::

    monitor = PhysicsMonitor(client, robot.body, handle.body_ids, [handle.floor_id])
    robot.on_control.append(monitor)
    ...
    result.update(monitor.as_dict())

Penetration is PyBullet's ``contactDistance`` of the robot's contact points (negative when
the shapes overlap) against obstacle bodies only. The floor never counts: neither the floor
bodies given, nor a contact that looks like ground (on an obstacle body, at most
:data:`GROUND_HEIGHT_M` above the floor with a near-vertical normal), as a mesh scene whose
mesh carries its own floor has. A base pose or velocity that is not finite sets
``nan_pose`` and, with ``raise_on_nan``, raises :class:`PhysicsError` at once, so the run
stops in the control update where the physics broke.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import pybullet as p

#: Contacts on an obstacle body at most this high (m, world z of the point on the
#: obstacle) with a near-vertical normal are ground, not obstacle: a wheel on a mesh
#: scene's own floor. Rubble a robot climbs onto is higher than this.
GROUND_HEIGHT_M = 0.01

#: A contact normal within this angle of vertical (deg) is a ground normal.
GROUND_NORMAL_DEG = 30.0

#: Obstacle contacts are counted every this many control updates (20 Hz at the robot's
#: 60 Hz control rate), as ``contacts_with_scene`` was counted before this module.
COUNT_EVERY = 3


#: The run status of a run stopped by :class:`PhysicsError`.
PHYSICS_ERROR = "physics_error"

#: The fields of :meth:`PhysicsMonitor.as_dict` for a run without physics (the planar
#: engine), which counts its own contacts.
NOT_MEASURED = {"max_penetration_m": None, "max_tilt_deg": None, "nan_pose": False}


class PhysicsError(RuntimeError):
    """The physics produced a non-finite pose or velocity; the run cannot go on."""


def tilt_deg(orientation: Iterable[float]) -> float:
    """Angle (deg) between the body's z axis and the world's vertical for a quaternion
    (x, y, z, w): 0 when level, 90 on its side, 180 upside down."""
    x, y, z, w = orientation
    norm2 = x * x + y * y + z * z + w * w
    cos_tilt = 1.0 - 2.0 * (x * x + y * y) / norm2  # z-z entry of the rotation matrix
    return math.degrees(math.acos(max(-1.0, min(1.0, cos_tilt))))


class PhysicsMonitor:
    """Tracks a robot's contacts, tilt and pose over a run.

    Args:
        client: PyBullet client id.
        robot_body: the robot's body id.
        obstacle_ids: the scene's obstacle bodies (penetration and contacts count only
            against these).
        floor_ids: floor bodies; never counted, even if also listed as obstacles.
        raise_on_nan: raise :class:`PhysicsError` from :meth:`update` when the base pose
            or velocity stops being finite.
        count_every: obstacle contacts are counted every this many updates.
    """

    def __init__(self, client: int, robot_body: int, obstacle_ids: Iterable[int],
                 floor_ids: Iterable[int] = (), raise_on_nan: bool = True,
                 count_every: int = COUNT_EVERY) -> None:
        if count_every < 1:
            raise ValueError(f"count_every {count_every!r}: expected an integer >= 1")
        self.client = client
        self.robot_body = robot_body
        self.floor_ids = frozenset(int(i) for i in floor_ids)
        self.obstacle_ids = frozenset(int(i) for i in obstacle_ids) - self.floor_ids
        self.raise_on_nan = raise_on_nan
        self.count_every = count_every
        self._ground_cos = math.cos(math.radians(GROUND_NORMAL_DEG))
        self.updates = 0
        self.max_penetration_m = 0.0
        self.max_tilt_deg = 0.0
        self.nan_pose = False
        self.nan_update: int | None = None  # the update at which the pose became non-finite
        self.contacts_with_scene = 0

    def __call__(self, robot=None) -> None:
        self.update()

    def update(self) -> None:
        """Sample the robot's state now (one control update)."""
        self.updates += 1
        pos, orn = p.getBasePositionAndOrientation(self.robot_body, physicsClientId=self.client)
        lin, ang = p.getBaseVelocity(self.robot_body, physicsClientId=self.client)
        if not all(map(math.isfinite, (*pos, *orn, *lin, *ang))):
            if not self.nan_pose:
                self.nan_pose, self.nan_update = True, self.updates
            if self.raise_on_nan:
                raise PhysicsError(f"the robot's base pose became non-finite at control "
                                   f"update {self.updates}: position {tuple(pos)}, "
                                   f"orientation {tuple(orn)}")
            return
        self.max_tilt_deg = max(self.max_tilt_deg, tilt_deg(orn))
        touching = False
        for c in p.getContactPoints(bodyA=self.robot_body, physicsClientId=self.client):
            if c[2] not in self.obstacle_ids or self._is_ground(c):
                continue
            touching = True
            self.max_penetration_m = max(self.max_penetration_m, -float(c[8]))
        if touching and self.updates % self.count_every == 0:
            self.contacts_with_scene += 1

    def _is_ground(self, contact) -> bool:
        """A contact on an obstacle that is really floor: low and with a vertical normal."""
        on_b, normal = contact[6], contact[7]
        return on_b[2] <= GROUND_HEIGHT_M and abs(normal[2]) >= self._ground_cos

    def as_dict(self) -> dict:
        """The figures for ``result.json``."""
        return {"max_penetration_m": round(self.max_penetration_m, 5),
                "max_tilt_deg": round(self.max_tilt_deg, 3),
                "nan_pose": self.nan_pose,
                "contacts_with_scene": self.contacts_with_scene}
