"""The robot in physics: actuated reconfiguration and closed-loop track drive."""

import math

import numpy as np
import pytest

from amoeba_bullet.errors import UserInputError
from amoeba_bullet.robot import Robot
from amoeba_bullet.world import World


@pytest.fixture
def world():
    w = World()
    yield w
    w.close()


def test_reconfigure_moves_joints_with_motors_not_teleport(world):
    robot = Robot(world, configuration="T")
    world.step(60)
    angles = []
    robot.on_control.append(lambda r: angles.append(r.arm_angles().copy()))
    res = robot.reconfigure("d")
    assert res.reached and res.reason is None
    assert res.max_joint_error_rad < 0.02
    # The joints pass through intermediate angles no faster than their speed limit.
    steps = np.abs(np.diff(np.array(angles), axis=0)).max(axis=0)
    dt = 1.0 / robot.drive_params.control_rate_hz
    assert steps.max() / dt < robot.geometry.arm_joint_speed * 1.5
    assert res.duration_s > (math.pi / 2) / robot.geometry.arm_joint_speed
    assert robot.configuration == "d"


#: The robot's behaviour with the physics settings of before the speed work (240 Hz, 50
#: solver iterations, Bullet's 0.02 m contact breaking threshold), measured on the same
#: code; the tests below hold the present settings to them. Reconfiguration: simulated
#: seconds of each move of ``configs --actuate`` (from the previous shape; all reached
#: with 0.003 rad joint error). Turning on the spot by 90 degrees: seconds (the other
#: shapes took 2.6-2.8 s). Driving 3 m then turning 90 degrees: 0.024 m / 1.3 deg (T) and
#: 0.029 m / 2.0 deg (d) off.
BEFORE_RECONFIGURATION_S = {"T": 4.0, "d": 5.53, "Tm": 5.53, "pL": 8.28, "pR": 5.53,
                            "bL": 5.53, "bR": 5.53, "C": 4.3, "S": 1.55}
BEFORE_TURN_90_S = {"T": 2.75, "d": 11.03, "Tm": 2.77, "C": 2.8, "S": 2.77}


@pytest.mark.slow
def test_all_nine_reached_with_measured_footprints():
    from amoeba_bullet.commands.configs_cmd import actuate_all

    rows = actuate_all()
    assert len(rows) == 9
    for r in rows:
        assert r["reached"], r
        assert r["max_joint_error_rad"] < 0.02, r
        for k in ("length_m", "width_m"):
            assert abs(r["measured_footprint"][k] - r["footprint"][k]) < 0.03, r
        # as fast as before: the arms follow their speed-limited set-points
        assert abs(r["duration_s"] - BEFORE_RECONFIGURATION_S[r["name"]]) < 0.25, r


def test_reconfiguration_blocked_by_an_obstacle_is_reported(world):
    import pybullet as p

    robot = Robot(world, configuration="d")
    world.step(60)
    # A heavy fixed pillar where the front module swings to when folding left.
    col = p.createCollisionShape(p.GEOM_BOX, halfExtents=[0.15, 0.15, 0.4],
                                 physicsClientId=world.client)
    p.createMultiBody(0, col, basePosition=[0.9, 0.55, 0.4], physicsClientId=world.client)
    res = robot.reconfigure("pL", timeout_s=20)
    assert not res.reached
    assert res.reason.startswith("blocked") or res.reason == "timeout"
    assert robot.configuration == "d"


def test_unknown_configuration_is_a_clear_error(world):
    with pytest.raises(UserInputError, match="unknown configuration 'Q'"):
        Robot(world, configuration="Q")


def test_move_joints_rejects_targets_outside_limits(world):
    robot = Robot(world, configuration="T")
    with pytest.raises(UserInputError, match="rear_arm_base.*outside its limits"):
        robot.move_joints({"rear_arm_base": 2.5})


def _drive_and_turn(configuration):
    with World() as world:
        robot = Robot(world, configuration=configuration)
        world.step(60)
        res = robot.drive_to((3.0, 0.0), tolerance_m=0.03)
        assert res.reached, res
        _, _, yaw = robot.pose()
        turn = robot.turn_to(yaw + math.pi / 2)
        assert turn.reached, turn
        x, y, yaw_end = robot.pose()
        return math.hypot(x - 3.0, y), math.degrees(abs(yaw_end - math.pi / 2))


@pytest.mark.slow
@pytest.mark.parametrize("configuration", ["T", "d"])
def test_drive_three_metres_and_turn_in_place(configuration):
    pos_err, yaw_err = _drive_and_turn(configuration)
    print(f"{configuration}: position error {pos_err:.3f} m, heading error {yaw_err:.2f} deg")
    assert pos_err < 0.10
    assert yaw_err < 5.0


def test_wheel_speeds_for_a_pure_turn_of_the_symmetric_shape(world):
    robot = Robot(world, configuration="d")
    s = robot.wheel_speeds(0.0, 0.5)
    # In line, every wheel's surface speed is the yaw rate times its lateral offset.
    expect = 0.5 * robot.geometry.track_y / robot.geometry.wheel_radius
    assert np.allclose(np.abs(s), expect, atol=1e-6)
    s = robot.wheel_speeds(0.3, 0.0)
    assert np.allclose(np.abs(s), 0.3 / robot.geometry.wheel_radius)


@pytest.mark.slow
@pytest.mark.parametrize("configuration", ["T", "d", "Tm", "C", "S"])
def test_turn_in_place_both_ways(configuration):
    """The shapes the planner is offered turn on the spot both ways (TURNS_IN_PLACE)."""
    from amoeba_bullet.configurations import TURNS_IN_PLACE

    assert configuration in TURNS_IN_PLACE
    for sign in (1, -1):
        with World() as world:
            robot = Robot(world, configuration=configuration)
            world.step(60)
            x, y, yaw = robot.pose()
            res = robot.turn_to(yaw + sign * math.pi / 2, timeout_s=20)
            assert res.reached, (configuration, sign, res)
            x2, y2, _ = robot.pose()
            assert math.hypot(x2 - x, y2 - y) < 0.3
            # no slower than the follower's turn timeouts assume, and at most 1.5 times
            # as long as before (d turns by sliding its long tracks: it is the slow one)
            assert res.duration_s < (math.pi / 2) / robot.drive_params.min_turn_rate_rad_s
            assert res.duration_s < 1.5 * BEFORE_TURN_90_S[configuration], res


def test_transition_envelope_holds_both_shapes():
    from amoeba_bullet.configurations import default_catalogue

    cat = default_catalogue()
    env = cat.transition_envelope("T", "d")
    for name in ("T", "d"):
        fp = cat[name].footprint
        assert env.length_m >= fp.length_m - 1e-6 and env.width_m >= fp.width_m - 1e-6
    # The end modules swing out beyond both end shapes on the way.
    assert env.width_m > cat["T"].footprint.width_m + 0.3


def test_wheel_geometry_matches_the_full_forward_kinematics(world):
    """The road wheels from the module frames alone equal the wheel links of the whole
    URDF's forward kinematics, at any arm angles."""
    from amoeba_bullet.robot_model import ARM_JOINTS

    robot = Robot(world, configuration="T")
    model = robot.catalogue.model
    rng = np.random.default_rng(3)
    for _ in range(10):
        q = rng.uniform(-1.75, 1.75, 4)
        poses = model.link_poses(dict(zip(ARM_JOINTS, q, strict=True)))
        links = [poses[n.removesuffix("_joint")] for n in robot.wheels.names]
        pos, fwd = robot._wheel_geometry(q)
        assert np.allclose(pos, [t[:2, 3] for t in links], atol=1e-12)
        assert np.allclose(fwd, [t[:2, 0] for t in links], atol=1e-12)
    sub = model.link_poses({"front_arm_base": 0.4}, ("front_module",))
    assert set(sub) == {"centre_module", "front_arm", "front_module"}
    full = model.link_poses({"front_arm_base": 0.4})
    assert np.allclose(sub["front_module"], full["front_module"])
    with pytest.raises(ValueError, match="unknown link 'nose'"):
        model.link_poses({}, ("nose",))


@pytest.mark.slow
def test_a_step_planned_backwards_is_driven_backwards(world):
    """A segment behind the body, planned in the body's heading, is reversed along, not
    turned round for (the planner checked the swept hull of a reverse, not of a turn)."""
    robot = Robot(world, configuration="T")
    world.step(60)
    x, y, yaw = robot.pose()
    res = robot.drive_segment((x - 0.6, y), timeout_s=20.0, body_heading=yaw)
    x1, y1, yaw1 = robot.pose()
    assert res.reached, res
    assert math.hypot(x1 - (x - 0.6), y1 - y) < 0.08
    assert abs(math.degrees(wrap(yaw1 - yaw))) < 10.0  # never turned round


@pytest.mark.slow
def test_a_step_shorter_than_the_tolerance_turns_to_the_planned_heading(world):
    """A 3 cm step planned with a heading 90 deg away is the planner's turn in place (its
    end moved a little to keep d_s): the body turns to that heading and stays put."""
    robot = Robot(world, configuration="T")
    world.step(60)
    x, y, yaw = robot.pose()
    goal_yaw = yaw + math.pi / 2
    # the 3 cm go the other way, so turning to the segment would be a different turn
    target = (x + 0.03 * math.cos(yaw - 2.5), y + 0.03 * math.sin(yaw - 2.5))
    res = robot.drive_segment(target, timeout_s=20.0, body_heading=goal_yaw)
    x1, y1, yaw1 = robot.pose()
    assert res.reached, res
    assert abs(math.degrees(wrap(yaw1 - goal_yaw))) < 5.0
    assert math.hypot(x1 - x, y1 - y) < 0.08


def wrap(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


def test_the_planners_off_plan_test_is_wider_than_the_followers_tolerances():
    # a step the follower ends within its tolerances (or does not make, being smaller)
    # must not count as off the plan, or the oracle and the mapping planner re-plan the
    # same step at every decision and the robot never moves again
    import inspect

    from amoeba_bullet.robot import STEP_TURN_TOLERANCE_DEG, DriveParams
    from planner.oracle import REPLAN_HEADING_RAD, REPLAN_POSITION_M

    first = inspect.signature(Robot.drive_segment).parameters["turn_first_deg"].default
    assert REPLAN_HEADING_RAD > math.radians(max(STEP_TURN_TOLERANCE_DEG, first / 3))
    assert REPLAN_POSITION_M >= DriveParams().position_tolerance_m
