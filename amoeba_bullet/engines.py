"""The engines of the sense-plan-act loop (:class:`planner.episode.Episode`).

* :class:`BulletEngine`: PyBullet physics. The tracks drive the robot to each q_i under
  closed-loop control on the measured pose; a change of configuration is actuated with the
  joint motors; the laser scanner is made of ``rayTestBatch`` casts.
* :class:`~planner.planar_world.PlanarEngine` (re-exported here): the planner package's
  kinematic 2-D world, for fast experiments.

Both follow the :class:`planner.episode.Engine` protocol, so the loop has no engine
branches.
"""

from __future__ import annotations

import math

import numpy as np

from amoeba_bullet.configurations import ConfigurationCatalogue, default_catalogue
from planner.episode import Engine, Outcome
from planner.planar_world import PlanarEngine

ENGINES = ("bullet", "planar")

SETTLE_S = 0.2
"""Simulated time the robot settles on its tracks after loading, s."""

DRIVE_TIMEOUT_BASE_S = 10.0
"""Fixed part of the time allowed to drive one segment, s (turning on the spot first)."""

DRIVE_TIMEOUT_SPEED_FACTOR = 4.0
"""The time allowed to drive one segment is also this many times its length at top speed."""

TURN_FIRST_SWING_M = 0.05
"""A step whose heading differs from the robot's is turned on the spot first when the turn
would swing the body's farthest point (the footprint's bounding radius from the reference
point) by more than this, m; a smaller turn is steered in while driving. The planners check
a step as a turn in place followed by a straight drive: a long shape (d: 1.3 m from its
centre to a corner) that steered a 10 deg turn in while driving would drive its ends up
to 0.2 m off the checked sweep, and its tracks turn it slowly while driving."""

TURN_FIRST_MAX_DEG = 12.0
"""Turns larger than this are always made on the spot first (``drive_segment``'s default)."""


def turn_first_deg(footprint) -> float:
    """The turn (deg) above which a step of a robot with ``footprint`` (anything with a
    ``bounding_radius_m``) turns on the spot before it drives: the turn swinging its
    farthest point by :data:`TURN_FIRST_SWING_M`, between the step turn tolerance and
    :data:`TURN_FIRST_MAX_DEG`."""
    from amoeba_bullet.robot import STEP_TURN_TOLERANCE_DEG

    radius = footprint.bounding_radius_m
    swing_deg = math.degrees(TURN_FIRST_SWING_M / max(radius, 1e-9))
    return min(TURN_FIRST_MAX_DEG, max(STEP_TURN_TOLERANCE_DEG, swing_deg))


SCAN_LAYERS = 10
"""Layers of the bullet engine's scanner."""

SCAN_LOWEST_ELEVATION_DEG = -45.0
"""Elevation of its lowest layer: from the sensor's 0.42 m it meets the floor 0.42 m away,
inside the robot's footprint, so that an obstacle of the body band (0.03-0.45 m) is in the
scan however close it comes. With -20 deg (the floor 1.15 m away) a 5 cm lumber closer
than 0.8 m and a 20 cm block closer than 0.5 m were below every beam: the planner, which
sees only the current scan, drove into them, and the tracks do not climb 3 cm."""


def scanner_params(noise_std_m: float = 0.0):
    """The bullet engine's scanner: 360 beams in ``SCAN_LAYERS`` layers from
    ``SCAN_LOWEST_ELEVATION_DEG`` up to level (5 deg apart), so that rubble lower than the
    sensor (0.42 m) is seen too, near and far; hits in the body band become the planner's
    p_j."""
    from amoeba_bullet.scanner import ScannerParams

    return ScannerParams(beams=360, layers=SCAN_LAYERS,
                         vertical_fov_deg=(SCAN_LOWEST_ELEVATION_DEG, 0.0),
                         noise_std_m=noise_std_m)


class BulletContext:
    """A PyBullet world with a scene and the robot loaded once.

    :meth:`reset` puts everything back to the state saved right after loading (PyBullet's
    saveState/restoreState) and re-issues the motor commands, so that many runs reuse one
    client without reloading (which is slow and leaks memory over many episodes). Every
    run, the first included, starts from :meth:`reset`, so a reused context and a new one
    give identical runs.
    """

    def __init__(self, scene, configuration: str = "T",
                 catalogue: ConfigurationCatalogue | None = None, gui: bool = False) -> None:
        import pybullet as p

        from amoeba_bullet.robot import Robot
        from amoeba_bullet.scene import load_into_bullet
        from amoeba_bullet.world import World

        self.scene = scene
        self.configuration = configuration
        start = (*scene.start.xy, math.radians(scene.start.yaw_deg))
        self.world = World(gui=gui, floor=False)
        self.handle = load_into_bullet(self.world.client, scene)
        self.world.floor_id = self.handle.floor_id
        self.world.floor_ids = frozenset(self.handle.floor_ids)
        if self.handle.floor_box:  # a mesh that is the floor keeps its own friction
            p.changeDynamics(self.handle.floor_id, -1,
                             lateralFriction=self.world.params.floor_friction,
                             physicsClientId=self.world.client)
        self.robot = Robot(self.world, start[:2], start[2], configuration,
                           catalogue=catalogue or default_catalogue())
        self.world.step(max(1, round(SETTLE_S / self.world.dt)))
        self.state_id = p.saveState(physicsClientId=self.world.client)

    def reset(self) -> None:
        import pybullet as p

        p.restoreState(stateId=self.state_id, physicsClientId=self.world.client)
        self.robot.reset_commands(self.configuration)
        self.world.sim_time_s = 0.0

    def close(self) -> None:
        self.world.close()


class BulletEngine:
    """PyBullet physics as an engine of the loop.

    Args:
        scene: the :class:`~amoeba_bullet.scene.Scene`. configuration: the start shape.
        catalogue: the robot's configurations. noise_std_m: scanner range noise, m.
        gui: open the PyBullet window (headless without a display).
        record_points: keep every scan's world points (for point-cloud export) in
            :attr:`points`, :attr:`point_times` and :attr:`sensor_origins`.
        context: a :class:`BulletContext` to reuse (made anew when not given).
    """

    name = "bullet"

    def __init__(self, scene, configuration: str, catalogue: ConfigurationCatalogue,
                 noise_std_m: float = 0.0, gui: bool = False, record_points: bool = False,
                 context: BulletContext | None = None) -> None:
        from amoeba_bullet.scanner import LaserScanner

        self._own_context = context is None
        if context is None:
            context = BulletContext(scene, configuration, catalogue, gui=gui)
        elif context.configuration != configuration or context.scene is not scene:
            raise ValueError("the BulletContext was made for another scene or configuration")
        self.context = context
        self.world, self.handle, self.robot = context.world, context.handle, context.robot
        self.scanner = LaserScanner(self.world.client, scanner_params(noise_std_m),
                                    mount=(self.robot.body, self.robot.laser_link))
        self.noisy = noise_std_m > 0
        self.record_points = record_points
        self.on_tick: list = []
        self.points: list[np.ndarray] = []
        self.point_times: list[float] = []
        self.sensor_origins: list[np.ndarray] = []
        self.reset()

    def reset(self) -> None:
        from amoeba_bullet.physics_sanity import PhysicsMonitor

        self.context.reset()
        # the monitor first: it stops a control update whose pose is not finite before
        # anything records that pose
        self.monitor = PhysicsMonitor(self.world.client, self.robot.body,
                                      self.handle.body_ids, self.handle.floor_ids)
        self.robot.on_control.append(self.monitor)
        self.robot.on_control.append(self._on_control)
        self.physics_error: str | None = None
        self._scan = None  # the last scan, for its heights
        self.points.clear()
        self.point_times.clear()
        self.sensor_origins.clear()

    def _on_control(self, robot) -> None:
        for fn in self.on_tick:
            fn(self)

    @property
    def contacts_with_scene(self) -> int:
        """Control updates (sampled at 20 Hz) in which the robot touched an obstacle."""
        return self.monitor.contacts_with_scene

    def sanity(self) -> dict:
        """Deepest penetration into an obstacle (m), largest tilt (deg), a non-finite pose."""
        d = self.monitor.as_dict()
        return {k: d[k] for k in ("max_penetration_m", "max_tilt_deg", "nan_pose")}

    # -- the protocol ----------------------------------------------------------------------
    def pose(self) -> tuple[float, float, float]:
        return self.robot.pose()

    def time_s(self) -> float:
        return self.world.sim_time_s

    def sense(self, rng: np.random.Generator | None) -> np.ndarray:
        scan = self.scanner.scan(rng=rng if self.noisy else None, time_s=self.time_s())
        if self.record_points:
            self.points.append(scan.points_world.astype(np.float32))
            self.point_times.append(self.time_s())
            self.sensor_origins.append(np.asarray(scan.origin_world))
        self._scan = scan
        return scan.planar_points

    def scan_heights(self) -> tuple[np.ndarray, float] | None:
        """The heights of the last scan's planar points (their hits' z, m) and the sensor's
        height, m: the beams are tilted, so a map needs them to tell which cells a beam
        saw free (:class:`planner.mapping.OccupancyGrid`)."""
        if self._scan is None:
            return None
        return self._scan.planar_heights_m, float(self._scan.origin_world[2])

    def true_clearance(self, decision) -> None:
        return None  # physics has no exact clearance; contacts are counted instead

    def act(self, decision, configuration: str) -> Outcome:
        """Reconfigure with the joint motors (when asked), then drive to the target. A
        failed reconfiguration is reversed and the robot does not move on."""
        from amoeba_bullet.physics_sanity import PhysicsError

        try:
            return self._act(decision, configuration)
        except PhysicsError as exc:
            self.physics_error = str(exc)
            return Outcome(configuration)

    def _act(self, decision, configuration: str) -> Outcome:
        robot = self.robot
        entry = None
        before = self.pose()[:2]
        if decision.configuration != configuration:
            res = robot.reconfigure(decision.configuration)
            entry = {**res.as_dict(), "ok": res.reached}
            if not res.reached:
                back = robot.reconfigure(configuration)
                if not back.reached:
                    configuration = robot.catalogue.match(robot.arm_angles()) or configuration
                return Outcome(configuration, entry)
            configuration = decision.configuration
        dist = math.dist(decision.target_xy, self.pose()[:2])
        timeout = DRIVE_TIMEOUT_BASE_S + \
            DRIVE_TIMEOUT_SPEED_FACTOR * dist / robot.drive_params.max_speed_m_s
        robot.drive_segment(decision.target_xy, timeout_s=timeout, line_start=before,
                            body_heading=decision.heading_rad,
                            turn_first_deg=turn_first_deg(robot.catalogue[configuration]
                                                          .footprint))
        if self.world.gui:
            self._draw_gui(before, decision)
        return Outcome(configuration, entry)

    def joint_angles(self, configuration: str) -> np.ndarray:
        return self.robot.arm_angles()

    def tipped_over(self) -> bool:
        return self.robot.tipped_over()

    def close(self) -> None:
        self.robot.on_control.clear()
        if self._own_context:
            self.context.close()

    # -- the window ------------------------------------------------------------------------
    def _draw_gui(self, before, dec) -> None:
        """In the PyBullet window: the camera follows the robot, the driven path stays drawn
        (coloured by state) and the latest candidates are shown (admissible green,
        abolished red)."""
        import pybullet as p

        from amoeba_bullet.figures import STATE_COLOURS

        cid = self.world.client
        after = self.pose()
        p.resetDebugVisualizerCamera(4.5, math.degrees(after[2]) - 90, -40,
                                     [after[0], after[1], 0.2], physicsClientId=cid)
        hexcol = STATE_COLOURS.get(getattr(dec.state, "value", str(dec.state)), "#000000")
        rgb = [int(hexcol[i:i + 2], 16) / 255 for i in (1, 3, 5)]
        p.addUserDebugLine([before[0], before[1], 0.05], [after[0], after[1], 0.05], rgb, 3,
                           physicsClientId=cid)
        for item in getattr(self, "_gui_items", []):
            p.removeUserDebugItem(item, physicsClientId=cid)
        self._gui_items = []
        if dec.candidates is not None:
            ok = dec.admissible if dec.admissible is not None else [True] * len(dec.candidates)
            for c, good in zip(dec.candidates, ok, strict=False):
                self._gui_items.append(p.addUserDebugLine(
                    [before[0], before[1], 0.1], [float(c[0]), float(c[1]), 0.1],
                    [0.1, 0.8, 0.1] if good else [0.9, 0.1, 0.1], 1, physicsClientId=cid))


def _bullet(*, scene, configuration, catalogue, noise_std_m, gui, record_points, context,
            **_):
    return BulletEngine(scene, configuration, catalogue, noise_std_m, gui=gui,
                        record_points=record_points, context=context)


def _planar(*, catalogue, fp_catalogue, planar_world, start, noise_std_m, sweep_tolerance_m,
            **_):
    from planner.planar_world import ScannerLayout

    layout = ScannerLayout(noise_sigma_m=noise_std_m) if noise_std_m else None
    return PlanarEngine(planar_world, fp_catalogue, start, layout, sweep_tolerance_m,
                        joint_angles=lambda name: catalogue[name].joint_vector())


_FACTORIES = {"bullet": _bullet, "planar": _planar}


def make_engine(name: str, **parts) -> Engine:
    """The engine ``name`` (one of :data:`ENGINES`) built from the run's parts: ``scene``,
    ``configuration`` (start shape), ``catalogue`` (the robot's), ``fp_catalogue`` (the
    planner's footprints), ``planar_world``, ``start`` pose, ``noise_std_m``,
    ``sweep_tolerance_m``, ``gui``, ``record_points`` and ``context``; each engine takes
    what it needs."""
    return _FACTORIES[name](**parts)


__all__ = ["ENGINES", "BulletContext", "BulletEngine", "Engine", "PlanarEngine",
           "make_engine", "scanner_params"]
