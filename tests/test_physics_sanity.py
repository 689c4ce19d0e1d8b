"""PhysicsMonitor in real PyBullet: penetration into obstacles (the floor never counts),
tilt, a non-finite pose, and contacts counted against obstacles only."""

import math

import pybullet as p
import pybullet_data
import pytest

from amoeba_bullet.physics_sanity import PhysicsError, PhysicsMonitor, tilt_deg


@pytest.fixture
def client():
    cid = p.connect(p.DIRECT)
    p.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=cid)
    p.setGravity(0, 0, -9.81, physicsClientId=cid)
    yield cid
    p.disconnect(cid)


def _box(cid, half, pos, mass=0.0):
    shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=cid)
    return p.createMultiBody(mass, shape, basePosition=pos, physicsClientId=cid)


def _place(cid, body, pos, orn=(0, 0, 0, 1)):
    p.resetBasePositionAndOrientation(body, pos, orn, physicsClientId=cid)
    p.performCollisionDetection(physicsClientId=cid)


def test_a_box_pushed_into_another_gives_its_depth(client):
    wall = _box(client, [0.1, 1.0, 0.5], [1.0, 0.0, 0.5])
    robot = _box(client, [0.2, 0.2, 0.1], [0.0, 0.0, 0.1], mass=5.0)
    monitor = PhysicsMonitor(client, robot, [wall])
    _place(client, robot, [0.0, 0.0, 0.3])  # in the air, nothing touched
    monitor.update()
    assert monitor.max_penetration_m == 0.0
    _place(client, robot, [0.9 - 0.2 + 0.03, 0.0, 0.3])  # 3 cm into the wall's face
    monitor.update()
    assert monitor.max_penetration_m == pytest.approx(0.03, abs=2e-3)
    _place(client, robot, [0.9 - 0.2 + 0.01, 0.0, 0.3])  # shallower: the maximum stays
    monitor.update()
    assert monitor.max_penetration_m == pytest.approx(0.03, abs=2e-3)
    assert monitor.as_dict()["max_penetration_m"] == pytest.approx(0.03, abs=2e-3)


def test_the_floor_never_counts(client):
    plane = p.loadURDF("plane.urdf", physicsClientId=client)
    # A scene mesh's own floor: a wide flat obstacle whose top is at z = 0.
    slab = _box(client, [5.0, 5.0, 0.05], [20.0, 0.0, -0.05])
    robot = _box(client, [0.2, 0.2, 0.1], [0.0, 0.0, 0.1], mass=5.0)
    monitor = PhysicsMonitor(client, robot, [plane, slab], floor_ids=[plane], count_every=1)
    for xy in ((0.0, 0.0), (20.0, 0.0)):  # sunk 2 cm into the plane, then into the slab
        _place(client, robot, [*xy, 0.1 - 0.02])
        assert p.getContactPoints(bodyA=robot, physicsClientId=client), "resting on it"
        monitor.update()
    assert monitor.max_penetration_m == 0.0 and monitor.contacts_with_scene == 0
    # The same slab's side is an obstacle: the robot pushed 2 cm into its edge counts.
    _place(client, robot, [15.0 - 0.2 + 0.02, 0.0, -0.05])
    monitor.update()
    assert monitor.contacts_with_scene == 1
    assert monitor.max_penetration_m == pytest.approx(0.02, abs=2e-3)


def test_tilt_of_a_tilted_body(client):
    robot = _box(client, [0.2, 0.2, 0.1], [0.0, 0.0, 1.0], mass=5.0)
    monitor = PhysicsMonitor(client, robot, [])
    for roll, pitch in ((0.0, 0.0), (20.0, 0.0), (0.0, -35.0), (10.0, 5.0)):
        orn = p.getQuaternionFromEuler([math.radians(roll), math.radians(pitch), 1.3])
        _place(client, robot, [0, 0, 1.0], orn)
        monitor.update()
    assert monitor.max_tilt_deg == pytest.approx(35.0, abs=1e-6)
    assert tilt_deg(p.getQuaternionFromEuler([math.pi, 0, 0])) == pytest.approx(180.0)
    assert tilt_deg((0, 0, 0.6, 0.8)) == pytest.approx(0.0)  # yaw alone is no tilt


def test_a_non_finite_pose_stops_the_run(client):
    robot = _box(client, [0.2, 0.2, 0.1], [0.0, 0.0, 1.0], mass=5.0)
    monitor = PhysicsMonitor(client, robot, [])
    monitor.update()
    assert not monitor.nan_pose
    p.resetBaseVelocity(robot, [math.nan, 0, 0], [0, 0, 0], physicsClientId=client)
    p.stepSimulation(physicsClientId=client)
    with pytest.raises(PhysicsError, match="non-finite at control update 2"):
        monitor.update()
    assert monitor.nan_pose and monitor.nan_update == 2
    assert monitor.as_dict()["nan_pose"] is True
    quiet = PhysicsMonitor(client, robot, [], raise_on_nan=False)
    quiet.update()  # flags without raising
    assert quiet.nan_pose


def test_a_box_driven_into_a_wall_counts_obstacle_contacts_only(client):
    plane = p.loadURDF("plane.urdf", physicsClientId=client)
    wall = _box(client, [0.1, 1.0, 0.5], [1.0, 0.0, 0.5])
    robot = _box(client, [0.2, 0.2, 0.1], [0.0, 0.0, 0.1], mass=5.0)
    p.changeDynamics(robot, -1, lateralFriction=0.0, physicsClientId=client)
    monitor = PhysicsMonitor(client, robot, [wall], floor_ids=[plane])
    calls = []
    for step in range(240 * 3):  # 3 s at 240 Hz, a control update every 4 steps
        p.applyExternalForce(robot, -1, [30.0, 0, 0], [0, 0, 0], p.LINK_FRAME,
                             physicsClientId=client)
        p.stepSimulation(physicsClientId=client)
        if step % 4 == 3:
            monitor(None)  # the on_control signature: called with the robot
            calls.append(bool(p.getContactPoints(robot, wall, physicsClientId=client)))
    assert calls[0] is False and calls[-1] is True, "rests on the floor, then at the wall"
    touching = [i + 1 for i, c in enumerate(calls) if c]
    assert monitor.contacts_with_scene == sum(1 for u in touching if u % 3 == 0)
    assert 0.0 < monitor.max_penetration_m < 0.02
    assert monitor.max_tilt_deg < 5.0 and not monitor.nan_pose


def test_bad_count_every():
    with pytest.raises(ValueError, match="count_every 0"):
        PhysicsMonitor(0, 0, [], count_every=0)


def test_a_non_finite_pose_stops_the_robots_control_loop_at_once():
    from amoeba_bullet.robot import Robot
    from amoeba_bullet.world import World

    world = World()
    try:
        robot = Robot(world, (0.0, 0.0), 0.0, "T")
        monitor = PhysicsMonitor(world.client, robot.body, [], [world.floor_id])
        seen = []

        def break_physics(r):
            seen.append(monitor.updates)
            if len(seen) == 30:  # the physics blows up in the 30th control update
                p.resetBaseVelocity(r.body, [math.nan] * 3, [0, 0, 0],
                                    physicsClientId=world.client)

        robot.on_control[:] = [break_physics, monitor]
        with pytest.raises(PhysicsError):
            robot.drive_to((3.0, 0.0), timeout_s=20.0)
        assert monitor.nan_update == 30 and len(seen) == 30, "stopped in that very update"
        assert monitor.max_tilt_deg < 10.0
    finally:
        world.close()


@pytest.mark.slow
def test_a_physics_error_ends_a_bullet_run_with_a_clean_result(monkeypatch):
    """The loop stops at the update where the pose broke: status physics_error, the reason,
    figures from the last finite pose, and a result that is valid JSON."""
    import json

    from amoeba_bullet.simulation import Simulation

    real_update = PhysicsMonitor.update

    def breaking_update(self):
        real_update(self)
        if self.updates == 40:
            self.nan_pose = True
            raise PhysicsError("the robot's base pose became non-finite (test)")

    monkeypatch.setattr(PhysicsMonitor, "update", breaking_update)
    with Simulation("narrow-passage", planner="fixed", engine="bullet", max_decisions=20) as sim:
        result = sim.run()
    assert result["status"] == "physics_error"
    assert "non-finite (test)" in result["physics_error"]
    assert result["nan_pose"] is True
    assert math.isfinite(result["final_distance_m"])
    json.loads(json.dumps(result, allow_nan=False))


@pytest.mark.slow
def test_a_bullet_run_reports_its_physics_figures():
    from amoeba_bullet.simulation import Simulation

    with Simulation("narrow-passage", planner="shape-shifting", engine="bullet",
                    max_decisions=6) as sim:
        result = sim.run()
    assert 0.0 <= result["max_penetration_m"] < 0.02
    assert 0.0 < result["max_tilt_deg"] < 10.0  # the tracks rock a little, never tip
    assert result["nan_pose"] is False and result["physics_error"] is None
    with Simulation("narrow-passage", planner="shape-shifting", engine="planar",
                    max_decisions=3) as sim:
        planar = sim.run()
    assert planar["max_penetration_m"] is None and planar["max_tilt_deg"] is None
