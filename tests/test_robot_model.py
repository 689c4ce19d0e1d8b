"""The URDF: generated from one parameter set, loadable by PyBullet and third-party parsers."""

import shutil
import subprocess

import pybullet as p
import pytest

from amoeba_bullet.kinematics import UrdfModel
from amoeba_bullet.robot_model import (
    ARM_JOINTS,
    DEFAULT_GEOMETRY,
    URDF_PATH,
    RobotGeometry,
    urdf_xml,
)


def test_committed_urdf_equals_generator_output():
    assert URDF_PATH.read_text(encoding="utf-8") == urdf_xml(DEFAULT_GEOMETRY)


def test_generator_follows_the_geometry():
    longer = urdf_xml(RobotGeometry(module_length=0.7))
    assert longer != urdf_xml(DEFAULT_GEOMETRY)
    assert 'size="0.7 0.32' in longer


def test_invalid_geometry_is_rejected():
    with pytest.raises(ValueError, match="arm_length"):
        urdf_xml(RobotGeometry(arm_length=0.2))


def test_pybullet_loads_urdf_with_expected_joints():
    cid = p.connect(p.DIRECT)
    try:
        body = p.loadURDF(str(URDF_PATH), physicsClientId=cid)
        names = {}
        for i in range(p.getNumJoints(body, physicsClientId=cid)):
            info = p.getJointInfo(body, i, physicsClientId=cid)
            names[info[1].decode()] = info
        for j in ARM_JOINTS:
            info = names[j]
            assert info[2] == p.JOINT_REVOLUTE
            assert info[8] < 0 < info[9]  # limits set
            assert info[10] > 0 and info[11] > 0  # effort and velocity set
        wheels = [n for n in names if "_wheel_" in n]
        assert len(wheels) == 3 * 2 * DEFAULT_GEOMETRY.wheels_per_side
        assert "laser_joint" in names
        total = sum(
            p.getDynamicsInfo(body, i, physicsClientId=cid)[0]
            for i in range(-1, p.getNumJoints(body, physicsClientId=cid))
        )
        assert 60 < total < 100  # kg, a rescue robot of this class
    finally:
        p.disconnect(cid)


def test_inertias_follow_from_geometry():
    g = DEFAULT_GEOMETRY
    text = URDF_PATH.read_text()
    h = g.body_top - g.body_bottom
    ixx = g.module_mass * (g.module_width**2 + h**2) / 12
    assert f'ixx="{ixx:.6f}"'.rstrip("0") in text or f'ixx="{round(ixx, 6)}"' in text


@pytest.mark.skipif(shutil.which("check_urdf") is None,
                    reason="check_urdf (Debian liburdfdom-tools) is not installed")
def test_check_urdf_accepts_it():
    out = subprocess.run(["check_urdf", str(URDF_PATH)], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert "Successfully Parsed XML" in out.stdout
    assert "root Link: centre_module" in out.stdout


def test_yourdfpy_loads_it():
    yourdfpy = pytest.importorskip("yourdfpy")
    robot = yourdfpy.URDF.load(str(URDF_PATH), load_meshes=False, build_scene_graph=True)
    assert set(ARM_JOINTS) <= set(robot.joint_names)
    assert robot.base_link == "centre_module"


def test_frames_follow_rep103():
    model = UrdfModel.load(URDF_PATH)
    poses = model.link_poses({})
    # In line at zero angles: front module ahead (+x), rear behind, laser above (+z).
    assert poses["front_module"][0, 3] > 0 > poses["rear_module"][0, 3]
    assert poses["laser_link"][2, 3] > 0.3
